//! The geometry pass: view-space normal and linear depth into a G-buffer.
//!
//! gl4 and webgl1 tiers with float colour targets write one RGBA float texel (normal, depth).
//! Without them (WebGL 1 `min`, `mobile`) the documented fallback draws the geometry twice into
//! RGBA8 targets: normals as n·0.5+0.5, and linear depth / far packed into four bytes.

use super::port::{Capability, Cause, Fallback, PortChange};
use super::{FrameParams, PassId, PassRecord};
use crate::faults::ThesisFault;
use crate::measure::image_diff::Image;
use crate::render::{ColorFormat, Gpu, GpuMesh, Program, Target, Uniform, MESH_ATTRIBUTES};
use anyhow::Result;
use glam::Vec3;
use serde_json::json;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GBufferLayout {
    /// One float target: (normal.xyz, linear depth).
    Float,
    /// Two RGBA8 targets: encoded normal, packed depth; two draws.
    Rgba8Packed,
}

/// What the geometry pass rasterizes.
pub enum Surface {
    /// The mesh's triangles as uploaded (webgl1's CPU tessellation arrives this way).
    Triangles,
    /// gl4: the mesh as 3-vertex patches through the PN tessellation program at `level`.
    Patches { program: Program, level: f32 },
    /// webgl2: the uploaded mesh is one lattice of PN barycentrics, drawn once a patch
    /// (instanced) through `glsl_gl4/pn_lattice.vert`, which fetches the patch's corners from
    /// the float texture `corners` (6 texels a patch, `width` texels a row).
    Lattice {
        program: Program,
        corners: glow::NativeTexture,
        width: u32,
        patches: u32,
    },
}

impl Surface {
    /// Free what the surface holds beyond the mesh (the tessellation or lattice program, the
    /// corner texture).
    pub fn free(self, gpu: &mut dyn Gpu) {
        match self {
            Surface::Triangles => {}
            Surface::Patches { program, .. } => gpu.delete_program(program),
            Surface::Lattice {
                program, corners, ..
            } => {
                gpu.delete_program(program);
                gpu.delete_texture(corners);
            }
        }
    }
}

pub struct GeometryPass {
    program: Program,
    pub layout: GBufferLayout,
    /// Float (normal, depth) or RGBA8 normals.
    pub gbuffer: Target,
    /// RGBA8-packed depth (Rgba8Packed only).
    pub packed_depth: Option<Target>,
}

/// The G-buffer read back to the CPU, rows top-down: what later passes and comparisons use.
#[derive(Debug, Clone)]
pub struct GBufferData {
    pub width: u32,
    pub height: u32,
    /// View-space normal; zero where nothing was drawn.
    pub normals: Vec<Vec3>,
    /// Linear view depth; 0 where nothing was drawn.
    pub depth: Vec<f32>,
}

impl GeometryPass {
    pub fn new(gpu: &mut dyn Gpu, width: u32, height: u32) -> Result<GeometryPass> {
        let program = gpu.program("geometry.vert", "geometry.frag", &MESH_ATTRIBUTES)?;
        // The RGBA8-packed layouts are glsl_es2's: a profile of one-channel float targets
        // (webgl2, gl4's sources) asks for the float target whatever its tier, and a tier
        // without EXT_color_buffer_float refuses it with that rule rather than rendering floats
        // into bytes.
        if gpu.float_targets() || gpu.one_channel_float_targets() {
            let gbuffer = gpu.create_target(width, height, &[ColorFormat::RgbaF32], true)?;
            Ok(GeometryPass {
                program,
                layout: GBufferLayout::Float,
                gbuffer,
                packed_depth: None,
            })
        } else {
            let gbuffer = gpu.create_target(width, height, &[ColorFormat::Rgba8], true)?;
            let packed = gpu.create_target(width, height, &[ColorFormat::Rgba8], true)?;
            Ok(GeometryPass {
                program,
                layout: GBufferLayout::Rgba8Packed,
                gbuffer,
                packed_depth: Some(packed),
            })
        }
    }

    /// Free the G-buffer targets and the program.
    pub fn delete(self, gpu: &mut dyn Gpu) {
        gpu.delete_target(self.gbuffer);
        if let Some(t) = self.packed_depth {
            gpu.delete_target(t);
        }
        gpu.delete_program(self.program);
    }

