use portloss::passes::ao::{AoParams, tables::AoTables};
#[test]
fn scratch3() {
    let p = AoParams { ssao_samples: std::env::var("N").map(|v| v.parse().unwrap()).unwrap_or(16), seed: std::env::var("S").map(|v| v.parse().unwrap()).unwrap_or(AoParams::default().seed), ..AoParams::default() };
    let t = AoTables::new(&p);
    for z in [0.125f32, 0.375, 0.625, 0.875] {
        let (mut occ, mut n) = (0.0, 0);
        for a in 0..360 {
            let (c, s) = ((a as f32).to_radians().cos(), (a as f32).to_radians().sin());
            for k in &t.ssao_kernel {
                // rotate tangent xy by a; tangent y axis = toward -world z
                let ky = k[0] * s + k[1] * c;
                let wz = z - p.radius * ky;
                if wz < 0.0 { occ += 1.0; }
                n += 1;
            }
        }
        eprintln!("z {z}: kernel estimate {:.3}", occ / n as f32);
    }
}
