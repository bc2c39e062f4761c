//! Property (proptest): on random sequences of WebGL 1 calls with random arguments, under random
//! tiers, the gate refuses exactly the calls the tier forbids, each with the right rule id, and
//! lets every other call through to the driver without a GL error.
//!
//! What a tier forbids is stated here a second time, independently of `webgl1::gate`: the
//! `Model` below keeps only what WebGL 1 says matters (extensions enabled, buffer targets, the
//! bound objects, the active unit) and predicts each call's outcome from the tier's limits and
//! the specification's rules, in the order the gate cites them when a call breaks several.

use glow::HasContext;
use portloss::context::{GlContext, Headless};
use portloss::profile::{Extension, ProfileKind, Tier};
use portloss::webgl1::gate::{Gate, ShaderFile, HALF_FLOAT_OES, UNSIGNED_INT_24_8_WEBGL};
use proptest::prelude::*;
use proptest::test_runner::{Config, TestRunner};
use std::collections::HashSet;

/// Bytes in the element buffer (zeros: every index reads vertex 0).
const INDEX_BYTES: usize = 12;
/// Bytes in the array buffer: more than any pointer below reads (offset ≤ 64, stride ≤ 255, at
/// most 4 vertices or instances of 16 bytes).
const VERTEX_BYTES: usize = 2048;

/// How much data a texImage2D call carries.
#[derive(Debug, Clone, Copy)]
enum Data {
    None,
    Exact,
    OneShort,
}

/// One WebGL call with its arguments.
#[derive(Debug, Clone)]
enum Op {
    GetExtension(Extension),
    Viewport(i32, i32),
    /// `bindBuffer(target, buffer)`: 0 the array buffer, 1 the element buffer, 2 null.
    BindBuffer(u32, u8),
    VertexAttribPointer {
        index: u32,
        size: i32,
        ty: u32,
        stride: i32,
        offset: i32,
    },
    EnableVertexAttribArray(u32),
    VertexAttribDivisor(u32),
    ActiveTexture(u32),
    BindTexture(u32, bool),
    TexImage {
        level: i32,
        internal: u32,
        format: u32,
        ty: u32,
        w: u32,
        h: u32,
        data: Data,
    },
    RenderbufferStorage(u32, u32, u32),
    FramebufferTexture(u32, bool),
    DrawBuffers(Vec<u32>),
    DrawElements {
        mode: u32,
        ty: u32,
        count: i32,
        offset: i32,
    },
    DrawArraysInstanced(u32, i32),
}

const COLOUR_FORMATS: [u32; 5] = [
    glow::RGBA,
    glow::RGB,
    glow::ALPHA,
    glow::LUMINANCE,
    glow::LUMINANCE_ALPHA,
];
const DRAW_MODES: [u32; 7] = [
    glow::POINTS,
    glow::LINE_STRIP,
    glow::LINE_LOOP,
    glow::LINES,
    glow::TRIANGLE_STRIP,
    glow::TRIANGLE_FAN,
    glow::TRIANGLES,
];

/// What the tier and the calls so far allow, as WebGL 1 states it.
struct Model {
    tier: Tier,
    enabled: HashSet<Extension>,
    array_bound: bool,
    element_bound: bool,
    active_unit: u32,
    units_with_texture: HashSet<u32>,
}

type Outcome = Result<(), &'static str>;

impl Model {
    /// An extension's feature: allowed once enabled, else which of the two refusals.
    fn needs(&self, ext: Extension) -> Outcome {
        if self.enabled.contains(&ext) {
            Ok(())
        } else if self.tier.has(ext) {
            Err("extension-not-enabled")
        } else {
            Err("extension-not-granted")
        }
    }

    fn attrib_index(&self, index: u32) -> Outcome {
        if index >= self.tier.max_vertex_attribs {
            return Err("max-vertex-attribs");
        }
        Ok(())
    }

    fn mode(mode: u32) -> Outcome {
        if DRAW_MODES.contains(&mode) {
            Ok(())
        } else {
            Err("primitive-modes")
        }
    }

