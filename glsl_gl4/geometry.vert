#version 450 core
// Geometry pass: view-space position and normal for the G-buffer.
in vec3 aPosition;
in vec3 aNormal;
uniform mat4 uModelView;
uniform mat4 uProjection;
uniform mat3 uNormalMatrix;
out vec3 vViewPos;
out vec3 vViewNormal;

void main() {
    vec4 viewPos = uModelView * vec4(aPosition, 1.0);
    vViewPos = viewPos.xyz;
    vViewNormal = uNormalMatrix * aNormal;
    gl_Position = uProjection * viewPos;
}
