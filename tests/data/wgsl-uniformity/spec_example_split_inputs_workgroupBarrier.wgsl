// verdict: accepted
// source: WGSL spec § 15.2.10.3 Composite Value Analysis Limitations (the valid alternative)
@compute @workgroup_size(16, 1, 1)
fn main(@builtin(workgroup_id) wgid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
  if wgid.x == 1 {
    workgroupBarrier();
  }
}
