// verdict: refused
// source: portloss (every function is analysed, called or not: a helper branching on a private variable)
var<private> flag: f32;
fn unused() {
  if flag > 0.0 {
    workgroupBarrier();
  }
}
@compute @workgroup_size(16)
fn main() {
}
