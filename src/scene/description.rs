//! Scene descriptions: what to render and what the run needs (docs/DESIGN.md §2, §7).
//!
//! A scene is one of the built-in catalogue ([`Scene::builtin`]), an OBJ file on its own
//! ([`Scene::from_obj_file`]: framed automatically, no needs) or a TOML file
//! ([`Scene::from_toml_file`]); [`Scene::resolve`] takes any of the three, as `--scene` does:
//!
//! ```toml
//! name = "blob"                  # optional; default: the file's stem
//! [mesh]                         # exactly one of:
//! builtin = "blob"               #   a built-in mesh ("blob", "hall", "showcase"), or
//! # obj = "meshes/suzanne.obj"   #   an OBJ file, relative to this TOML file
//! [camera]                       # optional, every key too; defaults from thesis Ch. 5
//! eye = [0, 0, 5]                # eye and target: both or neither; neither = the built-in
//! target = [0, 0, 0]             #   mesh's suggestion, or framing the OBJ mesh
//! up = [0, 1, 0]
//! fov_y_deg = 45
//! near = 1
//! far = 2000
//! [output]
//! size = [1920, 1080]
//! [needs]
//! tessellation = { levels = [1, 2, 3] }   # optional; absent = no tessellation
//! ao = ["ssao", "hbao", "hbao+"]         # optional; empty or absent = no AO
//! ```
//!
//! Unknown keys are errors; every error names the file and, where it can, the line.

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use serde::{Deserialize, Serialize};
use toml::Spanned;

use super::error::SceneError;
use super::mesh::Mesh;
use super::obj;
use super::procedural::{BuiltinMesh, BuiltinNormals};

/// Thesis Chapter 5 defaults.
pub const DEFAULT_FOV_Y_DEG: f32 = 45.0;
pub const DEFAULT_NEAR: f32 = 1.0;
pub const DEFAULT_FAR: f32 = 2000.0;
pub const DEFAULT_SIZE: (u32, u32) = (1920, 1080);

/// A perspective camera. Right-handed, `up` is a hint (need not be orthogonal to the view).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraDesc {
    pub eye: [f32; 3],
    pub target: [f32; 3],
    pub up: [f32; 3],
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: f32,
}

impl Default for CameraDesc {
    /// Eye at (0, 0, 5) looking at the origin, Y up, thesis FOV/near/far.
    fn default() -> Self {
        CameraDesc {
            eye: [0.0, 0.0, 5.0],
            target: [0.0, 0.0, 0.0],
            up: [0.0, 1.0, 0.0],
            fov_y_deg: DEFAULT_FOV_Y_DEG,
            near: DEFAULT_NEAR,
            far: DEFAULT_FAR,
        }
    }
}

impl CameraDesc {
    /// World to view (right-handed: the camera looks down -Z of view space).
    pub fn view_matrix(&self) -> Mat4 {
        Mat4::look_at_rh(self.eye.into(), self.target.into(), self.up.into())
    }

    /// View to clip, OpenGL conventions (right-handed, depth -1..1).
    pub fn projection_matrix(&self, aspect: f32) -> Mat4 {
        Mat4::perspective_rh_gl(self.fov_y_deg.to_radians(), aspect, self.near, self.far)
    }

