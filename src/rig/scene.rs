//! A scene set up for rendering: resolved, sized, its mesh prepared, its tessellation level
//! checked ([`SceneSetup`]); the geometry each profile draws, with the tessellation that profile
//! uses ([`SceneGeometry`]: gl4 hardware patches at the level of nearest triangle count, webgl1
//! the CPU lattice); and a scene drawn once into a G-buffer ([`DrawnScene`], what the AO
//! sweeps and benchmarks time their passes over).

use super::{Backend, Rig};
use crate::faults::ThesisFault;
use crate::measure::timing::{OutsideFrame, OutsideFrameTime};
use crate::passes::geometry::{GBufferData, GeometryPass, Surface};
use crate::passes::port::{Capability, Cause, Fallback, PortChange};
use crate::passes::tess_instanced;
use crate::passes::tessellate::{self, Gl4TessCounts};
use crate::passes::{FrameParams, PassId, PassRecord};
use crate::render::native::NativeGpu;
use crate::render::{Gpu, GpuMesh, Spacing};
use crate::scene::{Mesh, MeshSource, PreparedMesh, Region, Scene};
use crate::tess::{EdgeSearch, TessMode, TessOptions};
use anyhow::{bail, Context, Result};
use std::time::Instant;

/// A scene ready to render: its description (size and needs final) and its prepared mesh.
pub struct SceneSetup {
    pub scene: Scene,
    pub prepared: PreparedMesh,
    /// The webgl1 lattice level it tessellates at (its highest requested level), or None.
    pub tess_level: Option<u32>,
}

impl SceneSetup {
    /// Loads and prepares `scene`'s mesh. An error when the size is empty or the webgl1 CPU
    /// lattice cannot take the scene's tessellation level.
    pub fn new(scene: Scene) -> Result<SceneSetup> {
        SceneSetup::check(&scene)?;
        let prepared = scene.load_mesh()?;
        SceneSetup::from_prepared(scene, prepared)
    }

    /// A scene whose mesh the caller prepared (a stiff case's own mesh, or a scene's mesh moved
    /// or scaled), with the same checks as [`SceneSetup::new`].
    pub fn from_prepared(scene: Scene, prepared: PreparedMesh) -> Result<SceneSetup> {
        let tess_level = SceneSetup::check(&scene)?;
        Ok(SceneSetup {
            scene,
            prepared,
            tess_level,
        })
    }

    /// The size and tessellation checks; the webgl1 lattice level.
    fn check(scene: &Scene) -> Result<Option<u32>> {
        let (width, height) = scene.size;
        if width == 0 || height == 0 {
            bail!("--size {width}x{height}: width and height must be at least 1");
        }
        let tess_level = match &scene.needs.tessellation {
            None => None,
            Some(t) => {
                let level = t.levels.iter().copied().max().unwrap_or(0);
                Some(
                    crate::tess::lattice_level(level as f32)
                        .with_context(|| format!("scene `{}`", scene.name))?,
                )
            }
        };
        Ok(tess_level)
    }

    pub fn size(&self) -> (u32, u32) {
        self.scene.size
    }

    pub fn mesh(&self) -> &Mesh {
        &self.prepared.mesh
    }

    /// The frame every pass of this scene renders.
    pub fn frame(&self) -> FrameParams {
        let (w, h) = self.scene.size;
        FrameParams::from_camera(&self.prepared.camera, w, h)
    }

    /// The region of each triangle of the mesh as drawn, where the scene defines regions
    /// (the built-in hall, untessellated); None otherwise.
    pub fn regions(&self) -> Option<Vec<Region>> {
        let MeshSource::Builtin(b) = &self.scene.mesh_source else {
            return None;
        };
        if self.tess_level.is_some() {
            return None;
        }
        b.regions()
            .filter(|r| r.len() == self.mesh().triangle_count())
    }

