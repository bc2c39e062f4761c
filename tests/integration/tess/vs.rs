//! PN tessellation in the WebGL 1 vertex shader (src/passes/tess_vs.rs) against the CPU path.
//!
//! Two checks (WebGL 1 has no transform feedback):
//! 1. Per vertex: the `PN_CAPTURE` variant of glsl_es2/pn_lattice.vert writes the position and
//!    normal it evaluated at every (patch, lattice point) into a float texel; these must equal
//!    [`PnPatch`] at the same barycentrics to f32 rounding (tolerance: 1e-6 of the bounding-box
//!    diagonal, 1e-3 degrees; measured ~1e-7 and ~1e-5 deg on llvmpipe), and the CPU one-shot
//!    output (whose shared edge points come from the canonical edge curve, so they differ by
//!    rounding too) to the same tolerance.
//! 2. Per pixel: the CPU one-shot mesh drawn by the geometry pass and the vertex-shader path at
//!    the same level, into the float G-buffer (tier desktop) and the RGBA8 one (tier min, two
//!    draws), compared with `geometry::compare` (tolerances at each assertion).

use crate::support::ao::checksum;
use crate::support::driver::{Driver, MESA_22_3_LLVMPIPE};
use glam::Vec3;
use portloss::passes::geometry::{compare, GBufferData, GeometryPass};
use portloss::passes::tess_vs::{lattice_coords, VertexShaderTess, VsFeed};
use portloss::passes::tessellate::{capture_tes, patch_mesh, Gl4TessCounts};
use portloss::passes::FrameParams;
use portloss::pn::{PnBasis, PnPatch};
use portloss::profile::Tier;
use portloss::render::webgl1::Webgl1Gpu;
use portloss::render::Gpu;
use portloss::render::Spacing;
use portloss::rig::{Rig, Under};
use portloss::scene::{Mesh, Scene};
use portloss::tess::cpu::Lattice;
use portloss::tess::{tessellate, TessOptions};

fn webgl1(tier: Tier) -> Rig {
    Rig::open_one(Under::Webgl1(tier)).unwrap()
}

fn blob() -> (Mesh, portloss::scene::CameraDesc) {
    let p = Scene::builtin("blob").unwrap().load_mesh().unwrap();
    (p.mesh, p.camera)
}

fn diagonal(mesh: &Mesh) -> f64 {
    let (lo, hi) = mesh.bounds();
    (hi - lo).as_dvec3().length()
}

fn deg(a: Vec3, b: Vec3) -> f64 {
    (a.as_dvec3()
        .normalize_or_zero()
        .dot(b.as_dvec3().normalize_or_zero()))
    .clamp(-1.0, 1.0)
    .acos()
    .to_degrees()
}

#[derive(Debug, Default)]
struct Diff {
    pos_max_rel: f64,
    normal_max_deg: f64,
    bit_identical: usize,
    compared: usize,
}

impl Diff {
    fn add(&mut self, diag: f64, p: Vec3, q: Vec3, n: Vec3, m: Vec3) {
        self.pos_max_rel = self
            .pos_max_rel
            .max((p.as_dvec3() - q.as_dvec3()).length() / diag);
        self.normal_max_deg = self.normal_max_deg.max(deg(n, m));
        self.bit_identical += usize::from(p == q && n == m);
        self.compared += 1;
    }
}