    /// The extension a format/type pair needs, or the rule it breaks.
    fn tex_format_type(format: u32, ty: u32) -> Result<Option<Extension>, &'static str> {
        let colour = COLOUR_FORMATS.contains(&format);
        match (format, ty) {
            (_, glow::UNSIGNED_BYTE) if colour => Ok(None),
            (glow::RGBA, glow::UNSIGNED_SHORT_4_4_4_4 | glow::UNSIGNED_SHORT_5_5_5_1) => Ok(None),
            (glow::RGB, glow::UNSIGNED_SHORT_5_6_5) => Ok(None),
            (_, glow::FLOAT) if colour => Ok(Some(Extension::OES_texture_float)),
            (_, HALF_FLOAT_OES) if colour => Ok(Some(Extension::OES_texture_half_float)),
            (glow::DEPTH_COMPONENT, glow::UNSIGNED_SHORT | glow::UNSIGNED_INT)
            | (glow::DEPTH_STENCIL, UNSIGNED_INT_24_8_WEBGL) => {
                Ok(Some(Extension::WEBGL_depth_texture))
            }
            (_, glow::HALF_FLOAT) => Err("half-float-oes-enum"),
            _ => Err("tex-format-type"),
        }
    }

    /// The bytes an upload of `w`×`h` needs at WebGL's default UNPACK_ALIGNMENT of 4.
    fn upload_bytes(format: u32, ty: u32, w: u32, h: u32) -> usize {
        let channels = match format {
            glow::LUMINANCE_ALPHA => 2,
            glow::RGB => 3,
            glow::RGBA => 4,
            _ => 1,
        };
        let texel = match ty {
            glow::UNSIGNED_BYTE => channels,
            glow::FLOAT => 4 * channels,
            HALF_FLOAT_OES => 2 * channels,
            _ => 2, // the packed 16-bit types
        };
        let row = (w as usize * texel).div_ceil(4) * 4;
        if h == 0 {
            0
        } else {
            row * (h as usize - 1) + w as usize * texel
        }
    }

    /// The outcome WebGL 1 under this tier gives `op`, and the state it leaves when allowed.
    fn apply(&mut self, op: &Op) -> Outcome {
        match *op {
            Op::GetExtension(ext) => {
                if self.tier.has(ext) {
                    self.enabled.insert(ext);
                }
                Ok(())
            }
            Op::Viewport(w, h) => {
                let max = self.tier.max_texture_size as i32;
                if w < 0 || h < 0 {
                    Err("viewport-negative")
                } else if w > max || h > max {
                    Err("viewport-too-large")
                } else {
                    Ok(())
                }
            }
            Op::BindBuffer(target, which) => {
                if target != glow::ARRAY_BUFFER && target != glow::ELEMENT_ARRAY_BUFFER {
                    return Err("buffer-targets");
                }
                // Each buffer was first bound to its own target when it was filled.
                let first = [glow::ARRAY_BUFFER, glow::ELEMENT_ARRAY_BUFFER].get(which as usize);
                if first.is_some_and(|&f| f != target) {
                    return Err("buffer-target-fixed");
                }
                let bound = first.is_some();
                if target == glow::ARRAY_BUFFER {
                    self.array_bound = bound;
                } else {
                    self.element_bound = bound;
                }
                Ok(())
            }
            Op::VertexAttribPointer {
                index,
                size,
                ty,
                stride,
                offset,
            } => {
                self.attrib_index(index)?;
                if !(1..=4).contains(&size) {
                    return Err("attrib-size");
                }
                let bytes = match ty {
                    glow::BYTE | glow::UNSIGNED_BYTE => 1,
                    glow::SHORT | glow::UNSIGNED_SHORT => 2,
                    glow::FLOAT => 4,
                    _ => return Err("attrib-type"),
                };
                if !self.array_bound {
                    return Err("no-client-arrays");
                }
                if !(0..=255).contains(&stride) {
                    return Err("max-stride");
                }
                if offset < 0 || offset % bytes != 0 || stride % bytes != 0 {
                    return Err("offset-alignment");
                }
                Ok(())
            }
            Op::EnableVertexAttribArray(index) => self.attrib_index(index),
            Op::VertexAttribDivisor(index) => {
                self.needs(Extension::ANGLE_instanced_arrays)?;
                self.attrib_index(index)
            }
            Op::ActiveTexture(unit) => {
                if unit >= self.tier.max_combined_texture_image_units {
                    return Err("texture-unit-range");
                }
                self.active_unit = unit;
                Ok(())
            }
            Op::BindTexture(target, some) => match target {
                glow::TEXTURE_2D => {
                    if some {
                        self.units_with_texture.insert(self.active_unit);
                    } else {
                        self.units_with_texture.remove(&self.active_unit);
                    }
                    Ok(())
                }
                glow::TEXTURE_2D_ARRAY | glow::TEXTURE_3D => Err("no-texture-arrays"),
                _ => Err("gate-texture-2d-only"),
            },
            Op::TexImage {
                level,
                internal,
                format,
                ty,
                w,
                h,
                data,
            } => {
                if internal != format {
                    return Err("unsized-formats");
                }
                // ES 2.0 §3.7.1: level L's image is at most MAX_TEXTURE_SIZE >> L on a side.
                let max = self.tier.max_texture_size >> level;
                if w > max || h > max {
                    return Err("max-texture-size");
                }
                if let Some(ext) = Model::tex_format_type(format, ty)? {
                    self.needs(ext)?;
                }
                let depth = matches!(format, glow::DEPTH_COMPONENT | glow::DEPTH_STENCIL);
                if depth && (level != 0 || !matches!(data, Data::None)) {
                    return Err("depth-texture-upload");
                }
                if level > 0 && !(w.is_power_of_two() && h.is_power_of_two()) {
                    return Err("npot-no-mipmaps");
                }
                if matches!(data, Data::OneShort) && Model::upload_bytes(format, ty, w, h) > 0 {
                    return Err("upload-size");
                }
                if !self.units_with_texture.contains(&self.active_unit) {
                    return Err("no-texture-bound");
                }
                Ok(())
            }
            Op::RenderbufferStorage(format, w, h) => {
                let allowed = [
                    glow::RGBA4,
                    glow::RGB565,
                    glow::RGB5_A1,
                    glow::DEPTH_COMPONENT16,
                    glow::STENCIL_INDEX8,
                    glow::DEPTH_STENCIL,
                ];
                if !allowed.contains(&format) {
                    return Err("renderbuffer-formats");
                }
                let max = self.tier.max_renderbuffer_size;
                if w > max || h > max {
                    return Err("max-renderbuffer-size");
                }
                Ok(())
            }
            Op::FramebufferTexture(attachment, with_texture) => {
                let colour = attachment.wrapping_sub(glow::COLOR_ATTACHMENT0);
                if colour < 16 {
                    if colour > 0 {
                        self.needs(Extension::WEBGL_draw_buffers)?;
                        if colour >= self.tier.max_draw_buffers {
                            return Err("max-color-attachments");
                        }
                    }
                    Ok(())
                } else if matches!(
                    attachment,
                    glow::DEPTH_ATTACHMENT | glow::DEPTH_STENCIL_ATTACHMENT
                ) {
                    if with_texture {
                        self.needs(Extension::WEBGL_depth_texture)?;
                    }
                    Ok(())
                } else {
                    Err("attachment-points")
                }
            }
            Op::DrawBuffers(ref buffers) => {
                self.needs(Extension::WEBGL_draw_buffers)?;
                if buffers.len() as u32 > self.tier.max_draw_buffers {
                    return Err("max-draw-buffers");
                }
                let in_order = buffers
                    .iter()
                    .enumerate()
                    .all(|(i, &b)| b == glow::NONE || b == glow::COLOR_ATTACHMENT0 + i as u32);
                if !in_order {
                    return Err("draw-buffers-order");
                }
                Ok(())
            }
            Op::DrawElements {
                mode,
                ty,
                count,
                offset,
            } => {
                Model::mode(mode)?;
                let bytes = match ty {
                    glow::UNSIGNED_BYTE => 1,
                    glow::UNSIGNED_SHORT => 2,
                    glow::UNSIGNED_INT => {
                        self.needs(Extension::OES_element_index_uint)?;
                        4
                    }
                    _ => return Err("index-types"),
                };
                if !self.element_bound {
                    return Err("no-client-arrays");
                }
                if offset < 0 || offset % bytes != 0 {
                    return Err("offset-alignment");
                }
                if offset as usize + count.max(0) as usize * bytes as usize > INDEX_BYTES {
                    return Err("index-buffer-bounds");
                }
                Ok(())
            }
            Op::DrawArraysInstanced(mode, _) => {
                self.needs(Extension::ANGLE_instanced_arrays)?;
                Model::mode(mode)
            }
        }
    }
}

