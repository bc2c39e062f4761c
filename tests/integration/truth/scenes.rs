//! Ground truth of the AO quantity on scenes with known answers: an open plane (no occlusion)
//! and a 90° inner corner (occlusion against an analytic integral computed here, independently
//! of the ray tracer). Small images (64×48) so the tests stay fast.

use crate::support::truth::TruthSetup;
use glam::Vec3;
use portloss::passes::ao::AoParams;
use portloss::scene::{CameraDesc, Mesh};
use portloss::truth::{
    cpu_gbuffer, ground_truth, ground_truth_with_threads, world_position, PixelUnprojector,
    TruthRequest,
};

const W: u32 = 64;
const H: u32 = 48;

/// Appends a grid of `nu`×`nv` quads spanning `origin + s·u + t·v`, s, t in [0, 1], with the
/// triangles wound counter-clockwise seen from `normal`'s side and `normal` at every vertex.
fn add_grid(mesh: &mut Mesh, origin: Vec3, u: Vec3, v: Vec3, nu: u32, nv: u32, normal: Vec3) {
    let base = mesh.positions.len() as u32;
    for j in 0..=nv {
        for i in 0..=nu {
            let p = origin + u * (i as f32 / nu as f32) + v * (j as f32 / nv as f32);
            mesh.positions.push(p);
            mesh.normals.push(normal);
        }
    }
    let flip = u.cross(v).dot(normal) < 0.0;
    let at = |i: u32, j: u32| base + j * (nu + 1) + i;
    for j in 0..nv {
        for i in 0..nu {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if flip {
                mesh.indices.extend_from_slice(&[a, c, b, a, d, c]);
            } else {
                mesh.indices.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
    }
}

pub(super) fn open_plane() -> Mesh {
    let mut m = Mesh::default();
    add_grid(
        &mut m,
        Vec3::new(-10.0, 0.0, -10.0),
        Vec3::new(20.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 20.0),
        16,
        16,
        Vec3::Y,
    );
    m
}

/// Floor y = 0 for x in [-12, 0], wall x = 0 for y in [0, 10], both z in [-12, 12]; the wall
/// faces the floor (normal -X).
pub(super) fn inner_corner() -> Mesh {
    let mut m = Mesh::default();
    add_grid(
        &mut m,
        Vec3::new(-12.0, 0.0, -12.0),
        Vec3::new(12.0, 0.0, 0.0),
        Vec3::new(0.0, 0.0, 24.0),
        12,
        24,
        Vec3::Y,
    );
    add_grid(
        &mut m,
        Vec3::new(0.0, 0.0, -12.0),
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::new(0.0, 0.0, 24.0),
        10,
        24,
        -Vec3::X,
    );
    m
}

/// The camera both open-plane tests look down at the plane with.
pub(super) fn plane_camera() -> CameraDesc {
    CameraDesc {
        eye: [0.7, 6.0, 3.0],
        target: [0.0, 0.0, -1.0],
        ..CameraDesc::default()
    }
}

pub(super) fn corner_camera() -> CameraDesc {
    CameraDesc {
        eye: [-4.0, 3.0, 0.0],
        target: [0.0, 0.3, 0.0],
        up: [0.0, 1.0, 0.0],
        ..CameraDesc::default()
    }
}

/// The analytic occlusion of a floor point at distance `x` from the wall of the 90° wedge, by a
/// midpoint quadrature of the definition over the hemisphere:
/// (1/π) ∫∫ W(d(θ, φ)) cosθ sinθ dθ dφ, where the direction (sinθ cosφ towards the wall,
/// cosθ up, sinθ sinφ along the crease) reaches the wall at d = x / (sinθ cosφ) when cosφ > 0.
fn wedge_occlusion_quadrature(x: f64, radius: f64) -> f64 {
    let (nt, np) = (800usize, 1600usize);
    let (dt, dp) = (
        std::f64::consts::FRAC_PI_2 / nt as f64,
        std::f64::consts::TAU / np as f64,
    );
    let mut sum = 0.0;
    for i in 0..nt {
        let th = (i as f64 + 0.5) * dt;
        let (s, c) = th.sin_cos();
        for j in 0..np {
            let toward = s * ((j as f64 + 0.5) * dp).cos();
            if toward <= 0.0 {
                continue;
            }
            let d = x / toward;
            let w = (1.0 - d * d / (radius * radius)).max(0.0);
            sum += w * c * s;
        }
    }
    sum * dt * dp / std::f64::consts::PI
}

/// The same integral in closed form (projecting the cosine-weighted hemisphere onto the disk,
/// a = x/R): (1 + 2a²)(1/2 − asin(a)/π) − 3a√(1−a²)/π for a < 1, else 0.
pub(crate) fn wedge_occlusion_closed(x: f64, radius: f64) -> f64 {
    let a = x / radius;
    if a >= 1.0 {
        return 0.0;
    }
    (1.0 + 2.0 * a * a) * (0.5 - a.asin() / std::f64::consts::PI)
        - 3.0 * a * (1.0 - a * a).sqrt() / std::f64::consts::PI
}

#[test]
fn the_wedge_integral_quadrature_matches_its_closed_form() {
    for x in [0.0, 0.05, 0.3, 0.9, 1.5, 1.99, 2.5] {
        let q = wedge_occlusion_quadrature(x, 2.0);
        let c = wedge_occlusion_closed(x, 2.0);
        assert!(
            (q - c).abs() < 2e-4,
            "x = {x}: quadrature {q}, closed form {c}"
        );
    }
    assert!((wedge_occlusion_closed(0.0, 2.0) - 0.5).abs() < 1e-12);
}

#[test]
fn cpu_gbuffer_reconstructs_points_on_the_plane() {
    let mesh = open_plane();
    let cam = plane_camera();
    let g = cpu_gbuffer(&mesh, &cam, W, H).unwrap();
    let un = PixelUnprojector::new(&cam, W, H);
    let view = cam.view_matrix();
    let up_view = view.transform_vector3(Vec3::Y);
    let eye = Vec3::from(cam.eye);
    let mut covered = 0;
    for py in 0..H {
        for px in 0..W {
            let i = (py * W + px) as usize;
            if g.depth[i] <= 0.0 {
                continue;
            }
            covered += 1;
            let p = world_position(&cam, W, H, px, py, g.depth[i]);
            assert!(p.y.abs() < 1e-4, "pixel ({px}, {py}) reads back at {p}");
            assert!((g.normals[i] - up_view).length() < 1e-5);
            // Depth against the analytic ray-plane intersection.
            let dir_view = un.direction(px, py);
            let dir = view.inverse().transform_vector3(dir_view);
            let t = -eye.y / dir.y;
            let d_expected = t * -dir_view.z;
            assert!((g.depth[i] - d_expected).abs() < 1e-4 * d_expected);
        }
    }
    assert!(
        covered > (W * H / 2) as usize,
        "only {covered} pixels covered"
    );
}

#[test]
fn an_open_plane_is_unoccluded() {
    let mesh = open_plane();
    let cam = plane_camera();
    let setup = TruthSetup::new(&mesh, &cam, W, H);
    let t = ground_truth(&setup.request(256)).unwrap();
    assert_eq!(t.ao.len(), (W * H) as usize);
    assert_eq!((t.max_rays, t.rays_max), (256, 256));
    assert_eq!(t.invalid_pixels, 0);
    assert!(t.covered_pixels > 0);
    for (i, (&ao, &se)) in t.ao.iter().zip(&t.std_error).enumerate() {
        // Nothing above the plane: no ray can hit, AO is exactly 1 (and so is the background).
        assert!(
            (ao - 1.0).abs() <= 4.0 * se + 1e-6,
            "pixel {i}: ao {ao} ± {se}"
        );
        assert_eq!(ao, 1.0, "pixel {i}");
    }
    assert_eq!(t.std_error_max, 0.0);
}

struct CornerRun {
    cam: CameraDesc,
    g: portloss::passes::geometry::GBufferData,
    truth: portloss::truth::Truth,
    params: AoParams,
}

fn corner_run(rays: u32) -> CornerRun {
    let mesh = inner_corner();
    let cam = corner_camera();
    let setup = TruthSetup::new(&mesh, &cam, W, H);
    let truth = ground_truth(&setup.request(rays)).unwrap();
    let TruthSetup {
        gbuffer: g, params, ..
    } = setup;
    CornerRun {
        cam,
        g,
        truth,
        params,
    }
}

#[test]
fn an_inner_corner_darkens_toward_the_crease_as_the_integral_says() {
    let run = corner_run(2048);
    let (g, t, p) = (&run.g, &run.truth, &run.params);
    let r = p.radius as f64;
    // The centre column looks at the corner along a line perpendicular to the crease (z ≈ 0).
    let px = W / 2;
    let mut floor = Vec::new(); // (distance to the wall, ao, std error)
    let mut wall = Vec::new(); // (height above the floor, ao, std error)
    for py in 0..H {
        let i = (py * W + px) as usize;
        if g.depth[i] <= 0.0 {
            continue;
        }
        let q = world_position(&run.cam, W, H, px, py, g.depth[i]);
        assert!(q.z.abs() < 0.2, "centre column strays: {q}");
        if q.y.abs() < 1e-4 {
            floor.push((-q.x as f64, t.ao[i] as f64, t.std_error[i] as f64));
        } else {
            assert!(q.x.abs() < 1e-4, "neither floor nor wall: {q}");
            wall.push((q.y as f64, t.ao[i] as f64, t.std_error[i] as f64));
        }
    }
    assert!(
        floor.len() >= 15 && wall.len() >= 10,
        "{} floor, {} wall",
        floor.len(),
        wall.len()
    );
    for side in [&mut floor, &mut wall] {
        side.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Nearest the crease the value is close to the crease's own: 1 - 1.5 * 0.5 = 0.25.
        assert!(side[0].0 < 0.15, "nearest sample at {}", side[0].0);
        // Monotonic within noise: AO grows with the distance from the crease.
        for w in side.windows(2) {
            let (a, b) = (w[0], w[1]);
            let noise = 3.0 * (a.2 * a.2 + b.2 * b.2).sqrt();
            assert!(
                b.1 >= a.1 - noise - 1e-6,
                "AO falls from {:.4} at {:.3} to {:.4} at {:.3}",
                a.1,
                a.0,
                b.1,
                b.0
            );
        }
        // Against the analytic value, at every sample: within 4 standard errors plus 0.002 for
        // the quadrature (≤ 3e-4 in AO), the ray-origin offset and f32 reconstruction. Seen at
        // 2048 rays: |truth − analytic| ≤ 0.0017 with standard errors of 0.0001–0.001.
        for &(x, ao, se) in side.iter() {
            let expected = p.shade(wedge_occlusion_quadrature(x, r) as f32) as f64;
            eprintln!("x {x:.4}  truth {ao:.4} ± {se:.4}  analytic {expected:.4}");
            let tol = 4.0 * se + 0.002;
            assert!(
                (ao - expected).abs() <= tol,
                "at {x:.3} from the crease: truth {ao:.4} ± {se:.4}, analytic {expected:.4}"
            );
            if x >= r {
                assert_eq!(ao, 1.0);
            }
        }
        let (x0, ao0, _) = side[0];
        let crease = p.shade(0.5) as f64;
        assert!(
            ao0 < crease + 0.15 && x0 < 0.15,
            "near-crease AO {ao0} at {x0}"
        );
    }
    // The truth's own noise is small against the errors it judges.
    assert!(t.std_error_max < 0.02, "max std error {}", t.std_error_max);
    assert!(t.std_error_mean > 0.0);
}

#[test]
fn the_truth_is_deterministic_and_independent_of_the_thread_count() {
    let mesh = inner_corner();
    let cam = corner_camera();
    let setup = TruthSetup::new(&mesh, &cam, 24, 16);
    let params = setup.params;
    let req = setup.request(64);
    let a = ground_truth_with_threads(&req, 1).unwrap();
    let b = ground_truth_with_threads(&req, 3).unwrap();
    let c = ground_truth(&req).unwrap();
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.ao), bits(&b.ao));
    assert_eq!(bits(&a.ao), bits(&c.ao));
    assert_eq!(bits(&a.std_error), bits(&c.std_error));
    // Another seed gives other (but statistically equal) values.
    let other = AoParams {
        seed: 12345,
        ..params
    };
    let d = ground_truth(&TruthRequest {
        params: &other,
        ..req
    })
    .unwrap();
    assert_ne!(bits(&a.ao), bits(&d.ao));
}