    /// The mesh the AO ground truth traces, and what it is, for the record. Untessellated: the
    /// scene's mesh (None: use it as is). Tessellated: the CPU PN lattice at the webgl1 level
    /// (gl4 renders the hardware level of nearest triangle count; the lattice is the closest
    /// CPU mesh).
    pub fn truth_mesh(&self) -> Result<(Option<Mesh>, String)> {
        let mesh = self.mesh();
        match self.tess_level {
            None => Ok((
                None,
                format!(
                    "the scene's mesh as uploaded ({} triangles)",
                    mesh.triangle_count()
                ),
            )),
            Some(level) => {
                let m = crate::tess::tessellate(mesh, &one_shot(level))?.to_mesh();
                let note = format!(
                    "the CPU PN lattice at level {level} ({} triangles), one-shot: the webgl1 mesh, \
                     traced from its own G-buffer, drawn on gl4 (gl4's hardware tessellation at the \
                     paired level puts its surface slightly elsewhere, so gl4's surface is not \
                     traced exactly)",
                    m.triangle_count()
                );
                Ok((Some(m), note))
            }
        }
    }
}

fn one_shot(level: u32) -> TessOptions {
    TessOptions {
        level,
        mode: TessMode::OneShot,
        threads: 1,
    }
}

/// The tessellate pass as prepared for one profile: what to upload, how the geometry pass draws
/// it, the pass's record, and the work done once per level change (webgl1's CPU lattice).
struct Tessellation {
    mesh: Mesh,
    surface: Surface,
    record: PassRecord,
    level_change: Vec<OutsideFrameTime>,
}

/// gl4: the hardware level whose triangle count is nearest the webgl1 lattice level's.
fn gl4_tessellation(gpu: &mut NativeGpu, mesh: &Mesh, lattice_level: u32) -> Result<Tessellation> {
    let spacing = Spacing::EqualSpacing;
    let counts = Gl4TessCounts::measure(gpu, spacing)?;
    let level = counts.nearest_to_lattice(lattice_level);
    let program = gpu.tess_program(spacing)?;
    Ok(Tessellation {
        mesh: tessellate::patch_mesh(mesh),
        surface: Surface::Patches {
            program,
            level: level as f32,
        },
        record: PassRecord {
            pass: PassId::Tessellate,
            fallbacks: vec![],
            params: serde_json::json!({
                "path": "hardware: GL_PATCHES, pn.tesc sets the levels, pn.tese evaluates the PN patch (runs inside the geometry pass)",
                "spacing": spacing.glsl(),
                "level": level,
                "triangles_per_patch": counts.at(level as f32),
                "paired_with_webgl1_lattice_level": lattice_level,
                "lattice_triangles_per_patch": 4u64.pow(lattice_level),
                "pairing": "the hardware level of nearest triangle count (hardware levels and lattice levels are different tessellations)",
                "triangles": counts.at(level as f32) * mesh.triangle_count() as u64,
            }),
        },
        level_change: vec![],
    })
}

/// webgl1: the CPU lattice, one-shot, timed (median of `runs`) as the cost of a level change;
/// its edges found by `edge_search` (the thesis' linear scan under its fault).
fn webgl1_tessellation(
    mesh: &Mesh,
    level: u32,
    runs: usize,
    edge_search: EdgeSearch,
) -> Result<Tessellation> {
    let mut samples = Vec::new();
    let mut out = crate::tess::tessellate_one_shot(mesh, level, edge_search)?;
    for _ in 0..runs.max(1) {
        let start = Instant::now();
        out = crate::tess::tessellate_one_shot(mesh, level, edge_search)?;
        samples.push(start.elapsed().as_secs_f64() * 1e3);
    }
    Ok(Tessellation {
        mesh: out.to_mesh(),
        surface: Surface::Triangles,
        record: PassRecord {
            pass: PassId::Tessellate,
            fallbacks: vec![Fallback::new(
                PortChange::TessellationOnCpu,
                Cause::api(
                    Capability::TessellationShaders,
                    crate::webgl1::rules::NO_TESSELLATION.id,
                ),
                "the original PN patch evaluated on the CPU on the lattice of L midpoint splits \
                 (one-shot), uploaded as triangles",
            )],
            params: serde_json::json!({
                "path": "cpu lattice, one-shot",
                "level": level,
                "triangles_per_patch": 4u64.pow(level),
                "triangles": out.triangle_count(),
                "vertices": out.vertex_count(),
                "threads": 1,
                "edge_search": match edge_search {
                    EdgeSearch::Sorted => "half-edges counting-sorted by vertex (linear time)",
                    EdgeSearch::LinearScan => "thesis fault quadratic-edge-search: each edge looked up by a linear scan (quadratic time)",
                },
            }),
        },
        level_change: vec![OutsideFrameTime::from_samples(
            OutsideFrame::CpuTessellation,
            samples,
        )],
    })
}

