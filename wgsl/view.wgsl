// Screen and view space for the passes that read linear depth. size = (w, h, 1/w, 1/h) of the
// image; proj turns a pixel and its linear depth into view space: xy = (uv * proj.xy +
// proj.zw) * depth, z = -depth, uv = (pix + 0.5) / size (any perspective projection with
// w = -z; src/passes/ao/mod.rs ViewUniforms). Pixels are integer coordinates, y up (the entry
// files make them from @builtin(position) with texel.wgsl's yUpPixel, as floor of gl_FragCoord
// in GL).
//
// Needs nothing from the entry file.

fn viewPos(pix: vec2f, d: f32, size: vec4f, proj: vec4f) -> vec3f {
    let uv = (pix + 0.5) * size.zw;
    return vec3f((uv * proj.xy + proj.zw) * d, -d);
}

// Whether pixel p lies in the size.x x size.y image.
fn inside(p: vec2f, size: vec4f) -> bool {
    return p.x >= 0.0 && p.y >= 0.0 && p.x < size.x && p.y < size.y;
}

// n at unit length; +z (facing the viewer) where n is zero.
fn unitNormal(n: vec3f) -> vec3f {
    let l2 = dot(n, n);
    if (l2 > 0.0) {
        return n * inverseSqrt(l2);
    }
    return vec3f(0.0, 0.0, 1.0);
}
