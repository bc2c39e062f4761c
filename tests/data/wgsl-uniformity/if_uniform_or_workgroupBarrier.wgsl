// verdict: accepted
// source: WebGPU CTS shader/validation/uniformity/uniformity.spec.ts, "basics": if, condition uniform_or, op workgroupBarrier
@group(0) @binding(2) var<storage, read> ro_buffer: array<f32, 4>;
@group(0) @binding(3) var<storage, read_write> rw_buffer: array<f32, 4>;
@group(0) @binding(4) var<uniform> uniform_buffer: vec4f;
var<private> priv_var: array<u32, 4>;
var<workgroup> wg: f32;
const c = false;
override o: f32 = 0.0;

@compute @workgroup_size(16)
fn main(@builtin(global_invocation_id) p: vec3u) {
  let u_let = uniform_buffer.x;
  let n_let = rw_buffer[0];
  var u_f = uniform_buffer.z;
  var n_f = rw_buffer[1];
  if u_let == 0.0 || uniform_buffer.y > 1.0 {
    workgroupBarrier();
  }
}
