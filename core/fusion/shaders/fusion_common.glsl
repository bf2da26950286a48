// Helpers shared by the fusion shaders (included after core/fusion/layout.h).
vec3 transformPoint(float T[12], vec3 p) {
  return vec3(T[0], T[1], T[2]) * p.x + vec3(T[3], T[4], T[5]) * p.y + vec3(T[6], T[7], T[8]) * p.z +
         vec3(T[9], T[10], T[11]);
}
vec3 rotateVector(float T[12], vec3 v) {
  return vec3(T[0], T[1], T[2]) * v.x + vec3(T[3], T[4], T[5]) * v.y + vec3(T[6], T[7], T[8]) * v.z;
}
// Camera-frame point of pixel `pix` (row-major, `width` wide) at raw depth d, with w = 1;
// (0,0,0,0) where d is 0 (missing or cut off). The back-projection of vertex_normal.comp: fusion
// reads the raw depth and back-projects where it needs a position (ElasticFusion fuses raw
// positions), instead of a raw vertex map written for every frame.
vec4 rawVertex(float d, uint pix, uint width, float fx, float fy, float cx, float cy) {
  float u = float(pix % width), v = float(pix / width);
  return d > 0.0 ? vec4((u - cx) / fx * d, (v - cy) / fy * d, d, 1.0) : vec4(0.0);
}
// A measurement's fusion weight (ElasticFusion, Keller et al. Eq. 5): exp(-gamma^2 / (2 * 0.6^2)),
// gamma = the pixel's distance from the image centre (cx, cy), normalised by that centre's.
float measurementWeight(uint pix, uint width, float cx, float cy) {
  vec2 c = vec2(cx, cy);
  vec2 uv = vec2(float(pix % width), float(pix / width));
  float gamma = length(uv - c) / length(c);
  return exp(-gamma * gamma / (2.0 * 0.36));
}
// Surface covered by one pixel at camera point v with normal n, widened at oblique views (Keller
// et al. Sec. 4.1).
float measurementRadius(vec3 v, vec3 n, float fx) {
  float cosv = max(abs(dot(n, normalize(v))), 0.3);
  return 1.41421356 * v.z / (fx * cosv);
}
// Octahedral normal encoding (Cigolle et al., JCGT 2014): 2 x snorm16.
vec2 octWrap(vec2 v) { return (1.0 - abs(v.yx)) * vec2(v.x >= 0.0 ? 1.0 : -1.0, v.y >= 0.0 ? 1.0 : -1.0); }
uint encodeNormal(vec3 n) {
  n /= (abs(n.x) + abs(n.y) + abs(n.z));
  vec2 e = n.z >= 0.0 ? n.xy : octWrap(n.xy);
  return packSnorm2x16(e);
}
vec3 decodeNormal(uint packed) {
  vec2 e = unpackSnorm2x16(packed);
  vec3 n = vec3(e, 1.0 - abs(e.x) - abs(e.y));
  if (n.z < 0.0) n.xy = octWrap(n.xy);
  return normalize(n);
}
// A surfel of a map bound as BindingKind::TexelUvec4 (read-only): two texels of 16 bytes.
Surfel fetchSurfel(usamplerBuffer map, uint i) {
  uvec4 a = texelFetch(map, int(2u * i)), b = texelFetch(map, int(2u * i + 1u));
  return Surfel(uintBitsToFloat(a.x), uintBitsToFloat(a.y), uintBitsToFloat(a.z), a.w, b.x, b.y, b.z, b.w);
}
// T^-1 p for a rigid 3x4 T: R^T (p - t).
vec3 inverseTransformPoint(float T[12], vec3 p) {
  vec3 d = p - vec3(T[9], T[10], T[11]);
  return vec3(dot(vec3(T[0], T[1], T[2]), d), dot(vec3(T[3], T[4], T[5]), d), dot(vec3(T[6], T[7], T[8]), d));
}
// Intensity in [0, 1] of packed RGB8 (ITU-R BT.601 luma, as OpenCV's grey conversion).
float luma(uint rgb8) {
  vec3 c = unpackUnorm4x8(rgb8).rgb;
  return dot(c, vec3(0.299, 0.587, 0.114));
}
