#version 100
// Agreement check of pn_lattice.vert (built with PN_CAPTURE): one float the vertex shader
// evaluated at a lattice point (uCapture 0-2: position x, y, z; 3-5: normal x, y, z) written as
// its four IEEE-754 bytes into an RGBA8 texel (r = lowest mantissa byte, a = sign and high
// exponent bits), so the CPU gets the exact f32 back.
//
// Why bytes and not a float target: gl_FragColor is mediump in GLSL ES 1.00, and this machine's
// Mesa does lower some writes to it to fp16 (measured: a float target then holds 11-bit
// mantissas). Bytes survive any output precision of at least 9 bits. The packing itself needs
// highp fragments (the varyings must arrive as f32); src/passes/tess_vs.rs refuses without.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform int uCapture;
varying vec3 vViewPos;
varying vec3 vViewNormal;

// 2^k, written as integers (ANGLE prints constants in decimal; tiny ones would lose digits).
const float P64 = 18446744073709551616.0;
const float P32 = 4294967296.0;
const float P16 = 65536.0;

// x's IEEE-754 single-precision bytes / 255, least significant first. Zero, denormals (flushed
// on GPUs anyway) and -0 give +0; magnitudes above the f32 range give +-infinity.
vec4 floatBytes(float x) {
    float s = x < 0.0 ? 128.0 : 0.0;
    float a = abs(x);
    if (!(a * P64 * P64 >= 2.0)) return vec4(0.0); // below 2^-127: zero (or NaN)
    if (a > 3.4028235e38) return vec4(0.0, 0.0, 128.0, s + 127.0) / 255.0;
    // Exponent: scale a into [1, 2) by exact powers of two.
    float e = 127.0;
    if (a >= P64) { a = a / P64; e += 64.0; }
    if (a >= P32) { a = a / P32; e += 32.0; }
    if (a >= P16) { a = a / P16; e += 16.0; }
    if (a >= 256.0) { a = a / 256.0; e += 8.0; }
    if (a >= 16.0) { a = a / 16.0; e += 4.0; }
    if (a >= 4.0) { a = a / 4.0; e += 2.0; }
    if (a >= 2.0) { a = a / 2.0; e += 1.0; }
    if (a * P64 < 2.0) { a = a * P64; e -= 64.0; }
    if (a * P32 < 2.0) { a = a * P32; e -= 32.0; }
    if (a * P16 < 2.0) { a = a * P16; e -= 16.0; }
    if (a * 256.0 < 2.0) { a = a * 256.0; e -= 8.0; }
    if (a * 16.0 < 2.0) { a = a * 16.0; e -= 4.0; }
    if (a * 4.0 < 2.0) { a = a * 4.0; e -= 2.0; }
    if (a * 2.0 < 2.0) { a = a * 2.0; e -= 1.0; }
    // 23 mantissa bits as an integer (exact: a - 1 has at most 23 bits after the point).
    float m = (a - 1.0) * 8388608.0;
    float b2 = floor(m / P16);
    float r = m - b2 * P16;
    float b1 = floor(r / 256.0);
    float b0 = r - b1 * 256.0;
    float eHigh = floor(e / 2.0);
    float eLow = e - eHigh * 2.0;
    return vec4(b0, b1, b2 + eLow * 128.0, s + eHigh) / 255.0;
}

void main() {
    float x;
    if (uCapture == 0) {
        x = vViewPos.x;
    } else if (uCapture == 1) {
        x = vViewPos.y;
    } else if (uCapture == 2) {
        x = vViewPos.z;
    } else if (uCapture == 3) {
        x = vViewNormal.x;
    } else if (uCapture == 4) {
        x = vViewNormal.y;
    } else {
        x = vViewNormal.z;
    }
    gl_FragColor = floatBytes(x);
}
