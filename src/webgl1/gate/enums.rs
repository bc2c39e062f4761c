//! The WebGL enums the gate's messages name, and the two WebGL 1 extension enums the driver (ES 3)
//! spells differently.

/// HALF_FLOAT_OES: WebGL 1's enum for half-float texel data (ES 3's HALF_FLOAT is 0x140B).
pub const HALF_FLOAT_OES: u32 = 0x8D61;
/// UNSIGNED_INT_24_8_WEBGL from WEBGL_depth_texture.
pub const UNSIGNED_INT_24_8_WEBGL: u32 = 0x84FA;

/// The name of a GL enum as a message shows it; unknown ones in hex.
pub fn enum_name(e: u32) -> String {
    let name = match e {
        glow::RGBA => "RGBA",
        glow::RGB => "RGB",
        glow::ALPHA => "ALPHA",
        glow::LUMINANCE => "LUMINANCE",
        glow::LUMINANCE_ALPHA => "LUMINANCE_ALPHA",
        glow::DEPTH_COMPONENT => "DEPTH_COMPONENT",
        glow::DEPTH_STENCIL => "DEPTH_STENCIL",
        glow::UNSIGNED_BYTE => "UNSIGNED_BYTE",
        glow::UNSIGNED_SHORT => "UNSIGNED_SHORT",
        glow::UNSIGNED_INT => "UNSIGNED_INT",
        glow::FLOAT => "FLOAT",
        HALF_FLOAT_OES => "HALF_FLOAT_OES",
        glow::HALF_FLOAT => "HALF_FLOAT (ES 3)",
        glow::NEAREST => "NEAREST",
        glow::LINEAR => "LINEAR",
        glow::REPEAT => "REPEAT",
        glow::CLAMP_TO_EDGE => "CLAMP_TO_EDGE",
        glow::MIRRORED_REPEAT => "MIRRORED_REPEAT",
        glow::TEXTURE_2D => "TEXTURE_2D",
        glow::TEXTURE_2D_ARRAY => "TEXTURE_2D_ARRAY",
        glow::TEXTURE_3D => "TEXTURE_3D",
        glow::R32F => "R32F",
        glow::RGBA32F => "RGBA32F",
        glow::RGBA16F => "RGBA16F",
        glow::RED => "RED",
        glow::ARRAY_BUFFER => "ARRAY_BUFFER",
        glow::ELEMENT_ARRAY_BUFFER => "ELEMENT_ARRAY_BUFFER",
        glow::UNIFORM_BUFFER => "UNIFORM_BUFFER",
        glow::STATIC_DRAW => "STATIC_DRAW",
        glow::DYNAMIC_DRAW => "DYNAMIC_DRAW",
        glow::STREAM_DRAW => "STREAM_DRAW",
        glow::BYTE => "BYTE",
        glow::SHORT => "SHORT",
        glow::TEXTURE_CUBE_MAP => "TEXTURE_CUBE_MAP",
        glow::VERTEX_SHADER => "VERTEX_SHADER",
        glow::FRAGMENT_SHADER => "FRAGMENT_SHADER",
        glow::LOW_FLOAT => "LOW_FLOAT",
        glow::MEDIUM_FLOAT => "MEDIUM_FLOAT",
        glow::HIGH_FLOAT => "HIGH_FLOAT",
        glow::LOW_INT => "LOW_INT",
        glow::MEDIUM_INT => "MEDIUM_INT",
        glow::HIGH_INT => "HIGH_INT",
        _ => return format!("0x{e:04X}"),
    };
    name.to_string()
}

/// The detail for a texture target the gate does not implement.
pub fn texture_target(target: u32) -> String {
    format!("target {}", enum_name(target))
}