    pub fn record(&self, gpu: &dyn Gpu, mesh: &GpuMesh) -> PassRecord {
        let fallbacks = match self.layout {
            GBufferLayout::Float => vec![],
            GBufferLayout::Rgba8Packed => vec![
                Fallback::new(
                    PortChange::FloatTargetsToRgba8Packing,
                    Cause::tier(Capability::FloatColourTargets),
                    "normals in RGBA8 (8 bits a channel) and linear depth / far packed into \
                     RGBA8 (about 24 bits with highp, about 11 where mediump is fp16)",
                ),
                Fallback::new(
                    PortChange::GeometryDrawnTwice,
                    Cause::tier(Capability::FloatColourTargets),
                    "the geometry drawn twice, once into each RGBA8 target",
                ),
            ],
        };
        let mut params = json!({
            "gbuffer": match self.layout {
                GBufferLayout::Float => "rgba-float: normal.xyz, linear depth",
                GBufferLayout::Rgba8Packed => "rgba8 normal + rgba8 packed depth",
            },
            "depth_buffer": "24-bit",
            "index_plan": mesh.index_plan(),
            "profile": gpu.profile().name(),
        });
        // The thesis faults that change what this pass draws.
        let faults: Vec<&str> = gpu
            .thesis_faults()
            .iter()
            .filter(|f| matches!(f, ThesisFault::IndexWrap | ThesisFault::VvtvnSplit))
            .map(ThesisFault::name)
            .collect();
        if !faults.is_empty() {
            params["thesis_faults"] = json!(faults);
        }
        PassRecord {
            pass: PassId::Geometry,
            fallbacks,
            params,
        }
    }

    /// One G-buffer target: bind and clear it, depth test on, `program` in use with the common
    /// uniforms set (matrices, the layout `uOutput`, `uFar`), then `draw`, then depth test off.
    fn draw_into<G: Gpu + ?Sized>(
        &self,
        gpu: &mut G,
        target: &Target,
        program: &Program,
        frame: &FrameParams,
        output: i32,
        draw: &mut impl FnMut(&mut G) -> Result<()>,
    ) -> Result<()> {
        gpu.bind_target(target)?;
        gpu.clear([0.0, 0.0, 0.0, 0.0])?;
        gpu.set_depth_test(true)?;
        let p = program;
        gpu.use_program(p);
        gpu.set_uniform(
            p,
            "uModelView",
            Uniform::Mat4(frame.model_view.to_cols_array()),
        )?;
        gpu.set_uniform(
            p,
            "uProjection",
            Uniform::Mat4(frame.projection.to_cols_array()),
        )?;
        gpu.set_uniform(
            p,
            "uNormalMatrix",
            Uniform::Mat3(frame.normal_matrix.to_cols_array()),
        )?;
        gpu.set_uniform(p, "uOutput", Uniform::Int(output))?;
        gpu.set_uniform(p, "uFar", Uniform::Float(frame.far))?;
        draw(gpu)?;
        gpu.set_depth_test(false)
    }

    /// Draw into this G-buffer with another program that writes the same varyings as
    /// `geometry.vert` and uses `geometry.frag` (e.g. the vertex-shader tessellation of
    /// [`super::tess_vs`]): for every target of the layout (one, or two for
    /// [`GBufferLayout::Rgba8Packed`] with `uOutput` 1 then 2) the target is bound and cleared,
    /// the common uniforms are set on `program`, and `draw` issues the draw calls.
    pub fn draw_with<G: Gpu + ?Sized>(
        &self,
        gpu: &mut G,
        program: &Program,
        frame: &FrameParams,
        mut draw: impl FnMut(&mut G) -> Result<()>,
    ) -> Result<()> {
        match self.layout {
            GBufferLayout::Float => {
                self.draw_into(gpu, &self.gbuffer, program, frame, 0, &mut draw)
            }
            GBufferLayout::Rgba8Packed => {
                self.draw_into(gpu, &self.gbuffer, program, frame, 1, &mut draw)?;
                let packed = self
                    .packed_depth
                    .as_ref()
                    .expect("packed layout has a depth target");
                self.draw_into(gpu, packed, program, frame, 2, &mut draw)
            }
        }
    }

    /// Draw the mesh into the G-buffer: as triangles, or (gl4) as PN patches.
    pub fn draw_surface(
        &self,
        gpu: &mut dyn Gpu,
        mesh: &GpuMesh,
        frame: &FrameParams,
        surface: &Surface,
    ) -> Result<()> {
        self.draw_surface_copies(gpu, mesh, frame, surface, &[glam::Vec3::ZERO])
    }

