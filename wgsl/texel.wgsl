// The one place where WebGPU's y-down framebuffer and textures meet the y-up pixel math of the
// passes (glsl_shared/view.glsl: pixels are integer coordinates, y up from the bottom row, as
// gl_FragCoord in GL). Every entry file converts at its boundary with these and nowhere else:
// the library functions get y-up pixels and y-up texel addresses exactly as in GLSL.
//
// - yUpPixel: @builtin(position) (framebuffer coordinates, y down from the top, pixel centres
//   at .5) to the y-up integer pixel of an image `height` rows high.
// - loadUp / loadUpLayer: texelFetch at a y-up address p of an image a pass rendered (row 0 of a
//   WebGPU texture is the TOP row: the y-up row p.y is row height - 1 - p.y). The address must
//   lie inside the texture (as texelFetch's; the callers guard as the GLSL does).
// - loadTable: texelFetch of a table the CPU uploads (src/passes/ao/tables.rs: kernel, noise,
//   jitter), which is addressed by its rows as uploaded: both glTexImage2D and WebGPU's
//   writeTexture put the first row of data at texel row 0, so the same data needs no flip.
//
// Needs nothing from the entry file.

fn yUpPixel(pos: vec4f, height: f32) -> vec2f {
    return vec2f(floor(pos.x), height - 1.0 - floor(pos.y));
}

fn loadUp(t: texture_2d<f32>, p: vec2i) -> vec4f {
    return textureLoad(t, vec2i(p.x, i32(textureDimensions(t).y) - 1 - p.y), 0);
}

fn loadUpLayer(t: texture_2d_array<f32>, p: vec2i, layer: i32) -> vec4f {
    return textureLoad(t, vec2i(p.x, i32(textureDimensions(t).y) - 1 - p.y), layer, 0);
}

fn loadTable(t: texture_2d<f32>, p: vec2i) -> vec4f {
    return textureLoad(t, p, 0);
}