/// A value at, just below and just above a limit, and a few ordinary ones.
fn around(limit: u32) -> impl Strategy<Value = u32> {
    prop::sample::select(vec![0, 1, 3, limit - 1, limit, limit + 1, 2 * limit])
}

/// A size with one side around `limit` and the other small (so an allowed one stays cheap).
fn size_around(limit: u32) -> impl Strategy<Value = (u32, u32)> {
    (around(limit), 1u32..=3, any::<bool>()).prop_map(|(big, small, swap)| {
        if swap {
            (small, big)
        } else {
            (big, small)
        }
    })
}

fn ext() -> impl Strategy<Value = Extension> {
    prop::sample::select(Extension::ALL.to_vec())
}

fn one_of(values: &[u32]) -> impl Strategy<Value = u32> {
    prop::sample::select(values.to_vec())
}

/// A random call, its limits taken around `tier`'s.
fn op(tier: &Tier) -> impl Strategy<Value = Op> {
    let max_tex = tier.max_texture_size;
    let attribs = tier.max_vertex_attribs;
    let colour_attachments: Vec<u32> = (0..=tier.max_draw_buffers + 1)
        .map(|i| glow::COLOR_ATTACHMENT0 + i)
        .collect();
    let modes: Vec<u32> = DRAW_MODES
        .iter()
        .copied()
        .chain([glow::PATCHES, glow::LINES_ADJACENCY, glow::QUADS])
        .collect();
    let tex_types = [
        glow::UNSIGNED_BYTE,
        glow::UNSIGNED_SHORT_4_4_4_4,
        glow::UNSIGNED_SHORT_5_5_5_1,
        glow::UNSIGNED_SHORT_5_6_5,
        glow::FLOAT,
        HALF_FLOAT_OES,
        glow::HALF_FLOAT,
        glow::UNSIGNED_SHORT,
        glow::UNSIGNED_INT,
        UNSIGNED_INT_24_8_WEBGL,
        glow::INT,
    ];
    let tex_formats = [
        glow::RGBA,
        glow::RGB,
        glow::ALPHA,
        glow::LUMINANCE,
        glow::LUMINANCE_ALPHA,
        glow::DEPTH_COMPONENT,
        glow::DEPTH_STENCIL,
        glow::RED,
    ];
    let tex_image = (
        prop::sample::select(vec![0, 0, 0, 1]),
        one_of(&tex_formats),
        prop_oneof![4 => Just(None), 1 => one_of(&[glow::RGBA32F, glow::R32F, glow::RGBA8]).prop_map(Some)],
        one_of(&tex_types),
        size_around(max_tex),
        prop::sample::select(vec![Data::None, Data::None, Data::Exact, Data::OneShort]),
    )
        .prop_map(|(level, format, sized, ty, (w, h), data)| Op::TexImage {
            level,
            internal: sized.unwrap_or(format),
            format,
            ty,
            w,
            h,
            data,
        });
    let draw_buffers = prop::collection::vec(
        (0..3u32).prop_map(|k| match k {
            0 => glow::NONE,
            1 => glow::COLOR_ATTACHMENT0, // rewritten below to the entry's own attachment
            _ => glow::COLOR_ATTACHMENT0 + 1,
        }),
        0..=tier.max_draw_buffers as usize + 1,
    )
    .prop_map(|v| {
        let list = v
            .iter()
            .enumerate()
            .map(|(i, &b)| match b {
                glow::NONE => glow::NONE,
                glow::COLOR_ATTACHMENT0 => glow::COLOR_ATTACHMENT0 + i as u32,
                _ => glow::COLOR_ATTACHMENT0 + i as u32 + 1,
            })
            .collect();
        Op::DrawBuffers(list)
    });
    prop_oneof![
        3 => ext().prop_map(Op::GetExtension),
        1 => (prop::sample::select(vec![-1, 0, 64]), around(max_tex))
            .prop_map(|(a, b)| Op::Viewport(a, b as i32)),
        2 => (one_of(&[glow::ARRAY_BUFFER, glow::ELEMENT_ARRAY_BUFFER, glow::UNIFORM_BUFFER]), 0u8..3)
            .prop_map(|(t, w)| Op::BindBuffer(t, w)),
        2 => (
            around(attribs),
            0i32..=5,
            one_of(&[glow::FLOAT, glow::UNSIGNED_BYTE, glow::SHORT, glow::FIXED, glow::INT]),
            prop::sample::select(vec![0, 2, 3, 12, 16, 255, 256, -4]),
            prop::sample::select(vec![0, 1, 2, 4, 64, -4]),
        )
            .prop_map(|(index, size, ty, stride, offset)| Op::VertexAttribPointer {
                index,
                size,
                ty,
                stride,
                offset,
            }),
        1 => around(attribs).prop_map(Op::EnableVertexAttribArray),
        1 => around(attribs).prop_map(Op::VertexAttribDivisor),
        1 => around(tier.max_combined_texture_image_units).prop_map(Op::ActiveTexture),
        1 => (
            one_of(&[glow::TEXTURE_2D, glow::TEXTURE_2D, glow::TEXTURE_2D_ARRAY, glow::TEXTURE_3D, glow::TEXTURE_CUBE_MAP]),
            prop::bool::weighted(0.8),
        )
            .prop_map(|(t, some)| Op::BindTexture(t, some)),
        5 => tex_image,
        2 => (
            one_of(&[
                glow::RGBA4, glow::RGB565, glow::RGB5_A1, glow::DEPTH_COMPONENT16,
                glow::STENCIL_INDEX8, glow::DEPTH_STENCIL, glow::RGBA8,
                glow::DEPTH_COMPONENT24, glow::RGBA32F,
            ]),
            size_around(tier.max_renderbuffer_size),
        )
            .prop_map(|(f, (w, h))| Op::RenderbufferStorage(f, w, h)),
        2 => (
            prop::sample::select(
                colour_attachments
                    .into_iter()
                    .chain([glow::DEPTH_ATTACHMENT, glow::DEPTH_STENCIL_ATTACHMENT, glow::STENCIL_ATTACHMENT, 0x1234])
                    .collect::<Vec<_>>(),
            ),
            any::<bool>(),
        )
            .prop_map(|(a, t)| Op::FramebufferTexture(a, t)),
        1 => draw_buffers,
        3 => (
            prop::sample::select(modes.clone()),
            one_of(&[glow::UNSIGNED_BYTE, glow::UNSIGNED_SHORT, glow::UNSIGNED_INT, glow::FLOAT, glow::BYTE]),
            prop::sample::select(vec![0, 3, 6, 7, 13]),
            prop::sample::select(vec![0, 1, 2, 4, 8, -4]),
        )
            .prop_map(|(mode, ty, count, offset)| Op::DrawElements { mode, ty, count, offset }),
        1 => (prop::sample::select(modes), 1i32..=4).prop_map(|(m, n)| Op::DrawArraysInstanced(m, n)),
    ]
}

