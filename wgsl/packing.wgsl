// How values are stored in 8-bit channels and read back, for the WebGL 1 tiers without float
// colour buffers or float textures: the G-buffer's normals (n * 0.5 + 0.5), linear depth / far
// in four bytes (src/passes/geometry.rs unpack_depth is the CPU inverse), two bytes a table
// value (src/passes/ao/tables.rs writes them). WebGPU has float-renderable targets and float
// textures, so its passes store floats; ported whole for gbuffer.wgsl's PACKED_NORMALS branch
// (always 0 under WebGPU) and to keep the library one with glsl_shared/packing.glsl.
//
// Needs nothing from the entry file.

fn packNormal(n: vec3f) -> vec4f {
    return vec4f(n * 0.5 + 0.5, 1.0);
}

fn unpackNormal(c: vec4f) -> vec3f {
    return c.xyz * 2.0 - 1.0;
}

// d in [0, 1) into 8-bit channels, most significant first. With f32 this keeps about 24 bits.
fn packDepth(d: f32) -> vec4f {
    var enc = fract(d * vec4f(1.0, 255.0, 65025.0, 16581375.0));
    enc -= enc.yzww * vec4f(1.0 / 255.0, 1.0 / 255.0, 1.0 / 255.0, 0.0);
    return enc;
}

fn unpackDepth(c: vec4f) -> f32 {
    return dot(c, vec4f(1.0, 1.0 / 255.0, 1.0 / 65025.0, 1.0 / 16581375.0));
}

// The integer each 8-bit channel holds (0 to 255).
fn byteValues(c: vec4f) -> vec4f {
    return floor(c * 255.0 + 0.5);
}

// Two bytes a value (hi, lo), 16-bit fixed point on [-1, 1].
fn decode2(t: vec4f) -> vec2f {
    let b = byteValues(t);
    return (b.xz + b.yw * (1.0 / 256.0)) * (512.0 / 65535.0) - 1.0;
}
