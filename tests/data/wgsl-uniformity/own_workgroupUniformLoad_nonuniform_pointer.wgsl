// verdict: refused
// source: portloss (workgroupUniformLoad's pointer must be uniform)
var<workgroup> shared_values: array<u32, 16>;
@compute @workgroup_size(16)
fn main(@builtin(local_invocation_index) lid: u32) {
  let n = workgroupUniformLoad(&shared_values[lid]);
  shared_values[0] = n;
}