    /// Draw `offsets.len()` copies of the mesh into the G-buffer, copy i moved by `offsets[i]`
    /// in model space (one draw each, the thesis' budget of copies in a fixed space: Tables 4
    /// and 6). The normal matrix is unchanged by a translation.
    pub fn draw_surface_copies(
        &self,
        gpu: &mut dyn Gpu,
        mesh: &GpuMesh,
        frame: &FrameParams,
        surface: &Surface,
        offsets: &[glam::Vec3],
    ) -> Result<()> {
        let program = match surface {
            Surface::Triangles => &self.program,
            Surface::Patches { program, .. } | Surface::Lattice { program, .. } => program,
        };
        self.draw_with(gpu, program, frame, |gpu| {
            match surface {
                Surface::Patches { program, level } => {
                    gpu.set_uniform(program, "uLevel", Uniform::Float(*level))?;
                }
                Surface::Lattice {
                    program,
                    corners,
                    width,
                    ..
                } => {
                    gpu.bind_texture(0, *corners)?;
                    gpu.set_uniform(program, "uCorners", Uniform::Int(0))?;
                    gpu.set_uniform(program, "uCornersWidth", Uniform::Int(*width as i32))?;
                }
                Surface::Triangles => {}
            }
            for &offset in offsets {
                let model_view = frame.model_view * glam::Mat4::from_translation(offset);
                gpu.set_uniform(
                    program,
                    "uModelView",
                    Uniform::Mat4(model_view.to_cols_array()),
                )?;
                match surface {
                    Surface::Triangles => gpu.draw_mesh(mesh)?,
                    Surface::Patches { .. } => gpu.draw_patches(mesh)?,
                    Surface::Lattice { patches, .. } => gpu.draw_mesh_instanced(mesh, *patches)?,
                }
            }
            Ok(())
        })
    }

    pub fn draw(&self, gpu: &mut dyn Gpu, mesh: &GpuMesh, frame: &FrameParams) -> Result<()> {
        self.draw_surface(gpu, mesh, frame, &Surface::Triangles)
    }

    /// Read the G-buffer back and decode it into normals and depths.
    pub fn read(&self, gpu: &mut dyn Gpu, far: f32) -> Result<GBufferData> {
        let (w, h) = (self.gbuffer.width, self.gbuffer.height);
        let mut normals = Vec::with_capacity((w * h) as usize);
        let mut depth = Vec::with_capacity((w * h) as usize);
        match self.layout {
            GBufferLayout::Float => {
                let img = Image::from_gl_rgba_f32(w, h, &gpu.read_rgba_f32(&self.gbuffer)?);
                for px in img.rgba.chunks_exact(4) {
                    normals.push(Vec3::new(px[0], px[1], px[2]));
                    depth.push(px[3]);
                }
            }
            GBufferLayout::Rgba8Packed => {
                let n = Image::from_gl_rgba8(w, h, &gpu.read_rgba8(&self.gbuffer)?);
                let packed = self
                    .packed_depth
                    .as_ref()
                    .expect("packed layout has a depth target");
                let d = Image::from_gl_rgba8(w, h, &gpu.read_rgba8(packed)?);
                for (pn, pd) in n.rgba.chunks_exact(4).zip(d.rgba.chunks_exact(4)) {
                    if pn[3] > 0.5 {
                        normals.push(Vec3::new(pn[0], pn[1], pn[2]) * 2.0 - Vec3::ONE);
                        depth.push(unpack_depth([pd[0], pd[1], pd[2], pd[3]]) * far);
                    } else {
                        normals.push(Vec3::ZERO);
                        depth.push(0.0);
                    }
                }
            }
        }
        Ok(GBufferData {
            width: w,
            height: h,
            normals,
            depth,
        })
    }
}

/// Inverse of glsl_shared/packing.glsl's packDepth.
pub fn unpack_depth(rgba: [f32; 4]) -> f32 {
    rgba[0] + rgba[1] / 255.0 + rgba[2] / 65025.0 + rgba[3] / 16581375.0
}

impl GBufferData {
    /// Normals as an image (n·0.5+0.5; background black).
    pub fn normal_image(&self) -> Image {
        let mut rgba = Vec::with_capacity(self.normals.len() * 4);
        for (n, d) in self.normals.iter().zip(&self.depth) {
            if *d > 0.0 || !d.is_finite() {
                let c = *n * 0.5 + Vec3::splat(0.5);
                rgba.extend_from_slice(&[c.x, c.y, c.z, 1.0]);
            } else {
                rgba.extend_from_slice(&[0.0, 0.0, 0.0, 1.0]);
            }
        }
        Image {
            width: self.width,
            height: self.height,
            rgba,
        }
    }

