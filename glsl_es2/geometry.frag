#version 100
// Geometry pass. uOutput picks the G-buffer layout the tier allows:
//   0: float target, texel = (view-space unit normal, linear view depth); depth 0 = background
//   1: RGBA8 target, texel = (normal * 0.5 + 0.5, 1); alpha 0 = background
//   2: RGBA8 target, linear depth / uFar packed into 4 bytes (precision: see packDepth)
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform int uOutput;
uniform float uFar;
varying vec3 vViewPos;
varying vec3 vViewNormal;

vec3 safeNormalize(vec3 v) {
    float len2 = dot(v, v);
    return len2 > 0.0 ? v * inversesqrt(len2) : vec3(0.0, 0.0, 1.0);
}

// d in [0, 1) into 8-bit channels, most significant first. With highp this keeps about 24 bits;
// where mediump is fp16 (phones) only about 11 survive the arithmetic.
vec4 packDepth(float d) {
    vec4 enc = fract(d * vec4(1.0, 255.0, 65025.0, 16581375.0));
    enc -= enc.yzww * vec4(1.0 / 255.0, 1.0 / 255.0, 1.0 / 255.0, 0.0);
    return enc;
}

void main() {
    vec3 n = safeNormalize(vViewNormal);
    float depth = -vViewPos.z;
    if (uOutput == 0) {
        gl_FragColor = vec4(n, depth);
    } else if (uOutput == 1) {
        gl_FragColor = vec4(n * 0.5 + 0.5, 1.0);
    } else {
        gl_FragColor = packDepth(clamp(depth / uFar, 0.0, 0.99999994));
    }
}
