// verdict: refused
// source: WebGPU CTS shader/validation/uniformity/uniformity.spec.ts, "basics": if, condition nonuniform_builtin, op fwidth
@group(0) @binding(0) var tex: texture_2d<f32>;
@group(0) @binding(1) var s: sampler;
@group(0) @binding(2) var<storage, read> ro_buffer: array<f32, 4>;
@group(0) @binding(3) var<storage, read_write> rw_buffer: array<f32, 4>;
@group(0) @binding(4) var<uniform> uniform_buffer: vec4f;
@group(0) @binding(5) var tex_depth: texture_depth_2d;
@group(0) @binding(6) var s_comp: sampler_comparison;
var<private> priv_var: array<u32, 4>;
const c = false;
override o: f32 = 0.0;

@fragment
fn main(@builtin(position) p: vec4f) {
  let u_let = uniform_buffer.x;
  let n_let = rw_buffer[0];
  var u_f = uniform_buffer.z;
  var n_f = rw_buffer[1];
  if p.x == 0.0 {
    let x = fwidth(0.0);
  }
}
