//! PN tessellation in the WebGL 1 vertex shader: the GPU path the thesis said WebGL 1 cannot do.
//!
//! WebGL 1 has no tessellation stages, but a vertex shader can evaluate a PN patch at any point
//! it is given. `glsl_es2/pn_lattice.vert` receives one point of the barycentric lattice of `L`
//! midpoint splits (the lattice of [`crate::tess::cpu::Lattice`]: `4^L` triangles per patch, the
//! same triangle order) and the patch's three corners and sanitized normals, and evaluates the
//! **original** PN patch there with the steps of [`crate::pn`] (`glsl_shared/pn.glsl`, which
//! `glsl_gl4/pn.{tesc,tese}` use too). Every vertex rebuilds the patch's control points
//! (there is no TCS to share them in), and lattice points are not shared between triangles:
//! `3·4^L` vertex invocations per patch.
//!
//! Two ways to feed it, chosen from the extensions the tier granted:
//!
//! - **instanced** (ANGLE_instanced_arrays): one instance per patch. Attribute 0 `aLattice` per
//!   vertex from a small lattice buffer (`3·4^L` vertices, 16 bytes each, one block per level);
//!   attributes 1–6 (`aP0..aP2`, `aN0..aN2`) per instance (divisor 1) from one corner buffer
//!   uploaded once. A level change only moves attribute 0 to another block of the lattice
//!   buffer: levels 0–3 are uploaded with the corners, higher ones on [`VertexShaderTess::prepare`].
//! - **replicated** (no instancing, e.g. tier `min`): every vertex carries the lattice point and
//!   the six corner attributes (92 bytes), `3·4^L` vertices per patch, drawn with `drawArrays`
//!   in chunks of at most [`REPLICATED_CHUNK_BYTES`] (no indices, so no 16-bit index limit).
//!   That buffer depends on the level: a level change re-uploads it ([`VertexShaderTess::prepare`]).
//!
//! Seven attributes fit the `min` tier's MAX_VERTEX_ATTRIBS 8 (the capture variant uses the
//! eighth for the patch number); the vertex shader needs 11 uniform vectors (128 under `min`).
//! Positions at lattice points shared by two patches are evaluated by each patch, so the surface
//! is watertight only to rounding (the CPU path evaluates shared edge points once).
//!
//! Agreement with the CPU path: WebGL 1 has no transform feedback, so [`VertexShaderTess::capture`]
//! draws every (patch, lattice point) as a point into its own texel (the `PN_CAPTURE` variant of
//! the same shader; `pn_capture.frag` writes the f32's IEEE bytes into RGBA8, because
//! `gl_FragColor` is mediump in GLSL ES 1.00 and this machine's Mesa lowers some float-target
//! writes to fp16), and tests compare those with [`crate::pn::PnPatch`] at the same barycentrics.

use std::cell::Cell;

use super::geometry::GeometryPass;
use super::port::{Capability, Cause, Fallback, PortChange};
use super::{FrameParams, PassId, PassRecord};
use crate::profile::Extension;
use crate::render::webgl1::Webgl1Gpu;
use crate::render::{ColorFormat, Gpu, Program, Uniform};
use crate::scene::Mesh;
use crate::tess::cpu::Lattice;
use crate::tess::MAX_LEVEL;
use anyhow::{bail, Result};
use glam::Vec3;
use serde_json::json;

/// Attribute names, bound to locations 0.. in this order.
pub const LATTICE_ATTRIBUTES: [&str; 7] = ["aLattice", "aP0", "aP1", "aP2", "aN0", "aN1", "aN2"];
/// The capture variant's attributes: the above and the patch number.
pub const CAPTURE_ATTRIBUTES: [&str; 8] = [
    "aLattice", "aP0", "aP1", "aP2", "aN0", "aN1", "aN2", "aPatch",
];
/// Vertex uniform vectors the render variant uses (mat4 + mat4 + mat3).
pub const VERTEX_UNIFORM_VECTORS: u32 = 11;
/// Levels whose lattice blocks the instanced path uploads up front.
pub const EAGER_LEVELS: u32 = 3;
/// Largest vertex buffer of one replicated draw.
pub const REPLICATED_CHUNK_BYTES: usize = 32 << 20;
/// Most vertices one instanced draw covers (instances are split into several draws beyond).
pub const INSTANCED_DRAW_VERTICES: usize = 1 << 24;

