//! AO set-up for the tests: a rig per profile and tier, a G-buffer and one method's AO pipeline.

use glam::Vec3;
use portloss::measure::image_diff::Image;
use portloss::measure::timing::PassTimer;
use portloss::passes::ao::tables::AoTables;
use portloss::passes::ao::{AoParams, AoPipeline, ViewUniforms};
use portloss::passes::geometry::{GBufferData, GeometryPass};
use portloss::passes::{FrameParams, PassId, PassRecord};
use portloss::render::Gpu;
use portloss::rig::frames::FrameOptions;
use portloss::rig::Rig;
use portloss::scene::{AoMethod, CameraDesc, Mesh, Scene};
use portloss::truth::{ground_truth, Truth, TruthRequest};

/// Which profile (and tier) a test renders under.
pub use portloss::rig::Under;

/// One rig per call: tiers never share a gate.
pub fn with_gpu<T>(under: &Under, f: impl FnOnce(&mut dyn Gpu) -> T) -> T {
    let mut rig = Rig::open_one(under.clone())
        .unwrap_or_else(|e| panic!("{}: cannot open a rig: {e:#}", under.label()));
    f(rig.gpu())
}

/// What one AO run gives back.
pub struct AoRun {
    /// The geometry pass's G-buffer, decoded.
    pub gbuffer: GBufferData,
    pub ao: Vec<f32>,
    pub unblurred: Vec<f32>,
    pub depth: Vec<f32>,
    pub final_image: Image,
    pub records: Vec<PassRecord>,
    pub times: Vec<portloss::measure::timing::PassTime>,
}

/// Geometry pass, then the AO pipeline of `method`, `frames` times (the first not recorded
/// when there are several).
pub fn render_ao(
    gpu: &mut dyn Gpu,
    mesh: &Mesh,
    camera: &CameraDesc,
    (width, height): (u32, u32),
    method: AoMethod,
    params: &AoParams,
    frames: usize,
) -> anyhow::Result<AoRun> {
    let frame = FrameParams::from_camera(camera, width, height);
    let geometry = GeometryPass::new(gpu, width, height)?;
    let gpu_mesh = gpu.upload_mesh(mesh)?;
    let ao = AoPipeline::new(gpu, method, params, width, height, &geometry)?;
    let mut timer = PassTimer::new();
    let warmup = usize::from(frames > 1);
    FrameOptions {
        frames: frames.max(1) - warmup,
        warmup,
    }
    .run(|f| {
        timer.recording = f.measured;
        timer.time(gpu, PassId::Geometry, |g| {
            geometry.draw(g, &gpu_mesh, &frame)
        })?;
        ao.draw(gpu, &geometry, &frame, &mut timer)
    })?;
    let run = AoRun {
        gbuffer: geometry.read(gpu, frame.far)?,
        ao: ao.read_ao(gpu)?,
        unblurred: ao.read_unblurred_ao(gpu)?,
        depth: ao.read_linear_depth(gpu, frame.far)?,
        final_image: ao.read_final(gpu)?,
        records: ao.records(),
        times: timer.summary(),
    };
    ao.delete(gpu);
    gpu.delete_mesh(gpu_mesh);
    Ok(run)
}

/// gl4's G-buffer of `mesh` (what `run` gives the ground truth) and the truth computed from it.
pub fn gl4_truth(
    mesh: &Mesh,
    camera: &CameraDesc,
    (w, h): (u32, u32),
    params: &AoParams,
    rays_per_pixel: u32,
) -> (GBufferData, Truth) {
    let gbuffer = with_gpu(&Under::Gl4, |gpu| {
        let frame = FrameParams::from_camera(camera, w, h);
        let geometry = GeometryPass::new(gpu, w, h).unwrap();
        let gm = gpu.upload_mesh(mesh).unwrap();
        geometry.draw(gpu, &gm, &frame).unwrap();
        geometry.read(gpu, frame.far).unwrap()
    });
    let truth = ground_truth(&TruthRequest {
        mesh,
        camera,
        width: w,
        height: h,
        gbuffer: &gbuffer,
        params,
        max_rays: rays_per_pixel,
        target_error: 0.0,
    })
    .unwrap();
    (gbuffer, truth)
}

