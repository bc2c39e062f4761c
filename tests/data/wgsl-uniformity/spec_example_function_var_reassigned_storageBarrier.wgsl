// verdict: accepted
// source: WGSL spec § 15.2.10.2 Function-scope Variable Uniformity (only the storageBarrier, after x is reassigned from a uniform)
@group(0) @binding(0) var<storage, read_write> a: i32;
@group(0) @binding(1) var<uniform> b: i32;
@compute @workgroup_size(16, 1, 1)
fn main() {
  var x: i32;
  x = a;
  if x > 0 {
    x = 1;
  }
  x = b;
  if x < 0 {
    storageBarrier();
  }
}
