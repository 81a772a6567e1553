#version 450
// Draws the deformation pass's output: positions and normals come from its buffer, texture
// coordinates from the static vertex data.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_uv;

layout(set = 0, binding = 0) uniform Frame {
  mat4 view_proj;
  vec4 camera_pos;
  vec4 light_dir;     // towards the light, world space
  vec4 light_color;   // rgb * intensity
  vec4 sky;           // ambient from above
  vec4 ground;        // ambient from below
} frame;

layout(push_constant) uniform Draw {
  mat4 model;
  mat4 normal_matrix;  // inverse transpose of model's 3x3, in a mat4 for alignment
} draw;

layout(location = 0) out vec3 v_world;
layout(location = 1) out vec3 v_normal;
layout(location = 2) out vec2 v_uv;

void main() {
  vec4 world = draw.model * vec4(in_position, 1.0);
  v_world = world.xyz;
  v_normal = mat3(draw.normal_matrix) * in_normal;
  v_uv = in_uv;
  gl_Position = frame.view_proj * world;
}