#[test]
fn broken_gbuffer_pixels_and_bad_requests() {
    let mesh = inner_corner();
    let cam = corner_camera();
    let mut setup = TruthSetup::new(&mesh, &cam, 16, 12);
    let g = &mut setup.gbuffer;
    g.depth[3] = f32::NAN;
    g.normals[40] = Vec3::new(f32::INFINITY, 0.0, 0.0);
    g.depth[41] = 0.0; // background
    g.normals[42] = Vec3::ZERO; // faces the camera instead
    let params = setup.params;
    let req = setup.request(32);
    let t = ground_truth(&req).unwrap();
    assert!(t.ao[3].is_nan() && t.ao[40].is_nan());
    assert_eq!(t.invalid_pixels, 2);
    assert_eq!((t.ao[41], t.std_error[41]), (1.0, 0.0));
    assert!(t.ao[42].is_finite());
    assert!(t.std_error_mean.is_finite() && t.std_error_max.is_finite());
    // Radius 0: nothing occludes.
    let zero = AoParams {
        radius: 0.0,
        ..params
    };
    let t0 = ground_truth(&TruthRequest {
        params: &zero,
        ..req
    })
    .unwrap();
    assert!(t0.ao.iter().all(|v| v.is_nan() || *v == 1.0));
    // Errors: size mismatch, too few rays, a bad target, non-finite radius.
    assert!(ground_truth(&TruthRequest { width: 8, ..req }).is_err());
    assert!(ground_truth(&TruthRequest { max_rays: 1, ..req }).is_err());
    for target in [-0.1, f32::NAN, f32::INFINITY] {
        let e = ground_truth(&TruthRequest {
            target_error: target,
            ..req
        })
        .unwrap_err();
        assert!(format!("{e}").contains("target standard error"), "{e}");
    }
    let nan = AoParams {
        radius: f32::NAN,
        ..params
    };
    assert!(ground_truth(&TruthRequest {
        params: &nan,
        ..req
    })
    .is_err());
}