    /// Linear depth as grey, near = white, `range` (or more) = black.
    pub fn depth_image(&self, range: (f32, f32)) -> Image {
        let (lo, hi) = range;
        let mut rgba = Vec::with_capacity(self.depth.len() * 4);
        for d in &self.depth {
            let v = if *d > 0.0 {
                1.0 - ((d - lo) / (hi - lo).max(1e-12)).clamp(0.0, 1.0)
            } else if d.is_finite() {
                0.0
            } else {
                *d
            };
            rgba.extend_from_slice(&[v, v, v, 1.0]);
        }
        Image {
            width: self.width,
            height: self.height,
            rgba,
        }
    }

    /// Depth range over covered pixels (min, max); (0, 1) when nothing is covered.
    pub fn depth_range(&self) -> (f32, f32) {
        let covered = self
            .depth
            .iter()
            .copied()
            .filter(|d| *d > 0.0 && d.is_finite());
        let (lo, hi) = covered.fold((f32::MAX, f32::MIN), |(lo, hi), d| (lo.min(d), hi.max(d)));
        if lo > hi {
            (0.0, 1.0)
        } else {
            (lo, hi)
        }
    }
}

/// G-buffer differences between two profiles.
#[derive(Debug, Clone, serde::Serialize)]
pub struct GBufferDiff {
    /// Pixels covered in one G-buffer and not the other.
    pub coverage_mismatch: usize,
    /// Over pixels covered in both: largest and mean angle between normals, degrees.
    pub normal_max_deg: f64,
    pub normal_mean_deg: f64,
    /// Over pixels covered in both: largest |depth difference| / reference depth.
    pub depth_max_rel: f64,
    pub nonfinite_a: usize,
    pub nonfinite_b: usize,
}

pub fn compare(a: &GBufferData, b: &GBufferData) -> GBufferDiff {
    let mut out = GBufferDiff {
        coverage_mismatch: 0,
        normal_max_deg: 0.0,
        normal_mean_deg: 0.0,
        depth_max_rel: 0.0,
        nonfinite_a: 0,
        nonfinite_b: 0,
    };
    let mut sum_deg = 0.0;
    let mut both = 0usize;
    for i in 0..a.depth.len().min(b.depth.len()) {
        let fa = a.depth[i].is_finite() && a.normals[i].is_finite();
        let fb = b.depth[i].is_finite() && b.normals[i].is_finite();
        out.nonfinite_a += usize::from(!fa);
        out.nonfinite_b += usize::from(!fb);
        if !(fa && fb) {
            continue;
        }
        let (ca, cb) = (a.depth[i] > 0.0, b.depth[i] > 0.0);
        if ca != cb {
            out.coverage_mismatch += 1;
            continue;
        }
        if !ca {
            continue;
        }
        let cos = a.normals[i]
            .normalize_or_zero()
            .dot(b.normals[i].normalize_or_zero())
            .clamp(-1.0, 1.0);
        let deg = (cos as f64).acos().to_degrees();
        out.normal_max_deg = out.normal_max_deg.max(deg);
        sum_deg += deg;
        both += 1;
        let rel = ((a.depth[i] - b.depth[i]).abs() / a.depth[i]) as f64;
        out.depth_max_rel = out.depth_max_rel.max(rel);
    }
    out.normal_mean_deg = if both > 0 { sum_deg / both as f64 } else { 0.0 };
    out
}

#[cfg(test)]
mod tests {
    use super::unpack_depth;

    /// The CPU mirror of glsl_shared/packing.glsl's packDepth, to check the pair round-trips.
    fn pack(d: f32) -> [f32; 4] {
        let f = |x: f32| x - x.floor();
        let e = [f(d), f(d * 255.0), f(d * 65025.0), f(d * 16581375.0)];
        let q = [
            e[0] - e[1] / 255.0,
            e[1] - e[2] / 255.0,
            e[2] - e[3] / 255.0,
            e[3],
        ];
        q.map(|c| (c * 255.0).round() / 255.0)
    }

    #[test]
    fn packed_depth_round_trips_to_better_than_16_bits() {
        for i in 0..1000 {
            let d = i as f32 / 1000.0 * 0.999;
            let err = (unpack_depth(pack(d)) - d).abs();
            assert!(err < 1.0 / 65536.0, "d = {d}: error {err}");
        }
    }
}
