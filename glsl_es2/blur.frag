#version 100
// Cross-bilateral blur, one direction, the math of glsl_gl4/blur.frag under WebGL 1: constant
// loop bound BLUR_RADIUS, texture2D at texel centres (NEAREST).
// Defines: BLUR_RADIUS, PACKED_DEPTH.
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef BLUR_RADIUS
#define BLUR_RADIUS 4
#endif
#ifndef PACKED_DEPTH
#define PACKED_DEPTH 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uAo;
uniform sampler2D uDepth;
uniform vec4 uSize;
uniform vec2 uDirection;    // (1, 0) or (0, 1)
uniform vec2 uBlur;         // (sharpness, far)

float unpackDepth(vec4 c) {
    return dot(c, vec4(1.0, 1.0 / 255.0, 1.0 / 65025.0, 1.0 / 16581375.0));
}

float depthAt(vec2 pix) {
    vec4 t = texture2D(uDepth, (pix + 0.5) * uSize.zw);
#if PACKED_DEPTH
    return unpackDepth(t) * uBlur.y;
#else
    return t.x;
#endif
}

bool inside(vec2 p) {
    return p.x >= 0.0 && p.y >= 0.0 && p.x < uSize.x && p.y < uSize.y;
}

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float c = texture2D(uAo, (pix + 0.5) * uSize.zw).x;
    float dc = depthAt(pix);
#if BLUR_RADIUS > 0
    if (dc > 0.0) {
        const float sigma = float(BLUR_RADIUS) * 0.5;
        const float falloff = 1.0 / (2.0 * sigma * sigma);
        float total = c;
        float wsum = 1.0;
        for (int i = 1; i <= BLUR_RADIUS; i++) {
            float r = float(i);
            for (int s = 0; s < 2; s++) {
                vec2 sp = pix + uDirection * (s == 0 ? r : -r);
                if (!inside(sp)) continue;
                float sd = depthAt(sp);
                if (sd <= 0.0) continue;
                float dd = (sd - dc) * uBlur.x;
                float w = exp2(-r * r * falloff - dd * dd);
                total += texture2D(uAo, (sp + 0.5) * uSize.zw).x * w;
                wsum += w;
            }
        }
        c = total / wsum;
    }
#endif
    gl_FragColor = vec4(c, c, c, 1.0);
}
