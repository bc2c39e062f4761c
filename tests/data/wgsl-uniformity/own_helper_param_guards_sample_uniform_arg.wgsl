// verdict: accepted
// source: portloss (the same parameter passed a uniform buffer's value)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
fn maybe_sample(flag: f32, uv: vec2f) -> vec4f {
  if flag > 0.0 {
    return textureSample(t, s, uv);
  }
  return vec4f(0.0);
}
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  return maybe_sample(u.x, uv);
}
