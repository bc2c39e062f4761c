//! The WGSL PN compute pass (wgsl/pn_compute.wgsl, through naga's GLSL output on the gl4
//! context) against the CPU PN module at the same barycentrics.

use glam::Vec3;
use portloss::passes::tess_vs::lattice_coords;
use portloss::passes::tessellate::patch_mesh;
use portloss::pn::{PnBasis, PnPatch};
use portloss::rig::{Rig, Under};
use portloss::scene::Scene;

/// The bound on positions, as a share of the bounding-box diagonal, and the normals'
/// bound the vertex-shader lattice's test uses. Measured here: see the test's printed line.
const POSITION_REL: f64 = 1e-6;
const NORMAL_DEG: f64 = 1e-3;

#[test]
fn the_wgsl_compute_pn_agrees_with_the_cpu_pn_module() {
    let mesh = Scene::builtin("blob").unwrap().load_mesh().unwrap().mesh;
    let pm = patch_mesh(&mesh);
    let (lo, hi) = mesh.bounds();
    let diag = (hi - lo).as_dvec3().length();
    let patches: Vec<([Vec3; 3], [Vec3; 3])> = pm
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| t[k] as usize);
            (
                [pm.positions[a], pm.positions[b], pm.positions[c]],
                [pm.normals[a], pm.normals[b], pm.normals[c]],
            )
        })
        .collect();
    let mut rig = Rig::open_one(Under::Gl4).unwrap();
    let gpu = rig.gl4().unwrap();
    for level in [0, 1, 3] {
        let coords = lattice_coords(level);
        let cap = portloss::webgpu::pn::evaluate(gpu, &patches, &coords).unwrap();
        assert_eq!(cap.positions.len(), patches.len() * coords.len());
        let (mut pos_max, mut deg_max, mut identical) = (0f64, 0f64, 0usize);
        for (t, (p, n)) in patches.iter().enumerate() {
            let patch = PnPatch::new(*p, *n);
            for (id, w) in coords.iter().enumerate() {
                let (cp, cn) = patch.eval_basis(&PnBasis::new(w.x, w.y, w.z));
                let s = t * coords.len() + id;
                let (gp, gn) = (cap.positions[s], cap.normals[s]);
                pos_max = pos_max.max((gp.as_dvec3() - cp.as_dvec3()).length() / diag);
                let cos = gn
                    .as_dvec3()
                    .normalize_or_zero()
                    .dot(cn.as_dvec3().normalize_or_zero());
                deg_max = deg_max.max(cos.clamp(-1.0, 1.0).acos().to_degrees());
                identical += usize::from(gp == cp && gn == cn);
            }
        }
        println!(
            "L{level}: {} points, positions up to {pos_max:.3e} of the diagonal, normals up to \
             {deg_max:.3e} deg, {identical} bit-identical",
            cap.positions.len()
        );
        assert!(
            pos_max <= POSITION_REL,
            "L{level}: positions differ by {pos_max:e}"
        );
        assert!(
            deg_max <= NORMAL_DEG,
            "L{level}: normals differ by {deg_max:e} deg"
        );
    }
}

#[test]
fn the_pn_compute_pass_is_valid_webgpu_wgsl() {
    let m = portloss::webgpu::wgsl::check_source(
        portloss::webgpu::pn::LABEL,
        portloss::webgpu::pn::SOURCE,
    )
    .unwrap();
    assert_eq!(m.entry_points, ["compute main"]);
    let glsl = portloss::webgpu::pn::glsl().unwrap();
    assert!(glsl.starts_with("#version 430 core"), "{glsl}");
    assert!(glsl.contains("layout(std430, binding = 2)"), "{glsl}");
}