/// Floats of one patch's corner data: p0 p1 p2 n0 n1 n2 (3 each) and the patch number.
const CORNER_FLOATS: usize = 19;
/// Floats of one lattice vertex: (u, v, w, point id).
const LATTICE_FLOATS: usize = 4;
/// Floats of one replicated vertex.
const REPLICATED_FLOATS: usize = LATTICE_FLOATS + CORNER_FLOATS;
/// Capture target width (a power of two: the shader's division by it is exact).
const CAPTURE_WIDTH: u32 = 2048;

/// How the corners reach the vertex shader.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VsFeed {
    /// ANGLE_instanced_arrays: corners per instance, lattice per vertex.
    Instanced,
    /// Corners copied into every vertex.
    Replicated,
}

impl VsFeed {
    pub fn name(self) -> &'static str {
        match self {
            VsFeed::Instanced => "instanced",
            VsFeed::Replicated => "replicated",
        }
    }
}

/// One replicated draw: a buffer of `vertices` interleaved vertices.
#[derive(Debug)]
struct ReplicatedChunk {
    buffer: glow::NativeBuffer,
    vertices: usize,
}

/// The vertex-shader tessellation of one mesh, ready to draw into a [`GeometryPass`].
pub struct VertexShaderTess {
    program: Program,
    capture_program: Cell<Option<Program>>,
    feed: VsFeed,
    /// Why this feed was chosen (for the record).
    why: String,
    /// What chose the replicated feed: the tier (no instancing) or the command.
    replicated_by: Cause,
    patches: usize,
    /// 19 floats a patch (CPU copy: the replicated buffers are built from it per level).
    corners: Vec<f32>,
    /// Instanced: the per-instance buffer.
    corner_buffer: Option<glow::NativeBuffer>,
    /// Instanced: lattice block per level (buffer, vertices).
    lattice: Vec<Option<(glow::NativeBuffer, usize)>>,
    /// Replicated: the chunks per level.
    replicated: Vec<Option<Vec<ReplicatedChunk>>>,
    /// Bytes currently uploaded.
    uploaded_bytes: usize,
    max_vertex_attribs: u32,
}

/// What [`VertexShaderTess::capture`] read back: the world position and unit normal the shader
/// evaluated at every lattice point of every patch, slot `patch · points + point id` (ids of
/// [`Lattice`]: `(i, j)` row by row).
#[derive(Debug, Clone)]
pub struct VsCapture {
    pub level: u32,
    pub points_per_patch: usize,
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    /// Slots that no point wrote (should be none).
    pub unwritten: usize,
}

/// The barycentric `(u, v, w)` of every lattice point of `level`, by [`Lattice`] point id
/// (`(i, j)` row by row, `u = i/n`, `v = j/n`, `w = (n−i−j)/n`, exact in f32).
pub fn lattice_coords(level: u32) -> Vec<Vec3> {
    let n = 1u32 << level;
    let nf = n as f32;
    let mut out = Vec::with_capacity(((n + 1) * (n + 2) / 2) as usize);
    for i in 0..=n {
        for j in 0..=n - i {
            out.push(Vec3::new(
                i as f32 / nf,
                j as f32 / nf,
                (n - i - j) as f32 / nf,
            ));
        }
    }
    out
}

