// verdict: accepted
// source: portloss (select is a value, not control flow: a non-uniform select before a sample)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  let w = select(0.0, 1.0, uv.x > 0.5);
  return w * textureSample(t, s, uv);
}
