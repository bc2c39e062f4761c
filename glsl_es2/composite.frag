#version 100
// Composite: the shade pass's lighting (same constants as shade.frag) times the blurred AO.
// Defines: PACKED_NORMALS (RGBA8 G-buffer: n * 0.5 + 0.5, alpha 1 where covered).
// Defaults when compiled without the pass's #defines (e.g. `portloss check`): the
// tier-min variant and the AoParams defaults.
#ifndef PACKED_NORMALS
#define PACKED_NORMALS 1
#endif
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uGBuffer;
uniform sampler2D uAo;
uniform vec2 uInvSize;

const vec3 kLightDir = vec3(0.3, 0.5, 0.8);
const vec3 kAlbedo = vec3(0.80, 0.78, 0.74);
const vec3 kBackground = vec3(0.08, 0.09, 0.11);

void main() {
    vec2 uv = gl_FragCoord.xy * uInvSize;
    vec4 g = texture2D(uGBuffer, uv);
#if PACKED_NORMALS
    vec3 n = g.xyz * 2.0 - 1.0;
    bool covered = g.w > 0.5;
#else
    vec3 n = g.xyz;
    bool covered = g.w > 0.0;
#endif
    if (!covered) {
        gl_FragColor = vec4(kBackground, 1.0);
        return;
    }
    float ao = texture2D(uAo, uv).x;
    float diffuse = max(dot(normalize(n), normalize(kLightDir)), 0.0);
    gl_FragColor = vec4(kAlbedo * (0.25 + 0.75 * diffuse) * ao, 1.0);
}
