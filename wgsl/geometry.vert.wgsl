// Geometry pass: view-space position and normal for the G-buffer.
//
// The port's one change: WebGPU's clip-space depth is [0, w] where GL's is [-w, w], and the
// Rust side passes gl4's projection unchanged, so the clip position's z is remapped to
// 0.5 * (z + w) after the GLSL's uProjection * viewPos (x, y, w unchanged: clip-space y is up
// in both APIs).

struct VertexUniforms {
    uModelView: mat4x4f,
    uProjection: mat4x4f,
    uNormalMatrix: mat3x3f,
}
@group(0) @binding(0) var<uniform> u: VertexUniforms;

struct VertexOut {
    @builtin(position) position: vec4f,
    @location(0) vViewPos: vec3f,
    @location(1) vViewNormal: vec3f,
}

@vertex
fn vs_main(@location(0) aPosition: vec3f, @location(1) aNormal: vec3f) -> VertexOut {
    var o: VertexOut;
    let viewPos = u.uModelView * vec4f(aPosition, 1.0);
    o.vViewPos = viewPos.xyz;
    o.vViewNormal = u.uNormalMatrix * aNormal;
    let clip = u.uProjection * viewPos;
    // GL's [-w, w] depth into WebGPU's [0, w] (the port's change, see above).
    o.position = vec4f(clip.x, clip.y, 0.5 * (clip.z + clip.w), clip.w);
    return o;
}