/// The level's lattice as a triangle list of `(u, v, w, point id)`, in [`Lattice`] order.
fn lattice_vertices(level: u32) -> Vec<f32> {
    let lat = Lattice::new(level);
    let coords = lattice_coords(level);
    let mut out = Vec::with_capacity(lat.triangles.len() * 3 * LATTICE_FLOATS);
    for t in &lat.triangles {
        for &id in t {
            let c = coords[id as usize];
            out.extend_from_slice(&[c.x, c.y, c.z, id as f32]);
        }
    }
    out
}

fn f32_bytes(v: &[f32]) -> &[u8] {
    // SAFETY: f32 has no invalid bit patterns and u8 has alignment 1; GL reads native order.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

fn check_level(level: u32) -> Result<()> {
    if level > MAX_LEVEL {
        bail!(
            "vertex-shader tessellation level {level} is above the maximum {MAX_LEVEL} \
             (the lattice of {MAX_LEVEL} midpoint splits)"
        );
    }
    Ok(())
}

impl VertexShaderTess {
    /// Compile `pn_lattice.vert` + `geometry.frag`, pick the feed from the enabled extensions
    /// (instanced with ANGLE_instanced_arrays, else replicated) and, for instanced, upload the
    /// corner buffer and the lattices of levels 0–3. Replicated uploads per level
    /// ([`prepare`](Self::prepare)).
    pub fn new(gpu: &mut Webgl1Gpu, mesh: &Mesh) -> Result<VertexShaderTess> {
        Self::with_feed(gpu, mesh, None)
    }

    /// As [`new`](Self::new), with the feed forced (`Some(VsFeed::Instanced)` fails where the
    /// tier lacks the extension; `Some(VsFeed::Replicated)` runs without it anywhere).
    pub fn with_feed(
        gpu: &mut Webgl1Gpu,
        mesh: &Mesh,
        feed: Option<VsFeed>,
    ) -> Result<VertexShaderTess> {
        let tier = gpu.tier().clone();
        let needed = LATTICE_ATTRIBUTES.len() as u32;
        if tier.max_vertex_attribs < needed {
            bail!(
                "vertex-shader tessellation needs {needed} vertex attributes (aLattice, 3 corners, \
                 3 normals); tier `{}` has MAX_VERTEX_ATTRIBS {}",
                tier.name,
                tier.max_vertex_attribs
            );
        }
        if tier.max_vertex_uniform_vectors < VERTEX_UNIFORM_VECTORS {
            bail!(
                "vertex-shader tessellation needs {VERTEX_UNIFORM_VECTORS} vertex uniform vectors; \
                 tier `{}` has MAX_VERTEX_UNIFORM_VECTORS {}",
                tier.name,
                tier.max_vertex_uniform_vectors
            );
        }
        let corners = corner_data(mesh)?;
        let has_instancing = gpu
            .gate_ref()
            .enabled_extensions()
            .contains(&Extension::ANGLE_instanced_arrays);
        let replicated_by = match feed {
            Some(VsFeed::Replicated) => Cause::Asked,
            _ => Cause::tier(Capability::Instancing),
        };
        let (feed, why) = match (feed, has_instancing) {
            (None | Some(VsFeed::Instanced), true) => (
                VsFeed::Instanced,
                "ANGLE_instanced_arrays enabled: one instance per patch, corners per instance"
                    .to_string(),
            ),
            (Some(VsFeed::Instanced), false) => bail!(
                "vertex-shader tessellation, instanced: needs ANGLE_instanced_arrays, which tier \
                 `{}` does not grant",
                tier.name
            ),
            (None, false) => (
                VsFeed::Replicated,
                format!(
                    "tier `{}` does not grant ANGLE_instanced_arrays: the 6 corner attributes are \
                     replicated into every vertex (3·4^L per patch, 92 bytes each) and a level \
                     change re-uploads them",
                    tier.name
                ),
            ),
            (Some(VsFeed::Replicated), _) => (
                VsFeed::Replicated,
                "replicated feed requested: the 6 corner attributes in every vertex".to_string(),
            ),
        };
        let program = gpu.program("pn_lattice.vert", "geometry.frag", &LATTICE_ATTRIBUTES)?;
        let levels = MAX_LEVEL as usize + 1;
        let mut tess = VertexShaderTess {
            program,
            capture_program: Cell::new(None),
            feed,
            why,
            replicated_by,
            patches: mesh.triangle_count(),
            corners,
            corner_buffer: None,
            lattice: (0..levels).map(|_| None).collect(),
            replicated: (0..levels).map(|_| None).collect(),
            uploaded_bytes: 0,
            max_vertex_attribs: tier.max_vertex_attribs,
        };
        if feed == VsFeed::Instanced {
            for level in 0..=EAGER_LEVELS {
                tess.prepare(gpu, level)?;
            }
        }
        Ok(tess)
    }

    pub fn feed(&self) -> VsFeed {
        self.feed
    }

    pub fn patches(&self) -> usize {
        self.patches
    }

    /// Bytes of vertex data on the GPU now.
    pub fn uploaded_bytes(&self) -> usize {
        self.uploaded_bytes
    }

    /// Vertices the vertex shader runs per frame at `level`: `3·4^L` per patch.
    pub fn vertices_per_frame(&self, level: u32) -> usize {
        self.patches * 3 * (1usize << (2 * level))
    }

    /// Whether [`draw`](Self::draw) can draw `level` without an upload.
    pub fn is_prepared(&self, level: u32) -> bool {
        let l = level as usize;
        match self.feed {
            VsFeed::Instanced => {
                self.corner_buffer.is_some() && self.lattice.get(l).is_some_and(Option::is_some)
            }
            VsFeed::Replicated => self.replicated.get(l).is_some_and(Option::is_some),
        }
    }

    /// Upload what drawing at `level` needs and is not on the GPU yet: instanced, the corner
    /// buffer (once) and the level's lattice block; replicated, the level's replicated vertex
    /// buffers. A no-op when already prepared.
    pub fn prepare(&mut self, gpu: &mut Webgl1Gpu, level: u32) -> Result<()> {
        check_level(level)?;
        let l = level as usize;
        match self.feed {
            VsFeed::Instanced => {
                if self.corner_buffer.is_none() {
                    let g = gpu.gate();
                    let b = g.create_buffer()?;
                    g.bind_buffer(glow::ARRAY_BUFFER, Some(b))?;
                    g.buffer_data(
                        glow::ARRAY_BUFFER,
                        f32_bytes(&self.corners),
                        glow::STATIC_DRAW,
                    )?;
                    self.uploaded_bytes += self.corners.len() * 4;
                    self.corner_buffer = Some(b);
                }
                if self.lattice[l].is_none() {
                    let data = lattice_vertices(level);
                    let g = gpu.gate();
                    let b = g.create_buffer()?;
                    g.bind_buffer(glow::ARRAY_BUFFER, Some(b))?;
                    g.buffer_data(glow::ARRAY_BUFFER, f32_bytes(&data), glow::STATIC_DRAW)?;
                    self.uploaded_bytes += data.len() * 4;
                    self.lattice[l] = Some((b, data.len() / LATTICE_FLOATS));
                }
            }
            VsFeed::Replicated => {
                if self.replicated[l].is_some() {
                    return Ok(());
                }
                let lat = lattice_vertices(level);
                let per_patch = lat.len() / LATTICE_FLOATS;
                let patch_bytes = per_patch * REPLICATED_FLOATS * 4;
                let chunk_patches = (REPLICATED_CHUNK_BYTES / patch_bytes).max(1);
                let mut chunks = Vec::new();
                let mut data = Vec::with_capacity(
                    chunk_patches.min(self.patches) * per_patch * REPLICATED_FLOATS,
                );
                for first in (0..self.patches).step_by(chunk_patches) {
                    let count = chunk_patches.min(self.patches - first);
                    data.clear();
                    for p in first..first + count {
                        let c = &self.corners[p * CORNER_FLOATS..(p + 1) * CORNER_FLOATS];
                        for v in lat.chunks_exact(LATTICE_FLOATS) {
                            data.extend_from_slice(v);
                            data.extend_from_slice(c);
                        }
                    }
                    let g = gpu.gate();
                    let b = g.create_buffer()?;
                    g.bind_buffer(glow::ARRAY_BUFFER, Some(b))?;
                    g.buffer_data(glow::ARRAY_BUFFER, f32_bytes(&data), glow::STATIC_DRAW)?;
                    self.uploaded_bytes += data.len() * 4;
                    chunks.push(ReplicatedChunk {
                        buffer: b,
                        vertices: count * per_patch,
                    });
                }
                self.replicated[l] = Some(chunks);
            }
        }
        Ok(())
    }

    /// Delete every uploaded buffer (a later [`prepare`](Self::prepare) uploads again).
    pub fn release(&mut self, gpu: &mut Webgl1Gpu) {
        let g = gpu.gate();
        if let Some(b) = self.corner_buffer.take() {
            g.delete_buffer(b);
        }
        for (b, _) in self.lattice.iter_mut().filter_map(Option::take) {
            g.delete_buffer(b);
        }
        for chunks in self.replicated.iter_mut().filter_map(Option::take) {
            for c in chunks {
                g.delete_buffer(c.buffer);
            }
        }
        self.uploaded_bytes = 0;
    }

    /// Draw the mesh's PN surface at `level` into the G-buffer, the way [`GeometryPass`] draws
    /// a mesh (same targets, clears, uniforms and `geometry.frag`; two draws for the RGBA8
    /// layout). The level must be [`prepare`](Self::prepare)d (instanced: levels 0–3 always
    /// are).
    pub fn draw(
        &self,
        gpu: &mut Webgl1Gpu,
        geometry: &GeometryPass,
        frame: &FrameParams,
        level: u32,
    ) -> Result<()> {
        check_level(level)?;
        self.check_prepared(level)?;
        geometry.draw_with(gpu, &self.program, frame, |gpu| {
            self.issue(gpu, level, glow::TRIANGLES, false)
        })
    }

    fn check_prepared(&self, level: u32) -> Result<()> {
        if !self.is_prepared(level) {
            bail!(
                "vertex-shader tessellation ({}): level {level} is not uploaded; call prepare({level}) \
                 first{}",
                self.feed.name(),
                match self.feed {
                    VsFeed::Replicated => " (the replicated feed uploads 3·4^L vertices per patch per level)",
                    VsFeed::Instanced => "",
                }
            );
        }
        Ok(())
    }

    /// The draw calls of one pass over all patches, with the attribute set-up and its undoing.
    fn issue(&self, gpu: &mut Webgl1Gpu, level: u32, mode: u32, capture: bool) -> Result<()> {
        let l = level as usize;
        let attribs = if capture { 8 } else { 7 };
        if attribs > self.max_vertex_attribs {
            bail!(
                "vertex-shader tessellation capture needs {attribs} vertex attributes; the tier has \
                 MAX_VERTEX_ATTRIBS {}",
                self.max_vertex_attribs
            );
        }
        let g = gpu.gate();
        let result = (|| -> Result<()> {
            match self.feed {
                VsFeed::Instanced => {
                    let (lattice, count) = self.lattice[l].expect("checked prepared");
                    let corners = self.corner_buffer.expect("checked prepared");
                    g.bind_buffer(glow::ARRAY_BUFFER, Some(lattice))?;
                    g.enable_vertex_attrib_array(0)?;
                    g.vertex_attrib_pointer(0, 4, glow::FLOAT, false, 16, 0)?;
                    g.vertex_attrib_divisor_angle(0, 0)?;
                    let stride = (CORNER_FLOATS * 4) as i32;
                    let per_draw = (INSTANCED_DRAW_VERTICES / count).max(1);
                    for first in (0..self.patches).step_by(per_draw) {
                        let instances = per_draw.min(self.patches - first);
                        // WebGL 1 has no base instance: the per-instance pointers move instead.
                        let base = (first * CORNER_FLOATS * 4) as i32;
                        g.bind_buffer(glow::ARRAY_BUFFER, Some(corners))?;
                        for a in 1..attribs {
                            g.enable_vertex_attrib_array(a)?;
                            let size = if a == 7 { 1 } else { 3 };
                            let offset = base + 12 * (a as i32 - 1);
                            g.vertex_attrib_pointer(a, size, glow::FLOAT, false, stride, offset)?;
                            g.vertex_attrib_divisor_angle(a, 1)?;
                        }
                        g.draw_arrays_instanced_angle(mode, 0, count as i32, instances as i32)?;
                    }
                }
                VsFeed::Replicated => {
                    let chunks = self.replicated[l].as_ref().expect("checked prepared");
                    let stride = (REPLICATED_FLOATS * 4) as i32;
                    for c in chunks {
                        g.bind_buffer(glow::ARRAY_BUFFER, Some(c.buffer))?;
                        g.enable_vertex_attrib_array(0)?;
                        g.vertex_attrib_pointer(0, 4, glow::FLOAT, false, stride, 0)?;
                        for a in 1..attribs {
                            g.enable_vertex_attrib_array(a)?;
                            let size = if a == 7 { 1 } else { 3 };
                            let offset = 16 + 12 * (a as i32 - 1);
                            g.vertex_attrib_pointer(a, size, glow::FLOAT, false, stride, offset)?;
                        }
                        g.draw_arrays(mode, 0, c.vertices as i32)?;
                    }
                }
            }
            Ok(())
        })();
        // Leave attribute state as the other passes expect it: arrays 1.. off, divisors 0.
        for a in 1..attribs {
            if self.feed == VsFeed::Instanced {
                let _ = g.vertex_attrib_divisor_angle(a, 0);
            }
            g.disable_vertex_attrib_array(a);
        }
        result
    }

    /// Evaluate every lattice point of every patch at `level` with the `PN_CAPTURE` variant of
    /// the shader and read the results back exactly (the check that the shader transcribes
    /// [`crate::pn`]; WebGL 1 has no transform feedback). Every (patch, lattice point) is drawn
    /// as a point into its own texel; `pn_capture.frag` writes one float's IEEE bytes into an
    /// RGBA8 target per draw (6 draws: position and normal x, y, z). Needs highp fragments
    /// (tiers desktop, or a custom one); the level is prepared as needed.
    pub fn capture(&mut self, gpu: &mut Webgl1Gpu, level: u32) -> Result<VsCapture> {
        check_level(level)?;
        if !gpu.fragment_highp() {
            bail!(
                "vertex-shader capture needs highp fragments to carry f32 varyings (tier `{}` has \
                 none; use tier desktop)",
                gpu.tier().name
            );
        }
        self.prepare(gpu, level)?;
        let program = match self.capture_program.get() {
            Some(p) => p,
            None => {
                let p = gpu.program_with_defines(
                    "pn_lattice.vert",
                    "pn_capture.frag",
                    &CAPTURE_ATTRIBUTES,
                    &[("PN_CAPTURE", "1".to_string())],
                )?;
                self.capture_program.set(Some(p));
                p
            }
        };
        let points = Lattice::new(level).points;
        let slots = self.patches * points;
        if slots >= 1 << 24 {
            bail!("vertex-shader capture: {slots} lattice points are more than 2^24 float slots");
        }
        let width = CAPTURE_WIDTH.min((slots.max(1) as u32).next_power_of_two());
        let height = (slots as u32).div_ceil(width).max(1);
        let target = gpu.create_target(width, height, &[ColorFormat::Rgba8], false)?;
        // Background: bytes that no finite f32 the shader writes can have (a NaN pattern).
        let unwritten = [1.0, 1.0, 1.0, 1.0];
        let mut planes = Vec::new();
        for which in 0..6 {
            gpu.bind_target(&target)?;
            gpu.clear(unwritten)?;
            gpu.set_depth_test(false)?;
            gpu.use_program(&program);
            gpu.set_uniform(&program, "uLatticePoints", Uniform::Float(points as f32))?;
            gpu.set_uniform(&program, "uCaptureWidth", Uniform::Float(width as f32))?;
            gpu.set_uniform(
                &program,
                "uCaptureScale",
                Uniform::Vec2([2.0 / width as f32, 2.0 / height as f32]),
            )?;
            gpu.set_uniform(&program, "uCapture", Uniform::Int(which))?;
            self.issue(gpu, level, glow::POINTS, true)?;
            planes.push(gpu.read_rgba8(&target)?);
        }
        gpu.delete_target(target);
        let mut out = VsCapture {
            level,
            points_per_patch: points,
            positions: Vec::with_capacity(slots),
            normals: Vec::with_capacity(slots),
            unwritten: 0,
        };
        let value = |plane: &[u8], s: usize| {
            let b = [
                plane[4 * s],
                plane[4 * s + 1],
                plane[4 * s + 2],
                plane[4 * s + 3],
            ];
            (f32::from_bits(u32::from_le_bytes(b)), b == [255; 4])
        };
        for s in 0..slots {
            let v: Vec<(f32, bool)> = planes.iter().map(|p| value(p, s)).collect();
            if v.iter().any(|(_, unwritten)| *unwritten) {
                out.unwritten += 1;
            }
            out.positions.push(Vec3::new(v[0].0, v[1].0, v[2].0));
            out.normals.push(Vec3::new(v[3].0, v[4].0, v[5].0));
        }
        Ok(out)
    }

    /// The run record of this pass at `level`.
    pub fn record(&self, level: u32) -> PassRecord {
        let fallbacks = match self.feed {
            VsFeed::Instanced => vec![],
            VsFeed::Replicated => vec![Fallback::new(
                PortChange::InstancingToReplicatedVertices,
                self.replicated_by.clone(),
                format!(
                    "{}; {} vertices of 92 bytes at level {level}",
                    self.why,
                    self.vertices_per_frame(level)
                ),
            )],
        };
        PassRecord {
            pass: PassId::Tessellate,
            fallbacks,
            params: json!({
                "path": "vertex-shader",
                "feed": self.feed.name(),
                "why": self.why,
                "level": level,
                "lattice": "L midpoint splits, 4^L triangles per patch (the CPU lattice)",
                "surface": "the original PN patch, evaluated per vertex (pn_lattice.vert)",
                "patches": self.patches,
                "vertex_invocations": self.vertices_per_frame(level),
                "attributes": LATTICE_ATTRIBUTES.len(),
                "uploaded_bytes": self.uploaded_bytes,
                "level_change": match self.feed {
                    VsFeed::Instanced => "free: attribute 0 moves to the level's lattice block",
                    VsFeed::Replicated => "re-uploads the replicated vertex buffers of the level",
                },
                "draws": "drawArrays, no indices (no 16-bit index limit)",
            }),
        }
    }
}

/// How closely the captured vertex-shader output agrees with [`crate::pn::PnPatch`] evaluated
/// (as the CPU tessellator does, from [`crate::pn::PnBasis`]) at the same lattice points of the
/// same patches of `mesh` (the mesh given to [`VertexShaderTess::new`]).
pub fn capture_agreement(mesh: &Mesh, capture: &VsCapture) -> super::tessellate::Agreement {
    let pm = super::tessellate::patch_mesh(mesh);
    let (lo, hi) = pm.bounds();
    let diag = (hi - lo).as_dvec3().length().max(f64::MIN_POSITIVE);
    let coords = lattice_coords(capture.level);
    let basis: Vec<crate::pn::PnBasis> = coords
        .iter()
        .map(|c| crate::pn::PnBasis::new(c.x, c.y, c.z))
        .collect();
    let mut sum = super::tessellate::AgreementSum::new(diag);
    for (t, tri) in pm.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| tri[k] as usize);
        let patch = crate::pn::PnPatch::new(
            [pm.positions[a], pm.positions[b], pm.positions[c]],
            [pm.normals[a], pm.normals[b], pm.normals[c]],
        );
        for (id, k) in basis.iter().enumerate() {
            let s = t * capture.points_per_patch + id;
            sum.add(capture.positions[s], capture.normals[s], || {
                patch.eval_basis(k)
            });
        }
    }
    sum.finish()
}

