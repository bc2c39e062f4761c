// verdict: refused
// source: portloss (a sample's result is non-uniform: branching on it)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  let a = textureSample(t, s, uv);
  if a.x > 0.5 {
    return textureSample(t, s, uv * 2.0);
  }
  return a;
}
