#version 450 core
// Cross-bilateral blur, one direction (run twice: x, then y). Weights
// exp2(-r² / (2 σ²) - ((d - d0) · sharpness)²), σ = BLUR_RADIUS / 2 (nvpro-samples gl_ssao);
// background and off-image taps are skipped. Same math as glsl_es2/blur.frag.
// Defines: BLUR_RADIUS.
// Defaults when compiled without the pass's #defines: the AoParams defaults.
#ifndef BLUR_RADIUS
#define BLUR_RADIUS 4
#endif
uniform sampler2D uAo;
uniform sampler2D uDepth;   // R32F linear depth
uniform vec4 uSize;
uniform vec2 uDirection;    // (1, 0) or (0, 1)
uniform vec2 uBlur;         // (sharpness, far)
out vec4 oAo;

bool inside(vec2 p) {
    return p.x >= 0.0 && p.y >= 0.0 && p.x < uSize.x && p.y < uSize.y;
}

void main() {
    vec2 pix = floor(gl_FragCoord.xy);
    float c = texelFetch(uAo, ivec2(pix), 0).x;
    float dc = texelFetch(uDepth, ivec2(pix), 0).x;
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
                float sd = texelFetch(uDepth, ivec2(sp), 0).x;
                if (sd <= 0.0) continue;
                float dd = (sd - dc) * uBlur.x;
                float w = exp2(-r * r * falloff - dd * dd);
                total += texelFetch(uAo, ivec2(sp), 0).x * w;
                wsum += w;
            }
        }
        c = total / wsum;
    }
#endif
    oAo = vec4(c);
}
