#version 450 core
// Linearize depth (AO): the G-buffer's linear view depth (.w) into an R32F target, texelFetch.
// Depth 0 marks background.
uniform sampler2D uSource;   // the float G-buffer
out vec4 oDepth;

void main() {
    oDepth = vec4(texelFetch(uSource, ivec2(gl_FragCoord.xy), 0).w);
}
