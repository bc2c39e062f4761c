mod ao_common;
use ao_common::*;
use glam::{Vec3, Vec4};
use portloss::passes::ao::AoParams;
use portloss::profile::Tier;
use portloss::scene::{CameraDesc, Mesh};

fn analytic(z: f32, r: f32) -> f32 {
    let n = 400;
    let mut s = 0.0f64;
    for i in 0..n { for j in 0..n {
        let th = (i as f64 + 0.5) / n as f64 * std::f64::consts::FRAC_PI_2;
        let ph = (j as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
        let wz = th.sin() * ph.sin();
        if wz >= 0.0 { continue; }
        let d = z as f64 / -wz;
        let w = (1.0 - d * d / (r as f64 * r as f64)).max(0.0);
        s += w * th.cos() * th.sin() * (std::f64::consts::FRAC_PI_2 / n as f64) * (std::f64::consts::TAU / n as f64);
    }}
    (s / std::f64::consts::PI) as f32
}

#[test]
fn corner() {
    let q = |a: Vec3, b: Vec3, c: Vec3, d: Vec3, n: Vec3, m: &mut Mesh| {
        let o = m.positions.len() as u32;
        m.positions.extend([a, b, c, d]); m.normals.extend([n; 4]);
        m.indices.extend([o, o + 1, o + 2, o, o + 2, o + 3]);
    };
    let mut mesh = Mesh { positions: vec![], normals: vec![], indices: vec![] };
    q(Vec3::new(-20., 0., 0.), Vec3::new(-20., 0., 20.), Vec3::new(20., 0., 20.), Vec3::new(20., 0., 0.), Vec3::Y, &mut mesh);
    q(Vec3::new(-20., 0., 0.), Vec3::new(20., 0., 0.), Vec3::new(20., 20., 0.), Vec3::new(-20., 20., 0.), Vec3::Z, &mut mesh);
    let cam = CameraDesc { eye: [0.0, 5.0, 9.0], target: [0.0, 0.0, 1.0], ..CameraDesc::default() };
    let size = (320u32, 240u32);
    let p = AoParams { intensity: 1.0, bias: std::env::var("BIAS").map(|v| v.parse().unwrap()).unwrap_or(0.1), ..AoParams::default() };
    let frame = frame_for(&cam, size.0, size.1);
    let inv_view = frame.model_view.inverse();
    let vu = portloss::passes::ao::ViewUniforms::new(&frame, &p);
    for (u, m) in [(Under::Gl4, "ssao"), (Under::Gl4, "hbao"), (Under::Gl4, "hbao+"), (Under::Webgl1(Tier::desktop()), "hbao"), (Under::Webgl1(Tier::min()), "hbao")] {
        let r = with_gpu(&u, |g| render_ao(g, &mesh, &cam, size, m, &p, 1)).unwrap();
        let mut bins = vec![(0.0f64, 0.0f64, 0usize); 12];
        for y in 0..size.1 { for x in 0..size.0 {
            let i = (y * size.0 + x) as usize;
            let d = r.depth[i]; if d <= 0.0 { continue; }
            let gy = (size.1 - 1 - y) as f32;
            let uv = [(x as f32 + 0.5) / size.0 as f32, (gy + 0.5) / size.1 as f32];
            let vp = Vec3::new((uv[0] * vu.proj_info[0] + vu.proj_info[2]) * d, (uv[1] * vu.proj_info[1] + vu.proj_info[3]) * d, -d);
            let w = inv_view * Vec4::new(vp.x, vp.y, vp.z, 1.0);
            if w.y.abs() > 0.02 || w.z <= 0.0 || w.x.abs() > 3.0 { continue; }
            let b = (w.z / 0.25) as usize; if b >= bins.len() { continue; }
            bins[b].0 += analytic(w.z, p.radius) as f64 * 0.0 + (1.0 - r.unblurred[i]) as f64; bins[b].1 += 0.0; bins[b].2 += 1;
        }}
        let line: Vec<String> = bins.iter().enumerate().map(|(b, (s, _, n))| { let z = (b as f32 + 0.5) * 0.25; format!("z{:.2}: {:.3}/{:.3} (n{})", z, if *n > 0 { s / *n as f64 } else { f64::NAN }, analytic(z, p.radius), n) }).collect();
        eprintln!("{} {m}: {}", u.label(), line.join("  "));
    }
}
