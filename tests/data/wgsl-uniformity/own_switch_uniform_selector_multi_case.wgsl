// verdict: accepted
// source: portloss (a multi-selector case on a uniform selector)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  var c = vec4f(0.0);
  switch i32(u.w) {
    case 0, 1: {
      c = textureSample(t, s, uv);
    }
    case 2, default: {
      c = textureSampleBias(t, s, uv, 1.0);
    }
  }
  return c;
}
