#version 100
// Test source for the HBAO+ interleave check: each pixel holds its own slice id
// 4 (y mod 4) + (x mod 4) in .x: as a float (PACKED_DEPTH 0) or as id / 255 (RGBA8).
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

void main() {
    vec2 off = mod(floor(gl_FragCoord.xy), 4.0);
    float k = off.y * 4.0 + off.x;
#if PACKED_DEPTH
    gl_FragColor = vec4(k / 255.0, 0.0, 0.0, 1.0);
#else
    gl_FragColor = vec4(k, 0.0, 0.0, 1.0);
#endif
}
