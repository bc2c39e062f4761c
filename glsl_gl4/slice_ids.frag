#version 450 core
// Test source for the HBAO+ interleave check: each pixel holds its own slice id
// 4 (y mod 4) + (x mod 4), in the linear-depth format (R32F).
out vec4 oId;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    oId = vec4(float((p.y & 3) * 4 + (p.x & 3)));
}
