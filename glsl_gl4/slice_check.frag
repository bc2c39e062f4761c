#version 450 core
// HBAO+ interleave check, in place of the per-layer AO: layer k writes k / 255 where its
// deinterleaved texel holds k (the deinterleave put the right pixels there), 1.0 where not.
uniform sampler2DArray uDepthArray;
uniform int uLayer;
out vec4 oId;

void main() {
    float v = texelFetch(uDepthArray, ivec3(ivec2(gl_FragCoord.xy), uLayer), 0).x;
    oId = vec4(v == float(uLayer) ? float(uLayer) / 255.0 : 1.0);
}