/// Capture at `level` and compare with the CPU patch and with the CPU one-shot output.
fn capture_agrees(gpu: &mut Webgl1Gpu, mesh: &Mesh, feed: VsFeed, level: u32) -> (Diff, Diff) {
    let mut vs = VertexShaderTess::with_feed(gpu, mesh, Some(feed)).unwrap();
    assert_eq!(vs.feed(), feed);
    let cap = vs.capture(gpu, level).unwrap();
    vs.release(gpu);
    assert_eq!(cap.unwritten, 0, "every lattice point is written");
    let pm = patch_mesh(mesh);
    let diag = diagonal(mesh);
    let coords = lattice_coords(level);
    let points = cap.points_per_patch;
    assert_eq!(points, coords.len());
    // (1) The shader against PnPatch, evaluated exactly as the CPU tessellator does.
    let mut vs_patch = Diff::default();
    for (t, tri) in pm.indices.chunks_exact(3).enumerate() {
        let [a, b, c] = [0, 1, 2].map(|k| tri[k] as usize);
        let patch = PnPatch::new(
            [pm.positions[a], pm.positions[b], pm.positions[c]],
            [pm.normals[a], pm.normals[b], pm.normals[c]],
        );
        for (id, w) in coords.iter().enumerate() {
            let (p, n) = patch.eval_basis(&PnBasis::new(w.x, w.y, w.z));
            let s = t * points + id;
            vs_patch.add(diag, cap.positions[s], p, cap.normals[s], n);
        }
    }
    // (2) The shader against the CPU one-shot mesh, vertex by vertex of the same lattice
    // triangles.
    let out = tessellate(mesh, &TessOptions::new(level)).unwrap();
    let lat = Lattice::new(level);
    let per = lat.triangles.len();
    let mut vs_cpu = Diff::default();
    for k in 0..out.triangle_count() {
        let (t, local) = (k / per, lat.triangles[k % per]);
        for (c, &corner) in local.iter().enumerate() {
            let v = out.indices[3 * k + c] as usize;
            let s = t * points + corner as usize;
            vs_cpu.add(
                diag,
                cap.positions[s],
                out.positions[v],
                cap.normals[s],
                out.normals[v],
            );
        }
    }
    (vs_patch, vs_cpu)
}

#[test]
fn vertex_shader_transcribes_the_cpu_patch() {
    let mut rig = webgl1(Tier::desktop());
    let gpu = rig.webgl1().unwrap();
    let (mesh, _) = blob();
    for feed in [VsFeed::Instanced, VsFeed::Replicated] {
        for level in [0, 1, 3] {
            let (vs_patch, vs_cpu) = capture_agrees(gpu, &mesh, feed, level);
            println!(
                "{} L{level}: vs-vs-PnPatch {vs_patch:?}\n          vs-vs-cpu-oneshot {vs_cpu:?}",
                feed.name()
            );
            for (what, d) in [("PnPatch", &vs_patch), ("CPU one-shot", &vs_cpu)] {
                assert!(
                    d.pos_max_rel < 1e-6,
                    "{} L{level} vs {what}: positions differ by {} of the diagonal",
                    feed.name(),
                    d.pos_max_rel
                );
                assert!(
                    d.normal_max_deg < 1e-3,
                    "{} L{level} vs {what}: normals differ by {} deg",
                    feed.name(),
                    d.normal_max_deg
                );
            }
        }
    }
}

#[test]
fn stiff_patches_stay_finite_in_the_vertex_shader() {
    let mut rig = webgl1(Tier::desktop());
    let gpu = rig.webgl1().unwrap();
    let z = Vec3::Z;
    let tri = |p: [Vec3; 3], n: [Vec3; 3]| Mesh {
        positions: p.to_vec(),
        normals: n.to_vec(),
        indices: vec![0, 1, 2],
    };
    let o = Vec3::splat(1e6);
    let cases = [
        (
            "zero-length edge",
            tri([Vec3::ZERO, Vec3::ZERO, Vec3::Y], [z; 3]),
        ),
        ("coincident vertices", tri([Vec3::ONE; 3], [z; 3])),
        (
            "opposite normals",
            tri([Vec3::ZERO, Vec3::X, Vec3::Y], [z, -z, z]),
        ),
        (
            "zero normals",
            tri([Vec3::ZERO, Vec3::X, Vec3::Y], [Vec3::ZERO; 3]),
        ),
        (
            "normals x100",
            tri(
                [Vec3::ZERO, Vec3::X, Vec3::Y],
                [Vec3::new(30.0, 0.0, 100.0), z * 100.0, z * 100.0],
            ),
        ),
        (
            "offset 1e6",
            tri(
                [o, o + Vec3::X, o + Vec3::Y],
                [Vec3::new(0.3, 0.0, 1.0), z, z],
            ),
        ),
        (
            "sliver",
            tri([Vec3::ZERO, Vec3::X, Vec3::new(0.5, 1e-7, 0.0)], [z; 3]),
        ),
    ];
    for (name, mesh) in cases {
        let mut vs = VertexShaderTess::new(gpu, &mesh).unwrap();
        let cap = vs.capture(gpu, 3).unwrap();
        vs.release(gpu);
        let bad = cap
            .positions
            .iter()
            .zip(&cap.normals)
            .filter(|(p, n)| !(p.is_finite() && n.is_finite()))
            .count();
        assert_eq!(bad, 0, "{name}: non-finite output");
        for n in &cap.normals {
            assert!(
                (n.length() - 1.0).abs() < 1e-5,
                "{name}: normal {n} not unit"
            );
        }
        // Same as the CPU patch, to the f32 rounding of the patch's size and position.
        let patch = PnPatch::new(
            [mesh.positions[0], mesh.positions[1], mesh.positions[2]],
            portloss::tess::sanitize_vertex_normals(&mesh)
                .try_into()
                .unwrap(),
        );
        let scale = mesh
            .positions
            .iter()
            .map(|p| p.abs().max_element())
            .fold(1.0f32, f32::max);
        for (id, w) in lattice_coords(3).iter().enumerate() {
            let (p, n) = patch.eval_basis(&PnBasis::new(w.x, w.y, w.z));
            let dp = (cap.positions[id] - p).length();
            assert!(
                dp <= 4.0 * f32::EPSILON * scale,
                "{name}: position off by {dp}"
            );
            assert!(deg(cap.normals[id], n) < 0.01, "{name}: normal off");
        }
    }
}

