// verdict: refused
// source: portloss (an atomic's result is non-uniform)
@group(0) @binding(0) var<storage, read_write> counter: atomic<u32>;
@compute @workgroup_size(16)
fn main() {
  let n = atomicAdd(&counter, 1u);
  if n == 0u {
    workgroupBarrier();
  }
}
