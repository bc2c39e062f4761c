mod ao_common;
use ao_common::*;
use portloss::profile::Tier;
use portloss::render::{ColorFormat, Uniform, FULLSCREEN_ATTRIBUTES};
#[test]
fn scratch3() {
    with_gpu(&Under::Webgl1(Tier::desktop()), |g| {
        let t = g.create_target(4, 4, &[ColorFormat::RgbaF32], false).unwrap();
        let p = g.program("fullscreen.vert", "linearize.frag", &FULLSCREEN_ATTRIBUTES).unwrap_or_else(|e| panic!("{e:#}"));
        let _ = (p, Uniform::Int(0));
        // a float source texture with exact values
        let vals: Vec<f32> = (0..64).map(|i| 1.0 / 3.0 + i as f32 * 1.2345678).collect();
        let src = g.create_data_texture(4, 4, portloss::render::DataTexels::RgbaF32(&vals)).unwrap();
        let p = g.program_with_defines("fullscreen.vert", "linearize.frag", &FULLSCREEN_ATTRIBUTES, &[("PACKED_DEPTH", "0".into())]).unwrap();
        g.bind_target(&t).unwrap(); g.use_program(&p); g.bind_texture(0, src).unwrap();
        g.set_uniform(&p, "uSource", Uniform::Int(0)).unwrap();
        g.set_uniform(&p, "uInvSize", Uniform::Vec2([0.25, 0.25])).unwrap();
        g.draw_fullscreen().unwrap();
        let out = g.read_rgba_f32(&t).unwrap();
        for i in 0..4 { eprintln!("in {:.9} out {:.9}", vals[i*4+3], out[i*4]); }
    });
}
