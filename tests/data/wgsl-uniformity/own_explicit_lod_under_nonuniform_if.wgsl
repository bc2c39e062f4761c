// verdict: accepted
// source: portloss (textureSampleLevel, textureSampleGrad and textureGather need no uniformity)
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@group(0) @binding(4) var td: texture_depth_2d;
@group(0) @binding(5) var sc: sampler_comparison;
@fragment
fn main(@location(0) uv: vec2f) -> @location(0) vec4f {
  var c = vec4f(0.0);
  if uv.x > 0.5 {
    c += textureSampleLevel(t, s, uv, 0.0);
    c += textureSampleGrad(t, s, uv, vec2f(0.01), vec2f(0.01));
    c += textureGather(0, t, s, uv);
    c.x += textureSampleCompareLevel(td, sc, uv, 0.5);
    c += textureLoad(t, vec2i(uv), 0);
  }
  return c;
}
