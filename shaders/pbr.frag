#version 450
// Metallic-roughness shading: GGX specular + Lambert diffuse under one key light, hemispherical
// ambient, emissive, ACES-fitted tone mapping. The attachment is sRGB, so the hardware encodes.
layout(location = 0) in vec3 v_world;
layout(location = 1) in vec3 v_normal;
layout(location = 2) in vec2 v_uv;
layout(location = 0) out vec4 out_color;

layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  vec4 camera_pos;
  vec4 light_dir;
  vec4 light_color;
  vec4 sky;
  vec4 ground;
} frame;

layout(set = 1, binding = 0) uniform Material {
  vec4 base_color;
  vec4 emissive_cutoff;  // rgb emissive, a: alpha cutoff
  vec4 params;           // metallic, roughness, normal scale, alpha mode (0 opaque, 1 mask, 2 blend)
  uvec4 flags;           // x: has normal texture, y: double sided
} material;
layout(set = 1, binding = 1) uniform sampler2D base_color_tex;
layout(set = 1, binding = 2) uniform sampler2D metallic_roughness_tex;
layout(set = 1, binding = 3) uniform sampler2D normal_tex;

// What the material uses (bit 0 base colour texture, 1 metallic-roughness texture, 2 normal
// texture, 3 alpha mask). A specialisation constant, so pipelines do not pay for what they do not
// use (lavapipe runs both sides of a branch) and only masked materials contain a discard, which
// would turn off early depth testing.
layout(constant_id = 0) const uint kTextures = 7u;

const float PI = 3.14159265358979;

vec3 aces(vec3 x) {
  return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// Tangent frame from screen-space derivatives (as the glTF sample viewer does without tangents).
vec3 perturbed_normal(vec3 n) {
  vec3 dpx = dFdx(v_world), dpy = dFdy(v_world);
  vec2 duvx = dFdx(v_uv), duvy = dFdy(v_uv);
  float det = duvx.x * duvy.y - duvy.x * duvx.y;
  if (abs(det) < 1e-12) return n;
  vec3 t = (duvy.y * dpx - duvx.y * dpy) / det;
  t = t - n * dot(n, t);
  if (dot(t, t) < 1e-20) return n;
  t = normalize(t);
  vec3 b = cross(n, t);
  vec3 m = texture(normal_tex, v_uv).xyz * 2.0 - 1.0;
  m.xy *= material.params.z;
  return normalize(mat3(t, b, n) * m);
}

void main() {
  vec4 base = material.base_color;
  if ((kTextures & 1u) != 0u) base *= texture(base_color_tex, v_uv);
  uint alpha_mode = uint(material.params.w + 0.5);
  if ((kTextures & 8u) != 0u && base.a < material.emissive_cutoff.a) discard;

  vec3 n = normalize(v_normal);
  if (!gl_FrontFacing) n = -n;  // only double-sided materials show back faces
  if ((kTextures & 4u) != 0u) n = perturbed_normal(n);

  vec4 mr = vec4(1.0);
  if ((kTextures & 2u) != 0u) mr = texture(metallic_roughness_tex, v_uv);
  float metallic = clamp(material.params.x * mr.b, 0.0, 1.0);
  float roughness = clamp(material.params.y * mr.g, 0.04, 1.0);
  float a = roughness * roughness;

  vec3 v = normalize(frame.camera_pos.xyz - v_world);
  vec3 l = normalize(frame.light_dir.xyz);
  vec3 h = normalize(l + v);
  float nl = max(dot(n, l), 0.0);
  float nv = max(dot(n, v), 1e-4);
  float nh = max(dot(n, h), 0.0);
  float vh = max(dot(v, h), 0.0);

  vec3 f0 = mix(vec3(0.04), base.rgb, metallic);
  vec3 f = f0 + (1.0 - f0) * pow(1.0 - vh, 5.0);
  float a2 = a * a;
  float d = a2 / (PI * pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
  float k = a * 0.5;
  float g = (nl / (nl * (1.0 - k) + k)) * (nv / (nv * (1.0 - k) + k));
  vec3 specular = d * g * f / max(4.0 * nl * nv, 1e-4);
  vec3 diffuse = (1.0 - f) * (1.0 - metallic) * base.rgb / PI;
  vec3 color = (diffuse + specular) * frame.light_color.rgb * nl;

  vec3 ambient = mix(frame.ground.rgb, frame.sky.rgb, 0.5 + 0.5 * n.y);
  color += ambient * (base.rgb * (1.0 - metallic) + f0 * (0.25 + 0.75 * metallic));
  color += material.emissive_cutoff.rgb;

  float alpha = alpha_mode == 2u ? base.a : 1.0;
  out_color = vec4(aces(color), alpha);
}
