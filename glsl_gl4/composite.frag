#version 450 core
// Composite: the shade pass's lighting (same constants as shade.frag) times the blurred AO.
uniform sampler2D uGBuffer;
uniform sampler2D uAo;
out vec4 oColor;

const vec3 kLightDir = vec3(0.3, 0.5, 0.8);
const vec3 kAlbedo = vec3(0.80, 0.78, 0.74);
const vec3 kBackground = vec3(0.08, 0.09, 0.11);

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 g = texelFetch(uGBuffer, p, 0);
    if (g.w <= 0.0) {
        oColor = vec4(kBackground, 1.0);
        return;
    }
    float ao = texelFetch(uAo, p, 0).x;
    float diffuse = max(dot(normalize(g.xyz), normalize(kLightDir)), 0.0);
    oColor = vec4(kAlbedo * (0.25 + 0.75 * diffuse) * ao, 1.0);
}