    /// `projection_matrix(aspect) * view_matrix()`.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection_matrix(aspect) * self.view_matrix()
    }

    /// This camera with eye and target moved to frame the bounds `(lo, hi)`: the target is the
    /// box's centre; the eye looks from the front (+Z), a little right and above (direction
    /// (0.3, 0.25, 1)), far enough that the box's bounding sphere fits the vertical and the
    /// horizontal field of view with 5% margin, and at least `near` + radius away so that the
    /// near plane cuts nothing. FOV, near, far and up stay; a mesh larger than `far` allows is
    /// cut (change `far` in the description). Empty or point-like bounds use radius 1.
    pub fn framing(&self, bounds: (Vec3, Vec3), aspect: f32) -> CameraDesc {
        let (lo, hi) = (bounds.0.as_dvec3(), bounds.1.as_dvec3());
        let centre = (lo + hi) * 0.5;
        let mut radius = (hi - lo).length() * 0.5;
        if !(radius.is_finite() && radius > 0.0) {
            radius = 1.0;
        }
        let half_v = (self.fov_y_deg as f64).to_radians() * 0.5;
        let aspect = if aspect.is_finite() && aspect > 0.0 {
            aspect as f64
        } else {
            1.0
        };
        let half_h = (half_v.tan() * aspect).atan();
        let half = half_v.min(half_h).clamp(1e-4, std::f64::consts::FRAC_PI_2);
        let dist = (radius / half.sin() * 1.05).max(self.near as f64 + radius * 1.05);
        let dir = glam::DVec3::new(0.3, 0.25, 1.0).normalize();
        let eye = centre + dir * dist;
        CameraDesc {
            eye: eye.as_vec3().into(),
            target: centre.as_vec3().into(),
            ..*self
        }
    }

    /// [`framing`](Self::framing) of the mesh's bounds.
    pub fn frame_mesh(&self, mesh: &Mesh, aspect: f32) -> CameraDesc {
        self.framing(mesh.bounds(), aspect)
    }

    /// Checks that the camera defines a view: finite values, 0 < fov < 180, 0 < near < far,
    /// eye ≠ target, up not parallel to the view direction.
    pub fn validate(&self, label: &str) -> Result<(), SceneError> {
        let bad = |m: String| Err(SceneError::invalid(label, format!("camera: {m}")));
        let (eye, target, up) = (
            Vec3::from(self.eye),
            Vec3::from(self.target),
            Vec3::from(self.up),
        );
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return bad("eye, target and up must be finite".into());
        }
        if !(self.fov_y_deg > 0.0 && self.fov_y_deg < 180.0) {
            return bad(format!("fov_y_deg = {} is not in (0, 180)", self.fov_y_deg));
        }
        if !(self.near > 0.0 && self.near.is_finite()) {
            return bad(format!("near = {} must be positive", self.near));
        }
        if !(self.far > self.near && self.far.is_finite()) {
            return bad(format!(
                "far = {} must be finite and greater than near = {}",
                self.far, self.near
            ));
        }
        let view = (target - eye).as_dvec3();
        if view.length() == 0.0 {
            return bad("eye and target are the same point".into());
        }
        if view.normalize().cross(up.as_dvec3()).length()
            < 1e-6 * up.as_dvec3().length().max(1e-300)
            || up.length() == 0.0
        {
            return bad(format!("up {up} is zero or parallel to the view direction"));
        }
        Ok(())
    }
}

/// An ambient occlusion method: the one definition the scene descriptions (serde), the command
/// line (`--ao`) and the passes use. Names: "ssao", "hbao", "hbao+".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum AoMethod {
    #[serde(rename = "ssao")]
    Ssao,
    #[serde(rename = "hbao")]
    Hbao,
    #[serde(rename = "hbao+")]
    HbaoPlus,
}

impl AoMethod {
    pub const ALL: [AoMethod; 3] = [AoMethod::Ssao, AoMethod::Hbao, AoMethod::HbaoPlus];

    /// The name in descriptions, on the command line and of the method's pass.
    pub fn name(self) -> &'static str {
        match self {
            AoMethod::Ssao => "ssao",
            AoMethod::Hbao => "hbao",
            AoMethod::HbaoPlus => "hbao+",
        }
    }
}

impl std::fmt::Display for AoMethod {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Tessellation the scene asks for. Levels are passed on as written (the passes decide what a
/// profile does with 0, 64, 65 or a negative level; docs/DESIGN.md §6); the list is not empty.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TessNeeds {
    pub levels: Vec<i32>,
}

/// What the pass list must provide.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Needs {
    /// `None`: no tessellation passes at all.
    pub tessellation: Option<TessNeeds>,
    /// Empty: no AO passes. No duplicates; in the order written.
    pub ao: Vec<AoMethod>,
}

/// Where the mesh comes from.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshSource {
    Builtin(BuiltinMesh),
    /// An OBJ file; absolute (resolved against the description's directory and canonicalized).
    Obj(PathBuf),
    /// A mesh its caller builds and prepares itself (a stiff case's procedural mesh), by name:
    /// there is nothing to load.
    Given(String),
}

