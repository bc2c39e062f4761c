// verdict: accepted
// source: portloss (the same variable, assigned a uniform value after the if)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  var k = 0;
  if uv.x > 0.5 {
    k = 1;
  }
  k = i32(u.x);
  if k == 1 {
    return textureSample(t, s, uv);
  }
  return vec4f(0.0);
}
