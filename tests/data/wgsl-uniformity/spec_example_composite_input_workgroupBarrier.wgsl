// verdict: refused
// source: WGSL spec § 15.2.10.3 Composite Value Analysis Limitations (a struct input with one non-uniform member)
struct Inputs {
  @builtin(workgroup_id) wgid: vec3<u32>,
  @builtin(local_invocation_index) lid: u32,
}
@compute @workgroup_size(16, 1, 1)
fn main(inputs: Inputs) {
  if inputs.wgid.x == 1 {
    workgroupBarrier();
  }
}