/// Per patch: corners, sanitized unit normals ([`crate::tess::sanitize_vertex_normals`], as the
/// CPU tessellator and the gl4 path use them) and the patch number, 19 floats.
fn corner_data(mesh: &Mesh) -> Result<Vec<f32>> {
    if !mesh.indices.len().is_multiple_of(3) {
        bail!(
            "{} indices is not a whole number of triangles",
            mesh.indices.len()
        );
    }
    let nv = mesh.positions.len();
    if let Some((k, &i)) = mesh
        .indices
        .iter()
        .enumerate()
        .find(|(_, &i)| i as usize >= nv)
    {
        bail!(
            "triangle {} refers to vertex {i}, but the mesh has {nv} vertices",
            k / 3
        );
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        bail!("vertex {i} has a non-finite position");
    }
    if mesh.triangle_count() >= 1 << 24 {
        bail!(
            "{} triangles: more than the 2^24 patch numbers a float holds exactly",
            mesh.triangle_count()
        );
    }
    let normals = crate::tess::sanitize_vertex_normals(mesh);
    let mut out = Vec::with_capacity(mesh.triangle_count() * CORNER_FLOATS);
    for (p, t) in mesh.indices.chunks_exact(3).enumerate() {
        for &i in t {
            out.extend_from_slice(&mesh.positions[i as usize].to_array());
        }
        for &i in t {
            out.extend_from_slice(&normals[i as usize].to_array());
        }
        out.push(p as f32);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lattice_vertices_follow_the_cpu_lattice() {
        for level in 0..=4 {
            let lat = Lattice::new(level);
            let v = lattice_vertices(level);
            assert_eq!(v.len(), lat.triangles.len() * 3 * LATTICE_FLOATS);
            let coords = lattice_coords(level);
            assert_eq!(coords.len(), lat.points);
            for (k, c) in v.chunks_exact(4).enumerate() {
                let id = lat.triangles[k / 3][k % 3] as usize;
                assert_eq!(c[3], id as f32);
                assert_eq!(c[0] + c[1] + c[2], 1.0);
                assert_eq!(Vec3::new(c[0], c[1], c[2]), coords[id]);
            }
        }
    }

    #[test]
    fn corner_data_refuses_bad_meshes() {
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X],
            normals: vec![Vec3::Z; 2],
            indices: vec![0, 1, 2],
        };
        assert!(corner_data(&m)
            .unwrap_err()
            .to_string()
            .contains("refers to vertex 2"));
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::NAN],
            normals: vec![Vec3::Z; 3],
            indices: vec![0, 1, 2],
        };
        assert!(corner_data(&m)
            .unwrap_err()
            .to_string()
            .contains("non-finite"));
        let m = Mesh {
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
            normals: vec![Vec3::ZERO; 3],
            indices: vec![0, 1, 2],
        };
        let c = corner_data(&m).unwrap();
        assert_eq!(c.len(), CORNER_FLOATS);
        assert_eq!(&c[9..12], &[0.0, 0.0, 1.0]); // the zero normal became the face normal
    }
}
