//! The rules of the fixed-function state calls: viewport, clear, enable/disable. (depthFunc,
//! depthMask, cullFace, blendFunc, clearColor take any value the gate's callers pass and have no
//! rule yet.)

use super::enums::enum_name;
use super::framebuffers;
use super::state::GateState;
use super::GateResult;
use crate::webgl1::rules;

/// `viewport(x, y, w, h)`.
pub fn viewport(s: &GateState, x: i32, y: i32, w: i32, h: i32) -> GateResult<()> {
    let call = || format!("viewport({x}, {y}, {w}, {h})");
    if w < 0 || h < 0 {
        return s.err(
            call(),
            &rules::VIEWPORT_NEGATIVE,
            "negative width or height",
        );
    }
    // The driver clamps to MAX_VIEWPORT_DIMS; WebGL pages see the tier's value, which for these
    // tiers equals MAX_TEXTURE_SIZE. Larger viewports would render differently, so refuse.
    let max = s.tier.max_texture_size as i32;
    if w > max || h > max {
        return s.err(
            call(),
            &rules::VIEWPORT_TOO_LARGE,
            format!("exceeds MAX_VIEWPORT_DIMS {max}"),
        );
    }
    Ok(())
}

/// `clear(mask)` into the bound framebuffer, which must be complete.
pub fn clear(s: &GateState, mask: u32, driver_status: impl FnOnce() -> u32) -> GateResult<()> {
    let allowed = glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT | glow::STENCIL_BUFFER_BIT;
    if mask & !allowed != 0 {
        return s.err(
            format!("clear(0x{mask:X})"),
            &rules::CLEAR_MASK,
            format!("unknown bits 0x{:X} in the mask", mask & !allowed),
        );
    }
    framebuffers::complete(s, "clear", driver_status)
}

/// `enable(cap)` or `disable(cap)` (`call` says which).
pub fn capability(s: &GateState, call: &str, cap: u32) -> GateResult<()> {
    match cap {
        glow::BLEND
        | glow::CULL_FACE
        | glow::DEPTH_TEST
        | glow::DITHER
        | glow::POLYGON_OFFSET_FILL
        | glow::SAMPLE_ALPHA_TO_COVERAGE
        | glow::SAMPLE_COVERAGE
        | glow::SCISSOR_TEST
        | glow::STENCIL_TEST => Ok(()),
        other => s.err(
            format!("{call}({})", enum_name(other)),
            &rules::ENABLE_CAP,
            format!("{} is not a WebGL 1 capability", enum_name(other)),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::super::state::fixtures::*;
    use super::*;

    #[test]
    fn a_negative_viewport_is_refused() {
        let s = min();
        assert_eq!(viewport(&s, -5, -5, 0, 0), Ok(()));
        let e = refused(viewport(&s, 0, 0, -1, 4));
        assert_eq!(e.rule.id, "viewport-negative");
        assert_eq!(e.call, "viewport(0, 0, -1, 4)");
    }

    #[test]
    fn a_viewport_beyond_max_viewport_dims_is_refused_not_clamped() {
        let s = min();
        let max = s.tier.max_texture_size as i32;
        assert_eq!(viewport(&s, 0, 0, max, max), Ok(()));
        let e = refused(viewport(&s, 0, 0, max, max + 1));
        assert_eq!(e.rule.id, "viewport-too-large");
        assert_eq!(e.detail, format!("exceeds MAX_VIEWPORT_DIMS {max}"));
    }

    #[test]
    fn clear_takes_the_three_buffer_bits_only() {
        let s = min();
        let all = glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT | glow::STENCIL_BUFFER_BIT;
        assert_eq!(
            clear(&s, all, || unreachable!("default framebuffer")),
            Ok(())
        );
        let e = refused(clear(&s, glow::COLOR_BUFFER_BIT | 0x2, || unreachable!()));
        assert_eq!(e.rule.id, "clear-mask");
        assert_eq!(e.detail, "unknown bits 0x2 in the mask");
    }

    #[test]
    fn clear_into_an_incomplete_framebuffer_is_refused() {
        let mut s = min();
        framebuffer_on(&mut s, framebuffer(1), texture(1));
        let e = refused(clear(&s, glow::COLOR_BUFFER_BIT, || {
            glow::FRAMEBUFFER_COMPLETE
        }));
        assert_eq!(e.rule.id, "framebuffer-complete");
        assert_eq!(e.call, "clear");
    }

    #[test]
    fn only_webgl_1_capabilities_are_enabled() {
        let s = min();
        assert_eq!(capability(&s, "enable", glow::DEPTH_TEST), Ok(()));
        assert_eq!(capability(&s, "disable", glow::STENCIL_TEST), Ok(()));
        let e = refused(capability(
            &s,
            "enable",
            glow::PRIMITIVE_RESTART_FIXED_INDEX,
        ));
        assert_eq!(e.rule.id, "enable-cap");
        assert_eq!(
            rule_of(capability(&s, "disable", glow::RASTERIZER_DISCARD)),
            "enable-cap"
        );
    }
}