/// What the browser AO tests (webgl2.rs, webgpu.rs) give a page: the hall at 320x180 with the
/// default parameters, their tables and view uniforms, and each method's run on a profile.
pub struct BrowserAo {
    pub size: (u32, u32),
    pub mesh: Mesh,
    pub camera: CameraDesc,
    pub params: AoParams,
    pub tables: AoTables,
    pub view: ViewUniforms,
}

impl BrowserAo {
    pub fn hall() -> BrowserAo {
        let size = (320, 180);
        let (mesh, camera) = hall();
        let params = AoParams::default();
        let tables = AoTables::new(&params);
        let view = ViewUniforms::new(&FrameParams::from_camera(&camera, size.0, size.1), &params);
        BrowserAo {
            size,
            mesh,
            camera,
            params,
            tables,
            view,
        }
    }

    /// `method` rendered on a rig of `under`, one frame; its raw AO is not trivially 1 (the
    /// hall's occlusion is there to be computed alike).
    pub fn run(&self, under: &Under, method: AoMethod) -> AoRun {
        let run = with_gpu(under, |gpu| {
            render_ao(
                gpu,
                &self.mesh,
                &self.camera,
                self.size,
                method,
                &self.params,
                1,
            )
        })
        .unwrap();
        let n = run.unblurred.len() as f64;
        let mean = run.unblurred.iter().map(|&v| v as f64).sum::<f64>() / n;
        assert!(mean < 0.95, "{method}: mean raw AO {mean}");
        run
    }
}

/// The built-in hall with its camera.
pub fn hall() -> (Mesh, CameraDesc) {
    let scene = Scene::builtin("hall").unwrap();
    let prepared = scene.load_mesh().unwrap();
    (prepared.mesh, prepared.camera)
}

/// A `size`×`size` quad in the y = 0 plane, facing +y, centred at the origin.
pub fn plane(size: f32) -> Mesh {
    let h = size * 0.5;
    Mesh {
        positions: vec![
            Vec3::new(-h, 0.0, -h),
            Vec3::new(h, 0.0, -h),
            Vec3::new(h, 0.0, h),
            Vec3::new(-h, 0.0, h),
        ],
        normals: vec![Vec3::Y; 4],
        indices: vec![0, 2, 1, 0, 3, 2],
    }
}

/// A grey image from one value a pixel (rows top-down).
pub fn grey(width: u32, height: u32, v: &[f32]) -> Image {
    Image {
        width,
        height,
        rgba: v.iter().flat_map(|&x| [x, x, x, 1.0]).collect(),
    }
}

pub fn all_finite(v: &[f32]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Floor y = 0 (z > 0) and wall z = 0 facing +z, 40 × 20 units each.
pub fn corner() -> Mesh {
    let mut m = Mesh::default();
    let mut quad = |p: [Vec3; 4], n: Vec3| {
        let o = m.positions.len() as u32;
        m.positions.extend(p);
        m.normals.extend([n; 4]);
        m.indices.extend([o, o + 1, o + 2, o, o + 2, o + 3]);
    };
    quad(
        [
            Vec3::new(-20.0, 0.0, 0.0),
            Vec3::new(-20.0, 0.0, 20.0),
            Vec3::new(20.0, 0.0, 20.0),
            Vec3::new(20.0, 0.0, 0.0),
        ],
        Vec3::Y,
    );
    quad(
        [
            Vec3::new(-20.0, 0.0, 0.0),
            Vec3::new(20.0, 0.0, 0.0),
            Vec3::new(20.0, 20.0, 0.0),
            Vec3::new(-20.0, 20.0, 0.0),
        ],
        Vec3::Z,
    );
    m
}

/// FNV-1a over the bits of `values`: any change of any bit changes it (the regression record of
/// an image or a capture).
pub fn checksum(values: impl IntoIterator<Item = f32>) -> u64 {
    values.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
        v.to_bits()
            .to_le_bytes()
            .iter()
            .fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
    })
}
