#version 100
// Agreement check of pn_lattice.vert (built with PN_CAPTURE): the world position (uCapture 0)
// or normal (uCapture 1) each lattice point evaluated, into one texel of a float target. Needs
// highp fragments and float colour targets (tier desktop); src/passes/tess_vs.rs refuses
// otherwise.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform int uCapture;
varying vec3 vViewPos;
varying vec3 vViewNormal;

void main() {
    if (uCapture == 0) {
        gl_FragColor = vec4(vViewPos, 1.0);
    } else {
        gl_FragColor = vec4(vViewNormal, 1.0);
    }
}
