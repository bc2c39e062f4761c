// verdict: refused
// source: portloss (a plain read of a workgroup variable is non-uniform)
var<workgroup> shared_count: u32;
@compute @workgroup_size(16)
fn main() {
  if shared_count > 2u {
    workgroupBarrier();
  }
}