/// webgl2, which has no tessellation stages: PN in the vertex shader, instanced a patch
/// ([`crate::passes::tess_instanced`]). Its corners go up once; nothing is timed outside the
/// frame but the upload.
fn webgl2_tessellation(gpu: &mut dyn Gpu, mesh: &Mesh, level: u32) -> Result<Tessellation> {
    let (lattice_mesh, surface, record) = tess_instanced::surface(gpu, mesh, level)?;
    Ok(Tessellation {
        mesh: lattice_mesh,
        surface,
        record,
        level_change: vec![],
    })
}

/// webgpu: the PN patches evaluated on the lattice by the WGSL compute pass
/// (`wgsl/pn_compute.wgsl`), what a WebGPU port does without tessellation stages; the mesh is
/// read back and uploaded as the vertex buffer (a port binds the storage buffer as its vertex
/// buffer: the same vertices, without the round trip).
fn webgpu_tessellation(gpu: &mut NativeGpu, mesh: &Mesh, level: u32) -> Result<Tessellation> {
    let start = Instant::now();
    let tessellated = crate::passes::tess_compute::tessellated_mesh(gpu, mesh, level)?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(Tessellation {
        record: PassRecord {
            pass: PassId::Tessellate,
            fallbacks: vec![Fallback::new(
                PortChange::TessellationInComputePass,
                Cause::api_without_rule(Capability::TessellationShaders),
                "PN evaluated by a WGSL compute pass on the lattice, written to a storage buffer",
            )],
            params: serde_json::json!({
                "path": "WGSL compute pass (wgsl/pn_compute.wgsl through naga's GLSL 4.30): one \
                         invocation per (patch, lattice point) into a storage buffer, read back and \
                         uploaded as the vertex buffer",
                "level": level,
                "lattice_triangles_per_patch": 4u64.pow(level),
                "triangles": tessellated.triangle_count(),
                "compute_and_readback_ms": ms,
            }),
        },
        mesh: tessellated,
        surface: Surface::Triangles,
        level_change: vec![],
    })
}

/// The thesis' webgl1 mesh (its fault `vvtvn-split`): the OBJ's vertices as the loader splits
/// them by reference, with the file's normals (face normals where it has none), not welded.
fn file_split_mesh(path: &std::path::Path) -> Result<Mesh> {
    let loaded = crate::scene::load_obj(path)?;
    Ok(if loaded.had_normals {
        loaded.mesh
    } else {
        loaded.mesh.face_normals_flat()
    })
}

/// A scene's geometry on one rig: the mesh uploaded (tessellated as the rig's profile does) and
/// how the geometry pass draws it.
pub struct SceneGeometry {
    mesh: GpuMesh,
    surface: Surface,
    /// The tessellate pass's record, when the scene tessellates.
    pub tess_record: Option<PassRecord>,
    /// Costs outside the frame: webgl1's CPU tessellation (median of `cpu_runs`), the upload.
    pub outside_frame: Vec<OutsideFrameTime>,
}

