#version 450 core
// HBAO+ reinterleave: full-resolution pixel p reads layer 4 (p.y mod 4) + (p.x mod 4) of the
// result array at p / 4, with texelFetch.
uniform sampler2DArray uResults;
out vec4 oAo;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    int slice = (p.y & 3) * 4 + (p.x & 3);
    oAo = vec4(texelFetch(uResults, ivec3(p >> 2, slice), 0).x);
}
