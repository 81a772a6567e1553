#version 450
// The per-frame deformation of one avatar (engine/include/persona/engine/deform.h is the contract):
// morph over the CPU-built list of active targets, then skin, then normalise the normal. One
// invocation per output vertex; each workgroup covers 64 vertices (a chunk) of one segment (a
// primitive of one mesh instance). The CPU lists per workgroup the active targets whose deltas are
// non-zero in its chunk; each such chunk is one contiguous run of texels.
//
// Inputs are uniform texel buffers rather than storage buffers: lavapipe turns texel fetches into
// vector gathers but storage-buffer loads into a per-lane loop, several times slower.
layout(local_size_x = 64) in;

// base: 2 texels per vertex (position, normal); deltas: per primitive, target and non-zero chunk,
// the chunk's position texels, then (when present) its normal texels
layout(set = 0, binding = 0) uniform samplerBuffer base;
layout(set = 0, binding = 1) uniform samplerBuffer deltas;
// skin: 2 texels per skinned vertex (joints, weights as bits)
layout(set = 0, binding = 2) uniform usamplerBuffer skin;
// statics: per segment 2 texels {base_first, out_first, count, skin_first} {joint_first, skinned, -, -},
//          then per workgroup 1 texel {segment, first vertex in segment, -, -}
layout(set = 0, binding = 3) uniform usamplerBuffer statics;
// frame: per workgroup {active_first, active_count, -, -}; active entries {chunk's pos_off,
//        chunk's nrm_off, weight bits, -}; joint matrices (4 column texels each, float bits)
layout(set = 0, binding = 4) uniform usamplerBuffer frame;
// out: 2 vec4 per output vertex (p.xyz, n.x) (n.y, n.z, 0, 0): position at byte 0, normal at 12
layout(std430, set = 0, binding = 5) writeonly buffer Out { vec4 outv[]; };

layout(push_constant) uniform Push {
  uint groups_first;   // in statics
  uint joints_first;   // in frame
} pc;

const uint kNone = 0xFFFFFFFFu;

mat4 joint(uint j) {
  uint m = pc.joints_first + 4u * j;
  return mat4(uintBitsToFloat(texelFetch(frame, int(m))), uintBitsToFloat(texelFetch(frame, int(m + 1u))),
              uintBitsToFloat(texelFetch(frame, int(m + 2u))), uintBitsToFloat(texelFetch(frame, int(m + 3u))));
}

void main() {
  uvec4 group = texelFetch(statics, int(pc.groups_first + gl_WorkGroupID.x));
  uint seg = group.x;
  uvec4 s0 = texelFetch(statics, int(2u * seg));
  uvec4 s1 = texelFetch(statics, int(2u * seg + 1u));
  uint local = group.y + gl_LocalInvocationID.x;
  if (local >= s0.z) return;

  uint b = 2u * (s0.x + local);
  vec3 p = texelFetch(base, int(b)).xyz;
  vec3 n = texelFetch(base, int(b + 1u)).xyz;

  uvec4 dyn = texelFetch(frame, int(gl_WorkGroupID.x));
  uint lane = gl_LocalInvocationID.x;
  for (uint a = dyn.x; a < dyn.x + dyn.y; ++a) {
    uvec4 e = texelFetch(frame, int(a));
    float w = uintBitsToFloat(e.z);
    if (e.x != kNone) p += w * texelFetch(deltas, int(e.x + lane)).xyz;
    if (e.y != kNone) n += w * texelFetch(deltas, int(e.y + lane)).xyz;
  }

  if (s1.y != 0u) {
    uint k = 2u * (s0.w + local);
    uvec4 j = texelFetch(skin, int(k)) + s1.x;
    vec4 wt = uintBitsToFloat(texelFetch(skin, int(k + 1u)));
    mat4 M = wt.x * joint(j.x);
    M += wt.y * joint(j.y);
    M += wt.z * joint(j.z);
    M += wt.w * joint(j.w);
    p = (M * vec4(p, 1.0)).xyz;
    n = mat3(M) * n;
  }
  float len2 = dot(n, n);
  n = len2 > 0.0 ? n * inversesqrt(len2) : n;  // a zero normal stays zero, as in deform_cpu()

  uint o = 2u * (s0.y + local);
  outv[o] = vec4(p, n.x);
  outv[o + 1u] = vec4(n.yz, 0.0, 0.0);
}
