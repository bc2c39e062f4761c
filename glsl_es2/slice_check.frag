#version 100
// HBAO+ interleave check, in place of the per-slice AO: slice k writes k / 255 where its
// deinterleaved texel holds k (the deinterleave put the right pixels there), 1.0 where not.
// Defines: PACKED_DEPTH.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uSliceDepth;
uniform vec4 uQuarterSize;
uniform float uLayer;

void main() {
    float v = texture2D(uSliceDepth, (floor(gl_FragCoord.xy) + 0.5) * uQuarterSize.zw).x;
#if PACKED_DEPTH
    v = floor(v * 255.0 + 0.5);
#endif
    float ok = abs(v - uLayer) < 0.25 ? uLayer / 255.0 : 1.0;
    gl_FragColor = vec4(ok, ok, ok, 1.0);
}