fn cpu_gbuffer(
    gpu: &mut Webgl1Gpu,
    geometry: &GeometryPass,
    mesh: &Mesh,
    frame: &FrameParams,
    level: u32,
) -> GBufferData {
    let out = tessellate(mesh, &TessOptions::new(level)).unwrap();
    let uploaded = gpu.upload_mesh(&out.to_mesh()).unwrap();
    geometry.draw(gpu, &uploaded, frame).unwrap();
    gpu.delete_mesh(uploaded);
    geometry.read(gpu, frame.far).unwrap()
}

/// Pixels whose depth differs by more than `rel` (relative), among pixels covered in both.
fn depth_outliers(a: &GBufferData, b: &GBufferData, rel: f32) -> usize {
    a.depth
        .iter()
        .zip(&b.depth)
        .filter(|(x, y)| **x > 0.0 && **y > 0.0 && ((*x - *y).abs() / *x) > rel)
        .count()
}

#[test]
fn vertex_shader_gbuffer_matches_the_cpu_path() {
    let (mesh, camera) = blob();
    let (w, h) = (640, 360);
    let frame = FrameParams::from_camera(&camera, w, h);
    let pixels = (w * h) as usize;
    for (tier, feed, forced) in [
        (Tier::desktop(), VsFeed::Instanced, false),
        (Tier::desktop(), VsFeed::Replicated, true),
        (Tier::min(), VsFeed::Replicated, false),
        (Tier::mobile(), VsFeed::Instanced, false),
    ] {
        let tier_name = tier.name.clone();
        let mut rig = webgl1(tier);
        let gpu = rig.webgl1().unwrap();
        let geometry = GeometryPass::new(gpu, w, h).unwrap();
        let mut vs = VertexShaderTess::with_feed(gpu, &mesh, forced.then_some(feed)).unwrap();
        assert_eq!(vs.feed(), feed, "tier {tier_name} picks {feed:?}");
        for level in [1, 3] {
            vs.prepare(gpu, level).unwrap();
            let cpu = cpu_gbuffer(gpu, &geometry, &mesh, &frame, level);
            vs.draw(gpu, &geometry, &frame, level).unwrap();
            let gpu_vs = geometry.read(gpu, frame.far).unwrap();
            let d = compare(&cpu, &gpu_vs);
            let covered = cpu.depth.iter().filter(|d| **d > 0.0).count();
            // Depth tolerance 1e-3 relative: two fp16 steps (a driver that stores the float
            // G-buffer write at fp16, as Mesa did before the gate's fp32 rewrite,
            // webgl1::precision) or 1/4 of the RGBA8 normal step; positions themselves differ by
            // ~3e-8 (the capture test). Measured on Mesa 22.3 llvmpipe: depth max rel 3.0e-6
            // (desktop), 0 (min, mobile); no pixel over 1e-3.
            let outliers = depth_outliers(&cpu, &gpu_vs, 1e-3);
            println!(
                "{tier_name} {} L{level}: {covered} px covered, {d:?}, {outliers} px with depth rel > 1e-3",
                feed.name()
            );
            assert!(covered > pixels / 10, "the blob covers the frame");
            assert_eq!((d.nonfinite_a, d.nonfinite_b), (0, 0));
            // Rounding moves a silhouette or a triangle edge by a fraction of a pixel at most:
            // a handful of pixels change coverage or the triangle that covers them.
            assert!(
                d.coverage_mismatch <= covered / 1000,
                "{tier_name} L{level}: {} pixels differ in coverage",
                d.coverage_mismatch
            );
            assert!(
                outliers <= covered / 1000,
                "{tier_name} L{level}: {outliers} pixels differ in depth by more than 1e-3"
            );
            // Mean normal angle: RGBA8 normals (tier min) quantize to ~0.2 deg on both sides
            // alike; float ones agree far tighter.
            let mean_limit = if tier_name == "desktop" { 0.01 } else { 0.05 };
            assert!(
                d.normal_mean_deg < mean_limit,
                "{tier_name} L{level}: mean normal difference {} deg",
                d.normal_mean_deg
            );
        }
        let rec = vs.record(3);
        assert_eq!(rec.params["feed"], feed.name());
        assert_eq!(!rec.fallbacks.is_empty(), feed == VsFeed::Replicated);
    }
}

