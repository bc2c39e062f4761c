#version 100
// Geometry pass: view-space position and normal for the G-buffer.
attribute vec3 aPosition;
attribute vec3 aNormal;
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;
varying vec3 vViewPos;
varying vec3 vViewNormal;

void main() {
    vec4 viewPos = uModelView * vec4(aPosition, 1.0);
    vViewPos = viewPos.xyz;
    vViewNormal = uNormalMatrix * aNormal;
    gl_Position = uProjection * viewPos;
}
