// verdict: refused
// source: WGSL spec § 15.2.10.1 Invalid textureSample Function Call
@group(0) @binding(0) var t: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<uniform> u: vec4f;
@group(0) @binding(3) var<storage, read_write> rw: array<f32, 4>;
@fragment
fn main(@builtin(position) pos: vec4f) {
  if (pos.x < 0.5) {
    _ = textureSample(t, s, pos.xy);
  }
}
