// verdict: accepted
// source: portloss (a vertex stage has no uniformity requirement to break)
@vertex
fn main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
  var p = vec4f(0.0, 0.0, 0.0, 1.0);
  if i > 1u {
    p.x = 1.0;
  }
  return p;
}