#[test]
fn level_change_is_free_when_instanced_and_unprepared_levels_are_refused() {
    let (mesh, camera) = blob();
    let frame = FrameParams::from_camera(&camera, 64, 64);
    let mut rig = webgl1(Tier::desktop());
    let gpu = rig.webgl1().unwrap();
    let geometry = GeometryPass::new(gpu, 64, 64).unwrap();
    let mut vs = VertexShaderTess::new(gpu, &mesh).unwrap();
    let bytes = vs.uploaded_bytes();
    for level in [3, 0, 2, 1, 3] {
        vs.draw(gpu, &geometry, &frame, level).unwrap();
    }
    assert_eq!(vs.uploaded_bytes(), bytes, "levels 0-3 draw with no upload");
    assert!(vs.draw(gpu, &geometry, &frame, 4).is_err());
    vs.prepare(gpu, 4).unwrap();
    vs.draw(gpu, &geometry, &frame, 4).unwrap();
    let e = vs.draw(gpu, &geometry, &frame, 9).unwrap_err().to_string();
    assert!(e.contains("above the maximum"), "{e}");

    let mut rep = VertexShaderTess::with_feed(gpu, &mesh, Some(VsFeed::Replicated)).unwrap();
    let e = rep.draw(gpu, &geometry, &frame, 2).unwrap_err().to_string();
    assert!(e.contains("prepare(2)"), "{e}");
    rep.prepare(gpu, 2).unwrap();
    rep.draw(gpu, &geometry, &frame, 2).unwrap();
    assert_eq!(
        rep.uploaded_bytes(),
        mesh.triangle_count() * 48 * 92,
        "replicated: 3·4^L vertices of 92 bytes per patch"
    );
    // The min tier has no instancing: asking for it fails with the rule.
    let mut min_rig = webgl1(Tier::min());
    let min = min_rig.webgl1().unwrap();
    let e = VertexShaderTess::with_feed(min, &mesh, Some(VsFeed::Instanced))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("ANGLE_instanced_arrays"), "{e}");
}

#[test]
fn too_few_vertex_attributes_fail_clearly() {
    let mut tier = Tier::min();
    tier.name = "tiny".into();
    tier.max_vertex_attribs = 6;
    let mut rig = webgl1(tier);
    let gpu = rig.webgl1().unwrap();
    let (mesh, _) = blob();
    let e = VertexShaderTess::new(gpu, &mesh).err().unwrap().to_string();
    assert!(e.contains("MAX_VERTEX_ATTRIBS 6"), "{e}");
}

/// The two dialects' PN evaluation where both evaluate the same points, recorded.
struct PnRecord {
    /// gl4 TES vs webgl1 vertex shader at the shared points.
    pos_max_rel: f64,
    normal_max_deg: f64,
    bit_identical: usize,
    compared: usize,
    /// Bits of every position and normal each dialect evaluated (the TES's capture at hardware
    /// level 4; the vertex shader's at lattice level 2).
    tes_checksum: u64,
    vs_checksum: u64,
}

/// Recorded before glsl_shared/ on Mesa 22.3 llvmpipe ([`PN_RECORDED_ON`]; figures to 7
/// digits): the dialects agree to the bit at every shared point (the angle is acos rounding of
/// identical unit vectors).
const PN_RECORDED: PnRecord = PnRecord {
    pos_max_rel: 0.0,
    normal_max_deg: 1.707547e-6,
    bit_identical: 11760,
    compared: 11760,
    tes_checksum: 0x9cbfa7ccccdd8408,
    vs_checksum: 0x92f8c13eb7039af9,
};