#[test]
fn the_hall_gets_a_sane_truth_at_a_tiny_size() {
    let scene = portloss::scene::Scene::builtin("hall").unwrap();
    let prepared = scene.load_mesh().unwrap();
    let (w, h) = (48, 27);
    let setup = TruthSetup::new(&prepared.mesh, &prepared.camera, w, h);
    let covered = setup.gbuffer.depth.iter().filter(|d| **d > 0.0).count();
    assert!(covered > (w * h) as usize * 9 / 10, "{covered} covered");
    let t = ground_truth(&setup.request(64)).unwrap();
    assert_eq!(t.invalid_pixels, 0);
    assert!(t.ao.iter().all(|v| (0.0..=1.0).contains(v)));
    let mean = t.ao.iter().map(|&v| v as f64).sum::<f64>() / t.ao.len() as f64;
    assert!(mean > 0.5 && mean < 0.98, "mean AO {mean}");
    assert!(t.ao.iter().any(|&v| v < 0.5), "no dark pixel at all");
}

/// A closed box [lo, hi], every face a 4×4 grid with its outward normal.
pub(super) fn add_box(mesh: &mut Mesh, lo: Vec3, hi: Vec3) {
    let d = hi - lo;
    let (ex, ey, ez) = (Vec3::X * d.x, Vec3::Y * d.y, Vec3::Z * d.z);
    add_grid(mesh, lo, ex, ez, 4, 4, -Vec3::Y);
    add_grid(mesh, lo + ey, ex, ez, 4, 4, Vec3::Y);
    add_grid(mesh, lo, ex, ey, 4, 4, -Vec3::Z);
    add_grid(mesh, lo + ez, ex, ey, 4, 4, Vec3::Z);
    add_grid(mesh, lo, ey, ez, 4, 4, -Vec3::X);
    add_grid(mesh, lo + ex, ey, ez, 4, 4, Vec3::X);
}

