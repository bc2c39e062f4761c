// verdict: refused
// source: portloss (a sample inside a loop with a non-uniform bound)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  var acc = vec4f(0.0);
  for (var i = 0; i < i32(uv.x * 8.0); i++) {
    acc += textureSample(t, s, uv + f32(i));
  }
  return acc;
}
