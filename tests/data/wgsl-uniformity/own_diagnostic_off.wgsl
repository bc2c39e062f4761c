// verdict: accepted
// source: portloss (diagnostic(off, derivative_uniformity) turns the rule off, WGSL § 2.3)
diagnostic(off, derivative_uniformity);
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  if uv.x > 0.5 {
    return textureSample(t, s, uv);
  }
  return vec4f(0.0);
}