/// Size of the on-screen truth tests.
const VW: u32 = 96;
const VH: u32 = 72;

fn truth_of(mesh: &Mesh, camera: &CameraDesc, rays: u32) -> (portloss::truth::Truth, Vec<Vec3>) {
    let setup = TruthSetup::new(mesh, camera, VW, VH);
    let t = ground_truth(&setup.request(rays)).unwrap();
    let g = &setup.gbuffer;
    let world: Vec<Vec3> = (0..VW * VH)
        .map(|i| {
            let d = g.depth[i as usize];
            if d > 0.0 {
                world_position(camera, VW, VH, i % VW, i / VW, d)
            } else {
                Vec3::splat(f32::NAN)
            }
        })
        .collect();
    (t, world)
}

#[test]
fn an_occluder_below_the_bottom_image_edge_darkens_only_the_full_truth() {
    // Floor y = 0 and a wall z = 4.2 (facing the scene, 0.4 high) between the camera and the
    // floor the bottom rows show, entirely below the frustum's bottom plane.
    let camera = CameraDesc {
        eye: [0.0, 2.0, 6.0],
        target: [0.0, 0.0, 0.0],
        ..CameraDesc::default()
    };
    let mut mesh = open_plane();
    add_grid(
        &mut mesh,
        Vec3::new(-10.0, 0.0, 4.2),
        Vec3::new(20.0, 0.0, 0.0),
        Vec3::new(0.0, 0.4, 0.0),
        8,
        2,
        -Vec3::Z,
    );
    let un = PixelUnprojector::new(&camera, VW, VH);
    let view = camera.view_matrix();
    for x in [-1.0, 0.0, 1.0] {
        let (pix, _) = un
            .project(view.transform_point3(Vec3::new(x, 0.4, 4.2)))
            .unwrap();
        assert!(
            pix.y > VH as f32,
            "the wall's top edge is on screen at row {}",
            pix.y
        );
    }
    let (t, world) = truth_of(&mesh, &camera, 256);
    // Nothing on screen occludes a floor point (a plane does not occlude itself): the
    // on-screen truth is exactly unoccluded everywhere.
    let max_vis = t.occlusion_onscreen.iter().fold(0.0f32, |m, &o| m.max(o));
    assert_eq!(max_vis, 0.0, "on-screen occlusion {max_vis}");
    assert_eq!(t.ao_onscreen_mean, 1.0);
    // The full truth is occluded by the wall where the floor is within R of it: the bottom
    // rows, |x| < 1.
    let near: Vec<usize> = (0..world.len())
        .filter(|&i| world[i].z > 3.6 && world[i].x.abs() < 1.0)
        .collect();
    assert!(near.len() > 30, "{} pixels near the wall", near.len());
    for &i in &near {
        let (o, se) = (t.occlusion[i], t.occlusion_error[i]);
        assert!(
            o > 0.03 && o > 6.0 * se,
            "pixel {i} at {}: full occlusion {o} ± {se}",
            world[i]
        );
    }
    // Far from it the full truth is unoccluded too.
    let far_max = (0..world.len())
        .filter(|&i| world[i].z < 1.5)
        .map(|i| t.occlusion[i])
        .fold(0.0f32, f32::max);
    assert_eq!(far_max, 0.0);
}

