// verdict: accepted
// source: portloss (the same helper called in uniform control flow, its result then branched on)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
fn shade(uv: vec2f) -> vec4f {
  return textureSample(t, s, uv);
}
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  let c = shade(uv);
  if c.x > 0.5 {
    return c;
  }
  return vec4f(0.0);
}