/// The driver [`PN_RECORDED`] was taken on: its bits hold there only.
const PN_RECORDED_ON: Driver = MESA_22_3_LLVMPIPE;

/// Where [`PN_RECORDED`] does not apply, the two dialects still evaluate the same PN patch in
/// fp32: positions within 1e-6 of the bounding-box diagonal and normals within 1e-3 degrees,
/// the capture test's tolerances (module comment).
const PN_POS_MAX_REL: f64 = 1e-6;
const PN_NORMAL_MAX_DEG: f64 = 1e-3;

/// gl4's PN (pn.tesc + pn.tese) and webgl1's (pn_lattice.vert) on the blob, at the points both
/// evaluate: hardware level 4 (equal spacing) puts every patch edge's vertices at i/4, which
/// lattice level 2 holds too. Their difference and each dialect's output bits are what
/// [`PN_RECORDED`] says (on another driver: within [`PN_POS_MAX_REL`] and
/// [`PN_NORMAL_MAX_DEG`]).
#[test]
fn vertex_shader_and_tes_agree_where_both_evaluate_as_recorded() {
    let (mesh, _) = blob();
    let pm = patch_mesh(&mesh);
    let tes = {
        let mut rig = Rig::open_one(Under::Gl4).unwrap();
        let gpu = rig.gl4().unwrap();
        let counts = Gl4TessCounts::measure(gpu, Spacing::EqualSpacing).unwrap();
        capture_tes(gpu, &pm, 4.0, Spacing::EqualSpacing, &counts).unwrap()
    };
    let level = 2;
    let cap = {
        let mut rig = webgl1(Tier::desktop());
        let gpu = rig.webgl1().unwrap();
        let mut vs = VertexShaderTess::with_feed(gpu, &mesh, Some(VsFeed::Instanced)).unwrap();
        vs.capture(gpu, level).unwrap()
    };
    let coords = lattice_coords(level);
    let diag = diagonal(&mesh);
    let mut seen = std::collections::HashSet::new();
    let mut d = Diff::default();
    for v in &tes.vertices {
        let Some(id) = coords
            .iter()
            .position(|c| (*c - v.tess_coord).abs().max_element() < 1e-6)
        else {
            continue;
        };
        if seen.insert((v.patch, id)) {
            let s = v.patch as usize * cap.points_per_patch + id;
            d.add(diag, cap.positions[s], v.position, cap.normals[s], v.normal);
        }
    }
    let tes_checksum = checksum(
        tes.vertices
            .iter()
            .flat_map(|v| v.position.to_array().into_iter().chain(v.normal.to_array())),
    );
    let vs_checksum = checksum(
        cap.positions
            .iter()
            .chain(&cap.normals)
            .flat_map(|p| p.to_array()),
    );
    println!(
        "PnRecord {{ pos_max_rel: {:.6e}, normal_max_deg: {:.6e}, bit_identical: {}, compared: {}, tes_checksum: {tes_checksum:#x}, vs_checksum: {vs_checksum:#x} }}",
        d.pos_max_rel, d.normal_max_deg, d.bit_identical, d.compared
    );
    // Every patch's edges: 3 corners and 3 × 3 interior edge points.
    assert_eq!(d.compared, 12 * pm.triangle_count(), "shared points");
    if !PN_RECORDED_ON.applies("tess/vs.rs PN_RECORDED") {
        assert!(d.pos_max_rel <= PN_POS_MAX_REL, "{d:?}");
        assert!(d.normal_max_deg <= PN_NORMAL_MAX_DEG, "{d:?}");
        return;
    }
    let r = &PN_RECORDED;
    let close = |now: f64, then: f64| (now - then).abs() <= 1e-6 * then.abs();
    assert!(close(d.pos_max_rel, r.pos_max_rel), "{d:?}");
    assert!(close(d.normal_max_deg, r.normal_max_deg), "{d:?}");
    assert_eq!((d.bit_identical, d.compared), (r.bit_identical, r.compared));
    assert_eq!(tes_checksum, r.tes_checksum, "gl4 TES output changed");
    assert_eq!(
        vs_checksum, r.vs_checksum,
        "webgl1 vertex-shader output changed"
    );
}
