// One triangle covering the viewport, from the vertex index: corners (-1,-1), (3,-1), (-1,3),
// as gl4's fullscreen.vert makes them from gl_VertexID (a draw of 3 vertices, no buffer).
// Clip-space y is up in both APIs: no flip.

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    let corner = vec2f(select(-1.0, 3.0, i == 1u), select(-1.0, 3.0, i == 2u));
    return vec4f(corner, 0.0, 1.0);
}