impl MeshSource {
    /// "builtin:blob" or the file's path.
    pub fn label(&self) -> String {
        match self {
            MeshSource::Builtin(b) => format!("builtin:{}", b.name()),
            MeshSource::Obj(p) => p.display().to_string(),
            MeshSource::Given(name) => format!("given:{name}"),
        }
    }
}

/// Where the normals of a [`PreparedMesh`] come from (for the run record).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NormalSource {
    /// Welded by position, normals rebuilt area-weighted: one per position (what PN needs).
    RebuiltAreaWeighted,
    /// The OBJ file's normals (normalized; split at seams as in the file).
    FromFile,
    /// A built-in mesh's own smooth normals (the blob's are area-weighted per position).
    Procedural,
    /// A built-in mesh's own normals, smooth on its curved part and face normals on its planar
    /// parts (the showcase): kept as they are when it tessellates, so that PN rounds the blob
    /// and leaves the floor, the walls and their creases flat and sharp.
    ProceduralSmoothAndFace,
    /// Face normals, flat shading (hard-edged architecture, or an OBJ file without normals).
    Face,
}

/// A mesh ready for the renderer, with how it was prepared.
#[derive(Debug, Clone, PartialEq)]
pub struct PreparedMesh {
    pub mesh: Mesh,
    pub normals: NormalSource,
    /// The camera to render with: the scene's, or framing this mesh where the scene asked.
    pub camera: CameraDesc,
    /// Loader warnings (missing .mtl, ...), each naming the file.
    pub warnings: Vec<String>,
    /// "builtin:blob" or the OBJ file.
    pub source: String,
}

/// A scene: mesh, camera, output size, and what the run needs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Scene {
    pub name: String,
    pub mesh_source: MeshSource,
    /// The camera as described (or the built-in mesh's suggestion). When `frame_camera` is
    /// true, `eye` and `target` are placeholders and [`Scene::load_mesh`] frames the mesh.
    pub camera: CameraDesc,
    /// True when the description gave no eye/target for an OBJ mesh.
    pub frame_camera: bool,
    /// Width, height in pixels.
    pub size: (u32, u32),
    pub needs: Needs,
    /// The description file, if the scene came from one.
    pub file: Option<PathBuf>,
}

/// Built-in scene names, in catalogue order.
const BUILTIN_SCENES: [&str; 4] = ["showcase", "blob", "blob-ao", "hall"];

/// The scene `run` renders when no `--scene` is given.
pub const DEFAULT_RUN_SCENE: &str = "showcase";

/// The showcase's own size: small enough that its whole run, both profiles and the three AO
/// methods, takes seconds on two cores.
pub const SHOWCASE_SIZE: (u32, u32) = (384, 216);

