#version 100
// One triangle covering the viewport: WebGL 1 has no gl_VertexID, so corners come as an attribute.
attribute vec2 aCorner;

void main() {
    gl_Position = vec4(aCorner, 0.0, 1.0);
}