/// A built-in tier, with its own extensions or a random subset of all of them, and sometimes a
/// smaller MAX_TEXTURE_SIZE (every limit stays within what the driver underneath supports).
fn tier() -> impl Strategy<Value = Tier> {
    (
        prop::sample::select(vec![Tier::min(), Tier::mobile(), Tier::desktop()]),
        prop::option::of(prop::sample::subsequence(Extension::ALL.to_vec(), 0..=14)),
        prop::option::of(one_of(&[64, 2048])),
    )
        .prop_map(|(mut tier, extensions, texture_size)| {
            if let Some(e) = extensions {
                tier.extensions = e;
            }
            if let Some(s) = texture_size {
                tier.max_texture_size = s;
            }
            tier
        })
}

const VS: &str = "attribute vec4 aPos;\nvoid main() { gl_Position = aPos; }\n";
const FS: &str = "precision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n";

/// Run `ops` through a fresh gate under `tier` (objects made and deleted on `ctx`), checking
/// each outcome against the model. Returns the calls allowed and refused.
fn run_sequence(ctx: &GlContext, tier: &Tier, ops: &[Op]) -> Result<(u32, u32), TestCaseError> {
    let mut g = Gate::new(ctx.gl.clone(), tier.clone());
    let gl = &ctx.gl;
    // The objects every call works on. The array buffer backs every attribute, so that an
    // enabled array never reads client memory.
    let array = g.create_buffer().unwrap();
    g.bind_buffer(glow::ARRAY_BUFFER, Some(array)).unwrap();
    g.buffer_data(glow::ARRAY_BUFFER, &[0; VERTEX_BYTES], glow::STATIC_DRAW)
        .unwrap();
    for i in 0..tier.max_vertex_attribs {
        g.vertex_attrib_pointer(i, 4, glow::FLOAT, false, 0, 0)
            .unwrap();
    }
    let element = g.create_buffer().unwrap();
    g.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(element))
        .unwrap();
    g.buffer_data(
        glow::ELEMENT_ARRAY_BUFFER,
        &[0; INDEX_BYTES],
        glow::STATIC_DRAW,
    )
    .unwrap();
    // Draws go to a complete 64×64 RGBA framebuffer; attachments are made on another one.
    let target = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(target)).unwrap();
    g.tex_image_2d(
        glow::TEXTURE_2D,
        0,
        glow::RGBA,
        64,
        64,
        glow::RGBA,
        glow::UNSIGNED_BYTE,
        None,
    )
    .unwrap();
    let draw_fb = g.create_framebuffer().unwrap();
    g.bind_framebuffer(Some(draw_fb));
    g.framebuffer_texture_2d(glow::COLOR_ATTACHMENT0, Some(target))
        .unwrap();
    let attach_fb = g.create_framebuffer().unwrap();
    let texture = g.create_texture().unwrap();
    g.bind_texture(glow::TEXTURE_2D, Some(texture)).unwrap();
    let rb = g.create_renderbuffer().unwrap();
    g.bind_renderbuffer(Some(rb));
    let program = g
        .create_program(
            ShaderFile {
                label: "sequence.vert",
                source: VS,
            },
            ShaderFile {
                label: "sequence.frag",
                source: FS,
            },
            &["aPos"],
        )
        .unwrap();
    g.use_program(Some(program));
    unsafe { while gl.get_error() != glow::NO_ERROR {} }

    let mut model = Model {
        tier: tier.clone(),
        enabled: HashSet::new(),
        array_bound: true,
        element_bound: true,
        active_unit: 0,
        units_with_texture: HashSet::from([0]),
    };
    let (mut allowed, mut refused) = (0, 0);
    for (i, op) in ops.iter().enumerate() {
        let expected = model.apply(op);
        let got = match op {
            Op::GetExtension(ext) => {
                prop_assert_eq!(g.get_extension(*ext), tier.has(*ext), "{:?}", op);
                Ok(())
            }
            Op::Viewport(w, h) => g.viewport(0, 0, *w, *h),
            Op::BindBuffer(target, which) => {
                let buffer = [Some(array), Some(element), None][*which as usize];
                g.bind_buffer(*target, buffer)
            }
            Op::VertexAttribPointer {
                index,
                size,
                ty,
                stride,
                offset,
            } => g.vertex_attrib_pointer(*index, *size, *ty, false, *stride, *offset),
            Op::EnableVertexAttribArray(index) => g.enable_vertex_attrib_array(*index),
            Op::VertexAttribDivisor(index) => g.vertex_attrib_divisor_angle(*index, 1),
            Op::ActiveTexture(unit) => g.active_texture(*unit),
            Op::BindTexture(target, some) => g.bind_texture(*target, some.then_some(texture)),
            Op::TexImage {
                level,
                internal,
                format,
                ty,
                w,
                h,
                data,
            } => {
                let need = Model::upload_bytes(*format, *ty, *w, *h);
                let bytes = match data {
                    Data::None => None,
                    Data::Exact => Some(vec![0u8; need]),
                    Data::OneShort => Some(vec![0u8; need.saturating_sub(1)]),
                };
                g.tex_image_2d(
                    glow::TEXTURE_2D,
                    *level,
                    *internal,
                    *w,
                    *h,
                    *format,
                    *ty,
                    bytes.as_deref(),
                )
            }
            Op::RenderbufferStorage(format, w, h) => g.renderbuffer_storage(*format, *w, *h),
            Op::FramebufferTexture(attachment, with_texture) => {
                g.bind_framebuffer(Some(attach_fb));
                let r = g.framebuffer_texture_2d(*attachment, with_texture.then_some(texture));
                g.bind_framebuffer(Some(draw_fb));
                r
            }
            Op::DrawBuffers(list) => g.draw_buffers_webgl(list),
            Op::DrawElements {
                mode,
                ty,
                count,
                offset,
            } => g.draw_elements(*mode, *count, *ty, *offset),
            Op::DrawArraysInstanced(mode, n) => g.draw_arrays_instanced_angle(*mode, 0, 3, *n),
        };
        let got_rule = got.as_ref().map_err(|e| e.rule.id).copied();
        prop_assert_eq!(
            got_rule,
            expected,
            "call {} {:?} under tier {} (extensions {:?}, enabled {:?}): {:?}",
            i,
            op,
            tier.name,
            tier.extensions,
            model.enabled,
            got
        );
        // What the gate lets through, the driver accepts.
        let error = unsafe { gl.get_error() };
        prop_assert!(
            got.is_err() || error == glow::NO_ERROR,
            "call {} {:?} passed the gate but the driver raised 0x{:04X}",
            i,
            op,
            error
        );
        if got.is_ok() {
            allowed += 1;
        } else {
            refused += 1;
        }
    }
    g.delete_program(program);
    g.delete_renderbuffer(rb);
    g.delete_framebuffer(attach_fb);
    g.delete_framebuffer(draw_fb);
    g.delete_texture(texture);
    g.delete_texture(target);
    g.delete_buffer(element);
    g.delete_buffer(array);
    Ok((allowed, refused))
}