impl Scene {
    /// A scene around one OBJ file, with a camera framing the mesh, the default size and no
    /// needs of its own: the command's flags add them (`run --tess L`, `run --ao M`; `tess`
    /// tessellates any scene).
    pub fn from_obj_file(path: &Path) -> Result<Scene, SceneError> {
        let absolute = path.canonicalize().map_err(|_| SceneError::NotFound {
            path: path.to_path_buf(),
            what: "OBJ file",
            referenced_by: Some("--scene".into()),
        })?;
        Ok(Scene {
            name: path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into()),
            mesh_source: MeshSource::Obj(absolute),
            camera: CameraDesc::default(),
            frame_camera: true,
            size: DEFAULT_SIZE,
            needs: Needs::default(),
            file: None,
        })
    }

    /// Names of the built-in scenes.
    pub fn builtin_names() -> &'static [&'static str] {
        &BUILTIN_SCENES
    }

    /// A built-in scene: `showcase` (the blob on a floor in a wall corner, tessellation levels
    /// 1, 2, 3, then SSAO, HBAO and HBAO+: the whole pipeline, at [`SHOWCASE_SIZE`]; `run`'s
    /// default), `blob` (tessellation levels 1, 2, 3; no AO), `blob-ao` (the same, then SSAO,
    /// HBAO and HBAO+), `hall` (no tessellation; SSAO, HBAO, HBAO+). All but the showcase at
    /// 1920×1080; each with its mesh's suggested camera.
    pub fn builtin(name: &str) -> Option<Scene> {
        let (mesh, tess, ao, size) = match name {
            "showcase" => (
                BuiltinMesh::Showcase,
                true,
                AoMethod::ALL.to_vec(),
                SHOWCASE_SIZE,
            ),
            "blob" => (BuiltinMesh::Blob, true, vec![], DEFAULT_SIZE),
            "blob-ao" => (
                BuiltinMesh::Blob,
                true,
                AoMethod::ALL.to_vec(),
                DEFAULT_SIZE,
            ),
            "hall" => (
                BuiltinMesh::Hall,
                false,
                AoMethod::ALL.to_vec(),
                DEFAULT_SIZE,
            ),
            _ => return None,
        };
        Some(Scene {
            name: name.to_owned(),
            mesh_source: MeshSource::Builtin(mesh),
            camera: mesh.camera(),
            frame_camera: false,
            size,
            needs: Needs {
                tessellation: tess.then(|| TessNeeds {
                    levels: vec![1, 2, 3],
                }),
                ao,
            },
            file: None,
        })
    }

    /// What `--scene` takes, in every command: a built-in scene name, a scene TOML file
    /// (`.toml`) or an OBJ mesh (`.obj`, [`Scene::from_obj_file`]). Any other file is refused
    /// with the kinds accepted.
    pub fn resolve(arg: &str) -> Result<Scene, SceneError> {
        if let Some(s) = Scene::builtin(arg) {
            return Ok(s);
        }
        let path = Path::new(arg);
        let extension = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        match extension.as_deref() {
            Some("toml") => Scene::from_toml_file(path),
            Some("obj") => Scene::from_obj_file(path),
            _ if path.exists() => Err(SceneError::NotAScene {
                path: path.to_owned(),
                known: BUILTIN_SCENES.iter().map(|s| s.to_string()).collect(),
            }),
            _ if arg.contains(['/', '\\']) => Err(SceneError::NotFound {
                path: path.to_owned(),
                what: "scene file",
                referenced_by: None,
            }),
            _ => Err(SceneError::UnknownScene {
                name: arg.to_owned(),
                known: BUILTIN_SCENES.iter().map(|s| s.to_string()).collect(),
            }),
        }
    }

    /// Reads a TOML description. An `obj` path is resolved against the file's directory and must
    /// exist.
    pub fn from_toml_file(path: impl AsRef<Path>) -> Result<Scene, SceneError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                SceneError::NotFound {
                    path: path.to_owned(),
                    what: "scene description",
                    referenced_by: None,
                }
            } else {
                SceneError::Io {
                    path: path.to_owned(),
                    what: "cannot read scene description",
                    source: e,
                }
            }
        })?;
        let dir = path.parent().unwrap_or(Path::new(""));
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "scene".to_owned());
        let mut scene = Scene::from_toml_str(&text, &path.display().to_string(), dir, &stem)?;
        scene.file = Some(path.to_owned());
        Ok(scene)
    }

    /// Parses a description from text. `label` names it in messages, `base_dir` resolves `obj`
    /// paths, `default_name` is used when there is no `name`.
    pub fn from_toml_str(
        text: &str,
        label: &str,
        base_dir: &Path,
        default_name: &str,
    ) -> Result<Scene, SceneError> {
        let line_of = |span: std::ops::Range<usize>| -> usize {
            text.get(..span.start.min(text.len()))
                .map_or(0, |t| t.matches('\n').count())
                + 1
        };
        let raw: SceneToml = toml::from_str(text).map_err(|e| {
            SceneError::parse(label, e.span().map(&line_of), e.message().trim().to_owned())
        })?;
        let at = |span: std::ops::Range<usize>, msg: String| {
            SceneError::parse(label, Some(line_of(span)), msg)
        };

        let name = match raw.name {
            Some(n) if n.get_ref().trim().is_empty() => {
                return Err(at(n.span(), "name is empty".into()))
            }
            Some(n) => n.into_inner(),
            None => default_name.to_owned(),
        };

        let mesh_span = raw.mesh.span();
        let mesh = raw.mesh.into_inner();
        let mesh_source = match (mesh.builtin, mesh.obj) {
            (Some(b), None) => match BuiltinMesh::from_name(b.get_ref()) {
                Some(m) => MeshSource::Builtin(m),
                None => {
                    return Err(at(
                        b.span(),
                        format!(
                            "[mesh] builtin = \"{}\" is not a built-in mesh (known: {})",
                            b.get_ref(),
                            BuiltinMesh::ALL.map(|m| m.name()).join(", ")
                        ),
                    ))
                }
            },
            (None, Some(o)) => {
                let rel = Path::new(o.get_ref());
                if o.get_ref().trim().is_empty() {
                    return Err(at(o.span(), "[mesh] obj is empty".into()));
                }
                let resolved = base_dir.join(rel);
                match std::fs::canonicalize(&resolved) {
                    Ok(p) if p.is_file() => MeshSource::Obj(p),
                    Ok(p) => {
                        return Err(at(
                            o.span(),
                            format!(
                                "[mesh] obj = \"{}\": {} is not a file",
                                o.get_ref(),
                                p.display()
                            ),
                        ))
                    }
                    Err(_) => {
                        return Err(SceneError::NotFound {
                            path: resolved,
                            what: "OBJ file",
                            referenced_by: Some(format!(
                                "{label}:{}: [mesh] obj = \"{}\"",
                                line_of(o.span()),
                                o.get_ref()
                            )),
                        })
                    }
                }
            }
            (Some(_), Some(_)) => {
                return Err(at(
                    mesh_span,
                    "[mesh] has both `builtin` and `obj`; give exactly one".into(),
                ))
            }
            (None, None) => {
                return Err(at(
                    mesh_span,
                    "[mesh] needs one of `builtin = \"blob\"` or `obj = \"path.obj\"`".into(),
                ))
            }
        };

        let base_camera = match &mesh_source {
            MeshSource::Builtin(b) => b.camera(),
            MeshSource::Obj(_) | MeshSource::Given(_) => CameraDesc::default(),
        };
        let (camera, frame_camera) = match raw.camera {
            None => (base_camera, matches!(mesh_source, MeshSource::Obj(_))),
            Some(c) => {
                let c_span = c.span();
                let c = c.into_inner();
                let mut cam = base_camera;
                let frame = match (c.eye, c.target) {
                    (Some(e), Some(t)) => {
                        cam.eye = e.into_inner();
                        cam.target = t.into_inner();
                        false
                    }
                    (None, None) => matches!(mesh_source, MeshSource::Obj(_)),
                    (Some(s), None) | (None, Some(s)) => {
                        return Err(at(
                            s.span(),
                            "[camera] eye and target go together: give both or neither".into(),
                        ))
                    }
                };
                if let Some(u) = c.up {
                    cam.up = u;
                }
                if let Some(f) = c.fov_y_deg {
                    cam.fov_y_deg = f;
                }
                if let Some(n) = c.near {
                    cam.near = n;
                }
                if let Some(f) = c.far {
                    cam.far = f;
                }
                // With framing, eye/target are placeholders; check the rest on a valid pair.
                let mut check = cam;
                if frame {
                    check.eye = [0.0, 0.0, 1.0];
                    check.target = [0.0; 3];
                }
                check.validate(label).map_err(|e| match e {
                    SceneError::Invalid { message, .. } => at(c_span.clone(), message),
                    e => e,
                })?;
                (cam, frame)
            }
        };

        let size = match raw.output.and_then(|o| o.into_inner().size) {
            None => DEFAULT_SIZE,
            Some(s) => {
                let [w, h] = *s.get_ref();
                if w == 0 || h == 0 {
                    return Err(at(
                        s.span(),
                        format!("[output] size = [{w}, {h}]: both must be at least 1"),
                    ));
                }
                (w, h)
            }
        };

        let needs = match raw.needs {
            None => Needs::default(),
            Some(n) => {
                let n = n.into_inner();
                let tessellation = match n.tessellation {
                    None => None,
                    Some(t) => {
                        if t.get_ref().levels.is_empty() {
                            return Err(at(
                                t.span(),
                                "[needs] tessellation levels is empty; leave `tessellation` out \
                                 for no tessellation"
                                    .into(),
                            ));
                        }
                        Some(t.into_inner())
                    }
                };
                let (ao_span, ao) = match n.ao {
                    None => (0..0, vec![]),
                    Some(a) => (a.span(), a.into_inner()),
                };
                for (i, m) in ao.iter().enumerate() {
                    if ao[..i].contains(m) {
                        return Err(at(ao_span, format!("[needs] ao lists \"{m}\" twice")));
                    }
                }
                Needs { tessellation, ao }
            }
        };

        Ok(Scene {
            name,
            mesh_source,
            camera,
            frame_camera,
            size,
            needs,
            file: None,
        })
    }

    /// The description as TOML that [`from_toml_str`](Self::from_toml_str) reads back to the
    /// same scene (all keys explicit; an OBJ path absolute; eye/target left out when framed).
    pub fn to_toml_string(&self) -> String {
        let out = SceneTomlOut {
            name: self.name.clone(),
            mesh: MeshTomlOut {
                // A given mesh has no file or name to describe it: neither key is written, so
                // such a description does not read back (it is only ever shown).
                builtin: match &self.mesh_source {
                    MeshSource::Builtin(b) => Some(b.name().to_owned()),
                    MeshSource::Obj(_) | MeshSource::Given(_) => None,
                },
                obj: match &self.mesh_source {
                    MeshSource::Obj(p) => Some(p.display().to_string()),
                    MeshSource::Builtin(_) | MeshSource::Given(_) => None,
                },
            },
            camera: CameraTomlOut {
                eye: (!self.frame_camera).then_some(self.camera.eye),
                target: (!self.frame_camera).then_some(self.camera.target),
                up: self.camera.up,
                fov_y_deg: self.camera.fov_y_deg,
                near: self.camera.near,
                far: self.camera.far,
            },
            output: OutputTomlOut {
                size: [self.size.0, self.size.1],
            },
            needs: self.needs.clone(),
        };
        toml::to_string(&out).unwrap_or_else(|e| format!("# cannot serialize: {e}\n"))
    }

    /// Width / height.
    pub fn aspect(&self) -> f32 {
        self.size.0 as f32 / self.size.1.max(1) as f32
    }

    /// The camera to render `mesh` with: the described one, or one framing the mesh.
    pub fn camera_for(&self, mesh: &Mesh) -> CameraDesc {
        if self.frame_camera {
            self.camera.frame_mesh(mesh, self.aspect())
        } else {
            self.camera
        }
    }

    /// Loads and prepares the mesh. A scene that tessellates gets [`Mesh::weld_by_position`] and
    /// [`Mesh::rebuild_normals_area_weighted`] (PN needs one normal per position):
    /// [`NormalSource::RebuiltAreaWeighted`]. One that does not keeps the file's normals
    /// ([`NormalSource::FromFile`]), face normals where the file has none or for the hall
    /// ([`NormalSource::Face`]), or the blob's own smooth normals ([`NormalSource::Procedural`]).
    /// The showcase keeps its own normals either way
    /// ([`NormalSource::ProceduralSmoothAndFace`]): they are fit for PN, and rebuilding them
    /// would round its creases. The result is validated.
    pub fn load_mesh(&self) -> Result<PreparedMesh, SceneError> {
        let tess = self.needs.tessellation.is_some();
        let source = self.mesh_source.label();
        let (mesh, normals, warnings) = match &self.mesh_source {
            MeshSource::Builtin(b) => {
                let m = b.mesh();
                match b.normals() {
                    BuiltinNormals::SmoothAndFlat => {
                        (m, NormalSource::ProceduralSmoothAndFace, vec![])
                    }
                    _ if tess => {
                        let mut w = m.weld_by_position();
                        w.rebuild_normals_area_weighted();
                        (w, NormalSource::RebuiltAreaWeighted, vec![])
                    }
                    BuiltinNormals::Smooth => (m, NormalSource::Procedural, vec![]),
                    BuiltinNormals::Flat => (m, NormalSource::Face, vec![]),
                }
            }
            MeshSource::Obj(p) => {
                let loaded = obj::load_obj(p)?;
                let (mesh, normals) = if tess {
                    let mut w = loaded.mesh.weld_by_position();
                    w.rebuild_normals_area_weighted();
                    (w, NormalSource::RebuiltAreaWeighted)
                } else if loaded.had_normals {
                    (loaded.mesh, NormalSource::FromFile)
                } else {
                    (loaded.mesh.face_normals_flat(), NormalSource::Face)
                };
                (mesh, normals, loaded.warnings)
            }
            MeshSource::Given(_) => {
                return Err(SceneError::invalid(
                    source,
                    "a given mesh is prepared by the code that builds it, not loaded",
                ))
            }
        };
        mesh.validate(&source)?;
        let camera = self.camera_for(&mesh);
        camera.validate(&source)?;
        Ok(PreparedMesh {
            mesh,
            normals,
            camera,
            warnings,
            source,
        })
    }
}

