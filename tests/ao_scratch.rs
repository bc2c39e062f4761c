mod ao_common;
use ao_common::*;
use portloss::passes::ao::AoParams;
use portloss::profile::Tier;
use portloss::measure::{image_diff, metrics};

#[test]
fn scratch() {
    let (mesh, cam) = hall();
    let size = (std::env::var("W").map(|v| v.parse().unwrap()).unwrap_or(320u32), std::env::var("H").map(|v| v.parse().unwrap()).unwrap_or(180u32));
    let p = AoParams::default();
    for m in ["ssao", "hbao", "hbao+"] {
        let mut runs = vec![];
        for u in [Under::Gl4, Under::Webgl1(Tier::desktop()), Under::Webgl1(Tier::min())] {
            let r = with_gpu(&u, |g| render_ao(g, &mesh, &cam, size, m, &p, 1)).unwrap_or_else(|e| panic!("{} {m}: {e:#}", u.label()));
            let img = grey(size.0, size.1, &r.ao);
            let name = format!("/tmp/aow/{}-{}.png", u.label().replace('/', "-"), m);
            std::fs::write(&name, portloss::output::png_bytes(size.0, size.1, &img.to_rgba8()).unwrap()).unwrap();
            std::fs::write(name.replace(".png", "-final.png"), portloss::output::png_bytes(size.0, size.1, &r.final_image.to_rgba8()).unwrap()).unwrap();
            let mean: f32 = r.ao.iter().sum::<f32>() / r.ao.len() as f32;
            eprintln!("{m} {}: mean ao {mean:.4} finite {}", u.label(), all_finite(&r.ao));
            runs.push(r);
        }
        for i in 1..3 {
            let a = grey(size.0, size.1, &runs[0].ao);
            let b = grey(size.0, size.1, &runs[i].ao);
            let d = image_diff::diff(&a, &b).unwrap();
            let f = metrics::compare(&runs[0].final_image, &runs[i].final_image).unwrap();
            let dr = image_diff::diff(&grey(size.0, size.1, &runs[0].unblurred), &grey(size.0, size.1, &runs[i].unblurred)).unwrap();
            eprintln!("{m} gl4 vs {i}: ao rmse {:.5} max {:.5} | raw rmse {:.5} max {:.5} | final rmse {:.5} max {:.5} flip {:.5} p99 {:.5}", d.rmse, d.max_abs, dr.rmse, dr.max_abs, f.rmse, f.max_abs, f.flip_mean, f.flip_p99);
        }
    }
}
