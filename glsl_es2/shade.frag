#version 100
// Plain shading from the G-buffer: a headlight-style directional light in view space.
// Same constants as glsl_gl4/shade.frag. No texelFetch in WebGL 1: texture2D at the texel
// centre (gl_FragCoord.xy is one) with NEAREST filtering reads the same texel.
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uGBuffer;
uniform vec2 uInvSize;
// 0: float G-buffer (normal, depth); 1: RGBA8 normals (n * 0.5 + 0.5, alpha 1 where covered).
uniform int uPacked;

const vec3 kLightDir = vec3(0.3, 0.5, 0.8);
const vec3 kAlbedo = vec3(0.80, 0.78, 0.74);
const vec3 kBackground = vec3(0.08, 0.09, 0.11);

void main() {
    vec4 g = texture2D(uGBuffer, gl_FragCoord.xy * uInvSize);
    vec3 n = uPacked == 1 ? g.xyz * 2.0 - 1.0 : g.xyz;
    bool covered = uPacked == 1 ? g.w > 0.5 : g.w > 0.0;
    if (!covered) {
        gl_FragColor = vec4(kBackground, 1.0);
        return;
    }
    float diffuse = max(dot(normalize(n), normalize(kLightDir)), 0.0);
    gl_FragColor = vec4(kAlbedo * (0.25 + 0.75 * diffuse), 1.0);
}
