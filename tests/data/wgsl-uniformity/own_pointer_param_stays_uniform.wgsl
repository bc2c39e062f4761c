// verdict: accepted
// source: portloss (a function writes a uniform value through a pointer parameter)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
fn load_into(p: ptr<function, f32>) {
  *p = u.y;
}
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  var x = 0.0;
  load_into(&x);
  if x > 0.5 {
    return textureSample(t, s, uv);
  }
  return vec4f(0.0);
}