/// Cases (each a random tier and 1 to 40 calls) in the normal run: 2048 ran in 1.0 to 1.4 s on
/// llvmpipe (a busy 2-core machine), about 12 700 calls allowed and 28 000 refused. A longer run
/// sets `PORTLOSS_GATE_CASES`.
const CASES: u32 = 2048;

fn cases() -> u32 {
    match std::env::var("PORTLOSS_GATE_CASES") {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("PORTLOSS_GATE_CASES={v}: not a whole number of cases")),
        Err(_) => CASES,
    }
}

#[test]
fn the_gate_refuses_exactly_what_the_tier_forbids_on_random_call_sequences() {
    let headless = Headless::open().expect("EGL device display");
    let ctx = headless.create(ProfileKind::Webgl1).expect("GLES context");
    ctx.make_current().unwrap();
    let case = tier().prop_flat_map(|t| {
        let ops = prop::collection::vec(op(&t), 1..40);
        (Just(t), ops)
    });
    let cases = cases();
    let mut runner = TestRunner::new(Config {
        cases,
        ..Config::default()
    });
    let totals = std::cell::Cell::new((0u32, 0u32));
    let start = std::time::Instant::now();
    runner
        .run(&case, |(tier, ops)| {
            let (a, r) = run_sequence(&ctx, &tier, &ops)?;
            let (ta, tr) = totals.get();
            totals.set((ta + a, tr + r));
            Ok(())
        })
        .unwrap();
    let (allowed, refused) = totals.get();
    println!(
        "{cases} sequences: {allowed} calls allowed, {refused} refused, {:.1} s",
        start.elapsed().as_secs_f64()
    );
    // Both outcomes are exercised in earnest.
    assert!(
        allowed > 1000 && refused > 1000,
        "{allowed} allowed, {refused} refused"
    );
}
