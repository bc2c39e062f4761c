#version 450 core
// Plain shading from the G-buffer: a headlight-style directional light in view space.
// Same constants as glsl_es2/shade.frag.
uniform sampler2D uGBuffer;
out vec4 oColor;

const vec3 kLightDir = vec3(0.3, 0.5, 0.8);
const vec3 kAlbedo = vec3(0.80, 0.78, 0.74);
const vec3 kBackground = vec3(0.08, 0.09, 0.11);

void main() {
    vec4 g = texelFetch(uGBuffer, ivec2(gl_FragCoord.xy), 0);
    if (g.w <= 0.0) {
        oColor = vec4(kBackground, 1.0);
        return;
    }
    float diffuse = max(dot(normalize(g.xyz), normalize(kLightDir)), 0.0);
    oColor = vec4(kAlbedo * (0.25 + 0.75 * diffuse), 1.0);
}