impl SceneGeometry {
    /// Tessellate `setup`'s mesh for `rig`'s profile (when the scene tessellates) and upload it,
    /// the upload timed between two finishes. Makes the rig current.
    pub fn upload(rig: &mut Rig, setup: &SceneSetup, cpu_runs: usize) -> Result<SceneGeometry> {
        rig.make_current()?;
        let faults = rig.gpu().thesis_faults();
        let split = match &setup.scene.mesh_source {
            MeshSource::Obj(path) if faults.contains(ThesisFault::VvtvnSplit) => {
                Some(file_split_mesh(path)?)
            }
            _ => None,
        };
        let mesh = split.as_ref().unwrap_or(setup.mesh());
        let edge_search = if faults.contains(ThesisFault::QuadraticEdgeSearch) {
            EdgeSearch::LinearScan
        } else {
            EdgeSearch::Sorted
        };
        let tess = match setup.tess_level {
            None => None,
            // Each profile's own tessellation, by its backend.
            Some(level) => Some(match rig.backend() {
                Backend::Gl4(gpu) => gl4_tessellation(gpu, mesh, level)?,
                Backend::Webgl1(_) => webgl1_tessellation(mesh, level, cpu_runs, edge_search)?,
                Backend::Webgl2(gpu) => webgl2_tessellation(gpu, mesh, level)?,
                Backend::Webgpu(gpu) => webgpu_tessellation(gpu, mesh, level)?,
            }),
        };
        let gpu = rig.gpu();
        gpu.finish();
        let start = Instant::now();
        let mesh = gpu.upload_mesh(tess.as_ref().map_or(mesh, |t| &t.mesh))?;
        gpu.finish();
        let upload_ms = start.elapsed().as_secs_f64() * 1e3;
        let (surface, tess_record, mut outside_frame) = match tess {
            Some(t) => (t.surface, Some(t.record), t.level_change),
            None => (Surface::Triangles, None, vec![]),
        };
        outside_frame.push(OutsideFrameTime::from_samples(
            OutsideFrame::Upload,
            vec![upload_ms],
        ));
        Ok(SceneGeometry {
            mesh,
            surface,
            tess_record,
            outside_frame,
        })
    }

    /// Draw it through the geometry pass into its G-buffer.
    pub fn draw(
        &self,
        gpu: &mut dyn Gpu,
        geometry: &GeometryPass,
        frame: &FrameParams,
    ) -> Result<()> {
        geometry.draw_surface(gpu, &self.mesh, frame, &self.surface)
    }

    /// Draw copies of it, each moved by one of `offsets` (see
    /// [`GeometryPass::draw_surface_copies`]).
    pub fn draw_copies(
        &self,
        gpu: &mut dyn Gpu,
        geometry: &GeometryPass,
        frame: &FrameParams,
        offsets: &[glam::Vec3],
    ) -> Result<()> {
        geometry.draw_surface_copies(gpu, &self.mesh, frame, &self.surface, offsets)
    }

    /// The uploaded mesh (for the geometry pass's record).
    pub fn gpu_mesh(&self) -> &GpuMesh {
        &self.mesh
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_mesh(self.mesh);
        self.surface.free(gpu);
    }
}

/// A scene drawn once into a geometry pass's G-buffer on one rig, for timing AO passes over it.
pub struct DrawnScene {
    pub geometry: GeometryPass,
    scene: SceneGeometry,
}

impl DrawnScene {
    /// Upload `setup`'s geometry (webgl1's CPU tessellation timed once) and draw it. Makes the
    /// rig current.
    pub fn new(rig: &mut Rig, setup: &SceneSetup) -> Result<DrawnScene> {
        let scene = SceneGeometry::upload(rig, setup, 1)?;
        let (w, h) = setup.size();
        let gpu = rig.gpu();
        let geometry = GeometryPass::new(gpu, w, h)?;
        scene.draw(gpu, &geometry, &setup.frame())?;
        gpu.finish();
        Ok(DrawnScene { geometry, scene })
    }

    /// The G-buffer read back (linear depth decoded with `far`).
    pub fn read_gbuffer(&self, gpu: &mut dyn Gpu, far: f32) -> Result<GBufferData> {
        self.geometry.read(gpu, far)
    }

    pub fn delete(self, gpu: &mut dyn Gpu) {
        self.scene.delete(gpu);
        self.geometry.delete(gpu);
    }
}
