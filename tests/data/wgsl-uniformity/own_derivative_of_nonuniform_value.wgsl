// verdict: accepted
// source: portloss (derivatives of a varying value, in uniform control flow: the common case)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  let d = fwidth(uv);
  let g = dpdx(uv.x) + dpdyFine(uv.y);
  return vec4f(d, g, 1.0);
}
