//! Scenes: descriptions (TOML), the built-in procedural catalogue, OBJ loading, mesh welding.
//!
//! - [`description`]: [`Scene`] (built-in, TOML or an OBJ file), [`CameraDesc`], [`Needs`], and
//!   [`Scene::load_mesh`], which prepares the mesh for the pipeline ([`PreparedMesh`]).
//! - [`procedural`]: the built-in meshes, `blob` (980 triangles), `hall` (74 322) and
//!   `showcase` (the blob on a floor in a wall corner, 986).
//! - [`obj`]: OBJ files through `tobj`, with `file:line` errors and warnings.
//! - [`mesh`]: [`Mesh`], welding, normals, bounds, validation.
//! - [`size`]: [`Size`], an image size as `--size WxH` writes it.

pub mod description;
pub mod error;
pub mod mesh;
pub mod obj;
mod pass_id;
pub mod procedural;
pub mod size;

pub use description::{
    AoMethod, CameraDesc, MeshSource, Needs, NormalSource, PreparedMesh, Scene, TessNeeds,
};
pub use error::SceneError;
pub use mesh::Mesh;
pub use obj::{load_obj, LoadedMesh};
pub use pass_id::PassId;
pub use procedural::{BuiltinMesh, Region};
pub use size::Size;
