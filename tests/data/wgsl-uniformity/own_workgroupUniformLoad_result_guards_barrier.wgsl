// verdict: accepted
// source: portloss (workgroupUniformLoad's result is uniform: the point of it)
var<workgroup> shared_count: u32;
@compute @workgroup_size(16)
fn main(@builtin(local_invocation_index) lid: u32) {
  if lid == 0u {
    shared_count = 4u;
  }
  let n = workgroupUniformLoad(&shared_count);
  if n > 2u {
    workgroupBarrier();
  }
}
