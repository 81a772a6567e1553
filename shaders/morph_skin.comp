#version 450
// The per-frame deformation of one avatar (engine/include/persona/engine/deform.h is the contract):
// morph over the CPU-built list of active targets, then skin, then normalise the normal. One
// invocation per output vertex; each workgroup covers 64 vertices of one segment (a primitive of
// one mesh instance). Deltas are target-major, so the 64 invocations of a workgroup read one
// contiguous run of each active target.
layout(local_size_x = 64) in;

// base: 6 floats per vertex (position, normal); skin: 2 uvec4 per skinned vertex (joints, weights as bits)
layout(std430, set = 0, binding = 0) readonly buffer Base { float base[]; };
layout(std430, set = 0, binding = 1) readonly buffer Skin { uvec4 skin[]; };
layout(std430, set = 0, binding = 2) readonly buffer Deltas { float deltas[]; };
// statics: per segment 2 uvec4 {base_first, out_first, count, skin_first} {joint_first, skinned, -, -},
//          then per workgroup 1 uvec4 {segment, first vertex in segment, -, -}
layout(std430, set = 0, binding = 3) readonly buffer Statics { uvec4 statics[]; };
// frame: per segment {active_first, active_count, -, -}; active entries {pos_off, nrm_off, weight bits, -};
//        joint matrices (4 columns each)
layout(std430, set = 0, binding = 4) readonly buffer Frame { uvec4 frame[]; };
// out: 6 floats per output vertex (position, normal), read by the vertex shader as attributes
layout(std430, set = 0, binding = 5) writeonly buffer Out { float outv[]; };

layout(push_constant) uniform Push {
  uint groups_first;   // in statics
  uint joints_first;   // in frame
} pc;

const uint kNone = 0xFFFFFFFFu;

void main() {
  uvec4 group = statics[pc.groups_first + gl_WorkGroupID.x];
  uint seg = group.x;
  uvec4 s0 = statics[2u * seg];
  uvec4 s1 = statics[2u * seg + 1u];
  uint local = group.y + gl_LocalInvocationID.x;
  if (local >= s0.z) return;

  uint b = 6u * (s0.x + local);
  vec3 p = vec3(base[b], base[b + 1u], base[b + 2u]);
  vec3 n = vec3(base[b + 3u], base[b + 4u], base[b + 5u]);

  uvec4 dyn = frame[seg];
  for (uint a = dyn.x; a < dyn.x + dyn.y; ++a) {
    uvec4 e = frame[a];
    float w = uintBitsToFloat(e.z);
    if (e.x != kNone) {
      uint o = e.x + 3u * local;
      p += w * vec3(deltas[o], deltas[o + 1u], deltas[o + 2u]);
    }
    if (e.y != kNone) {
      uint o = e.y + 3u * local;
      n += w * vec3(deltas[o], deltas[o + 1u], deltas[o + 2u]);
    }
  }

  if (s1.y != 0u) {
    uvec4 j = skin[2u * (s0.w + local)];
    vec4 wt = uintBitsToFloat(skin[2u * (s0.w + local) + 1u]);
    uint m0 = pc.joints_first + 4u * (s1.x + j.x);
    uint m1 = pc.joints_first + 4u * (s1.x + j.y);
    uint m2 = pc.joints_first + 4u * (s1.x + j.z);
    uint m3 = pc.joints_first + 4u * (s1.x + j.w);
    mat4 M = wt.x * mat4(uintBitsToFloat(frame[m0]), uintBitsToFloat(frame[m0 + 1u]),
                         uintBitsToFloat(frame[m0 + 2u]), uintBitsToFloat(frame[m0 + 3u]));
    M += wt.y * mat4(uintBitsToFloat(frame[m1]), uintBitsToFloat(frame[m1 + 1u]),
                     uintBitsToFloat(frame[m1 + 2u]), uintBitsToFloat(frame[m1 + 3u]));
    M += wt.z * mat4(uintBitsToFloat(frame[m2]), uintBitsToFloat(frame[m2 + 1u]),
                     uintBitsToFloat(frame[m2 + 2u]), uintBitsToFloat(frame[m2 + 3u]));
    M += wt.w * mat4(uintBitsToFloat(frame[m3]), uintBitsToFloat(frame[m3 + 1u]),
                     uintBitsToFloat(frame[m3 + 2u]), uintBitsToFloat(frame[m3 + 3u]));
    p = (M * vec4(p, 1.0)).xyz;
    n = mat3(M) * n;
  }
  float len2 = dot(n, n);
  n = len2 > 0.0 ? n * inversesqrt(len2) : n;  // a zero normal stays zero, as in deform_cpu()

  uint o = 6u * (s0.y + local);
  outv[o] = p.x; outv[o + 1u] = p.y; outv[o + 2u] = p.z;
  outv[o + 3u] = n.x; outv[o + 4u] = n.y; outv[o + 5u] = n.z;
}