// The file format. Spanned fields give error lines.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneToml {
    name: Option<Spanned<String>>,
    mesh: Spanned<MeshToml>,
    camera: Option<Spanned<CameraToml>>,
    output: Option<Spanned<OutputToml>>,
    needs: Option<Spanned<NeedsToml>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshToml {
    builtin: Option<Spanned<String>>,
    obj: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraToml {
    eye: Option<Spanned<[f32; 3]>>,
    target: Option<Spanned<[f32; 3]>>,
    up: Option<[f32; 3]>,
    fov_y_deg: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputToml {
    size: Option<Spanned<[u32; 2]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct NeedsToml {
    tessellation: Option<Spanned<TessNeeds>>,
    ao: Option<Spanned<Vec<AoMethod>>>,
}

#[derive(Serialize)]
struct SceneTomlOut {
    name: String,
    mesh: MeshTomlOut,
    camera: CameraTomlOut,
    output: OutputTomlOut,
    needs: Needs,
}

#[derive(Serialize)]
struct MeshTomlOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    builtin: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    obj: Option<String>,
}

#[derive(Serialize)]
struct CameraTomlOut {
    #[serde(skip_serializing_if = "Option::is_none")]
    eye: Option<[f32; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    target: Option<[f32; 3]>,
    up: [f32; 3],
    fov_y_deg: f32,
    near: f32,
    far: f32,
}

#[derive(Serialize)]
struct OutputTomlOut {
    size: [u32; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scene, SceneError> {
        Scene::from_toml_str(text, "s.toml", Path::new("."), "s")
    }

    #[test]
    fn minimal_and_defaults() {
        let s = parse("[mesh]\nbuiltin = \"blob\"\n").unwrap();
        assert_eq!(s.name, "s");
        assert_eq!(s.size, (1920, 1080));
        assert_eq!(s.camera, BuiltinMesh::Blob.camera());
        assert_eq!(s.needs, Needs::default());
        assert!(!s.frame_camera);
    }

    #[test]
    fn the_documented_example() {
        let s = parse(
            r#"name = "blob"
[mesh]
builtin = "blob"
[camera]
eye = [0, 0, 5]
target = [0, 0, 0]
[output]
size = [1920, 1080]
[needs]
tessellation = { levels = [1, 2, 3] }
ao = ["ssao", "hbao", "hbao+"]
"#,
        )
        .unwrap();
        assert_eq!(s.camera.eye, [0.0, 0.0, 5.0]);
        assert_eq!(s.camera.fov_y_deg, 45.0);
        assert_eq!(s.camera.near, 1.0);
        assert_eq!(s.camera.far, 2000.0);
        assert_eq!(s.needs.tessellation.as_ref().unwrap().levels, vec![1, 2, 3]);
        assert_eq!(s.needs.ao, AoMethod::ALL.to_vec());
    }

    #[test]
    fn errors_have_lines() {
        let cases = [
            (
                "[mesh]\nbuiltin = \"blob\"\ncolour = 1\n",
                3,
                "unknown field",
            ),
            ("[mesh]\nbuiltin = \"cube\"\n", 2, "not a built-in mesh"),
            (
                "[mesh]\nbuiltin = \"blob\"\n[camera]\neye = [1, 2, 3]\n",
                4,
                "both or neither",
            ),
            (
                "[mesh]\nbuiltin = \"blob\"\n[camera]\nfov_y_deg = 0\n",
                3,
                "fov_y_deg",
            ),
            (
                "[mesh]\nbuiltin = \"blob\"\n[needs]\nao = [\"ssao\", \"ssao\"]\n",
                4,
                "twice",
            ),
            (
                "[mesh]\nbuiltin = \"blob\"\n[needs]\nao = [\"hbao++\"]\n",
                4,
                "hbao++",
            ),
            (
                "[mesh]\nbuiltin = \"blob\"\n[needs]\ntessellation = { levels = [] }\n",
                4,
                "empty",
            ),
            (
                "[mesh]\nbuiltin = \"blob\"\n[output]\nsize = [0, 10]\n",
                4,
                "at least 1",
            ),
            ("name = 3\n[mesh]\nbuiltin = \"blob\"\n", 1, "string"),
            ("[mesh]\n", 1, "needs one of"),
        ];
        for (text, line, what) in cases {
            let e = parse(text).unwrap_err();
            let msg = e.to_string();
            assert_eq!(e.line(), Some(line), "{text:?}: {msg}");
            assert!(msg.starts_with(&format!("s.toml:{line}: ")), "{msg}");
            assert!(msg.contains(what), "{text:?}: {msg}");
        }
    }

    #[test]
    fn camera_matrices() {
        let c = CameraDesc::default();
        let v = c.view_matrix();
        // The target lies straight ahead, down -Z in view space.
        let t = v.transform_point3(Vec3::ZERO);
        assert!((t - Vec3::new(0.0, 0.0, -5.0)).length() < 1e-6);
        let p = c.projection_matrix(16.0 / 9.0);
        // Near plane maps to -1, far to +1 (OpenGL).
        let near = p.project_point3(Vec3::new(0.0, 0.0, -1.0));
        let far = p.project_point3(Vec3::new(0.0, 0.0, -2000.0));
        assert!((near.z + 1.0).abs() < 1e-5 && (far.z - 1.0).abs() < 1e-4);
    }

    #[test]
    fn framing_fits() {
        let c = CameraDesc::default();
        let b = (Vec3::new(-1.0, -2.0, -1.0), Vec3::new(3.0, 2.0, 1.0));
        let f = c.framing(b, 16.0 / 9.0);
        assert_eq!(f.target, [1.0, 0.0, 0.0]);
        f.validate("f").unwrap();
        let vp = f.view_projection(16.0 / 9.0);
        for i in 0..8 {
            let corner = Vec3::new(
                if i & 1 == 0 { b.0.x } else { b.1.x },
                if i & 2 == 0 { b.0.y } else { b.1.y },
                if i & 4 == 0 { b.0.z } else { b.1.z },
            );
            let ndc = vp.project_point3(corner);
            assert!(ndc.abs().max_element() < 1.0, "{corner} -> {ndc}");
        }
        // Tiny meshes stay beyond the near plane.
        let tiny = c.framing((Vec3::splat(-1e-6), Vec3::splat(1e-6)), 1.0);
        let d = (Vec3::from(tiny.eye) - Vec3::from(tiny.target)).length();
        assert!(d > c.near);
    }

    #[test]
    fn builtin_catalogue() {
        for name in Scene::builtin_names() {
            let s = Scene::builtin(name).unwrap();
            assert_eq!(&s.name, name);
            s.camera.validate(name).unwrap();
            let back = parse(&s.to_toml_string()).unwrap();
            assert_eq!(
                back,
                Scene {
                    name: s.name.clone(),
                    ..s.clone()
                }
            );
        }
        assert!(Scene::builtin("nope").is_none());
        let e = Scene::resolve("nope").unwrap_err().to_string();
        assert!(e.contains("showcase, blob, blob-ao, hall"), "{e}");
        let e = Scene::resolve("missing/x.toml").unwrap_err().to_string();
        assert!(
            e.contains("missing/x.toml: scene description not found"),
            "{e}"
        );
    }

    #[test]
    fn resolve_takes_an_obj_file_and_refuses_other_files() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("Tri.OBJ");
        std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let s = Scene::resolve(obj.to_str().unwrap()).unwrap();
        assert_eq!(s.name, "Tri");
        assert!(s.frame_camera && s.file.is_none());
        assert_eq!((s.size, &s.needs), (DEFAULT_SIZE, &Needs::default()));
        assert!(matches!(&s.mesh_source, MeshSource::Obj(p) if p.is_absolute()));
        let e = Scene::resolve("missing/x.obj").unwrap_err().to_string();
        assert!(e.contains("missing/x.obj: OBJ file not found"), "{e}");
        let txt = dir.path().join("scene.txt");
        std::fs::write(&txt, "[mesh]\nbuiltin = \"blob\"\n").unwrap();
        let e = Scene::resolve(txt.to_str().unwrap())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("scene.txt: not a scene") && e.contains("(.obj)"),
            "{e}"
        );
    }
}
