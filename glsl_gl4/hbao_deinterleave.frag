#version 450 core
// HBAO+ deinterleave: quarter-resolution texel q of slice k = full-resolution pixel
// 4q + (k mod 4, k div 4). One draw fills 8 layers of the R32F array (MRT): slices
// uFirstSlice .. uFirstSlice + 7. Pixels past the image edge get depth 0 (background).
uniform sampler2D uDepth;   // R32F linear depth
uniform int uFirstSlice;
layout(location = 0) out float oSlice0;
layout(location = 1) out float oSlice1;
layout(location = 2) out float oSlice2;
layout(location = 3) out float oSlice3;
layout(location = 4) out float oSlice4;
layout(location = 5) out float oSlice5;
layout(location = 6) out float oSlice6;
layout(location = 7) out float oSlice7;

float fetchSlice(ivec2 q, int k) {
    ivec2 size = textureSize(uDepth, 0);
    ivec2 p = q * 4 + ivec2(k & 3, k >> 2);
    return (p.x < size.x && p.y < size.y) ? texelFetch(uDepth, p, 0).x : 0.0;
}

void main() {
    ivec2 q = ivec2(gl_FragCoord.xy);
    oSlice0 = fetchSlice(q, uFirstSlice + 0);
    oSlice1 = fetchSlice(q, uFirstSlice + 1);
    oSlice2 = fetchSlice(q, uFirstSlice + 2);
    oSlice3 = fetchSlice(q, uFirstSlice + 3);
    oSlice4 = fetchSlice(q, uFirstSlice + 4);
    oSlice5 = fetchSlice(q, uFirstSlice + 5);
    oSlice6 = fetchSlice(q, uFirstSlice + 6);
    oSlice7 = fetchSlice(q, uFirstSlice + 7);
}