#[test]
fn a_hidden_occluder_on_screen_counts_for_the_onscreen_truth() {
    // Floor y = 0 and a slab x in [-1.5, 1.5], y in [0.3, 0.9], z in [-1, 0] hovering over it,
    // all inside the view. The floor just in front of the slab (z in [0.05, 0.5]) is occluded
    // by the slab's front face (seen) and by its underside and far faces (hidden behind the
    // top and front faces, but on screen). The on-screen truth loses only occluders outside
    // the frustum, so here it is the full truth bit for bit: the same rays, every hit counted.
    // (The screen-visible truth before it called the hidden faces' occlusion, more than 0.05 a
    // pixel here, invisible.) Removing the hidden faces leaves the G-buffer as it is and lowers
    // the occlusion: they are real occluders.
    let camera = CameraDesc {
        eye: [0.0, 4.0, 6.0],
        target: [0.0, 0.0, 0.0],
        ..CameraDesc::default()
    };
    let (lo, hi) = (Vec3::new(-1.5, 0.3, -1.0), Vec3::new(1.5, 0.9, 0.0));
    let mut slab = open_plane();
    add_box(&mut slab, lo, hi);
    let mut front = open_plane();
    add_grid(
        &mut front,
        Vec3::new(lo.x, lo.y, hi.z),
        Vec3::new(hi.x - lo.x, 0.0, 0.0),
        Vec3::new(0.0, hi.y - lo.y, 0.0),
        4,
        4,
        Vec3::Z,
    );
    let (t, world) = truth_of(&slab, &camera, 512);
    let (t_front, world_front) = truth_of(&front, &camera, 512);
    let region: Vec<usize> = (0..world.len())
        .filter(|&i| {
            let p = world[i];
            p.y.abs() < 1e-3 && p.z > 0.05 && p.z < 0.5 && p.x.abs() < 1.2
        })
        .collect();
    assert!(
        region.len() > 40,
        "{} pixels in front of the slab",
        region.len()
    );
    let mut hidden = 0.0f64;
    for &i in &region {
        assert!(
            (world[i] - world_front[i]).length() < 1e-4,
            "G-buffers differ at {i}"
        );
        let (full, on, f) = (
            t.occlusion[i],
            t.occlusion_onscreen[i],
            t_front.occlusion[i],
        );
        assert_eq!(
            on.to_bits(),
            full.to_bits(),
            "pixel {i}: on-screen {on} full {full}"
        );
        // The hidden faces add occlusion: by far more than the noise at every pixel (the
        // two scenes' truths trace the same directions, so their difference has less noise
        // than either).
        assert!(
            full - f > 0.02 && full - f > 4.0 * t.occlusion_error[i],
            "pixel {i} at {}: full {full}, front face only {f}",
            world[i]
        );
        hidden += (full - f) as f64;
    }
    let hidden = hidden / region.len() as f64;
    eprintln!(
        "{} pixels: mean occlusion of the hidden faces {hidden:.4}",
        region.len()
    );
    assert!(hidden > 0.05, "mean hidden occlusion {hidden}");
}
