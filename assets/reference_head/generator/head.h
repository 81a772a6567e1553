#pragma once
// The generated reference head, in millimetres while it is built (written out in metres).
// Axes: x = the subject's left, y = up, z = forward (the face looks along +z); origin between the
// ear canals.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "persona/assets/face_model.h"
#include "persona/core/blendshapes.h"

namespace persona::head {

// Field helpers shared by the geometry, shapes, identity and texture generators (millimetres).
inline constexpr float kPi = 3.14159265358979f;
inline float smoothstep(float e0, float e1, float x) {
  const float t = std::clamp((x - e0) / (e1 - e0), 0.0f, 1.0f);
  return t * t * (3 - 2 * t);
}
// Unnormalised 2D Gaussian bump centred at (cx, cy) with widths (sx, sy).
inline float gauss(float x, float y, float cx, float cy, float sx, float sy) {
  const float dx = (x - cx) / sx, dy = (y - cy) / sy;
  return std::exp(-0.5f * (dx * dx + dy * dy));
}

// Anatomical anchors shared by geometry, texture and shapes (mm).
inline constexpr float kEyeY = 10.0f;         // eye fissure line (slit row)
inline constexpr float kEyeX = 32.0f;         // pupil half-distance
inline constexpr float kEyeInner = 17.5f;     // inner canthus |x|
inline constexpr float kEyeOuter = 46.0f;     // outer canthus |x|
inline constexpr float kEyeballR = 14.5f;     // visible eyeball sphere (covers the whole fissure)
inline constexpr float kEyeballZ = 68.5f;     // eyeball centre z
inline constexpr float kLidUp = 4.6f;         // upper lid margin above the slit at its peak
inline constexpr float kLidDown = 4.4f;       // lower lid margin below the slit at its lowest
inline constexpr float kMouthY = -58.0f;      // stomion row (mouth slit)
inline constexpr float kMouthX = 26.0f;       // mouth corner |x|
inline constexpr float kIrisR = 5.9f;         // iris radius on the eyeball (mm)
inline constexpr float kPupilR = 2.2f;
// The mandible's lower border as seen from the front: y (mm) at |x| (gonion at |x| 48 mm).
inline float mandible_y(float ax) {
  float t = ax < 48.0f ? ax / 48.0f : 1.0f;
  return -105.0f + 30.0f * t * t * (1.2f - 0.2f * t);
}
inline const glm::vec3 kCondyle{0.0f, -6.0f, 12.0f};  // jaw hinge axis (along x) through this point
// Where jawOpen's rotation turns about (along x): the condyle's forward glide during opening puts
// the instantaneous centre of rotation on the ramus, about 24 mm below the condyles.
inline const glm::vec3 kJawPivot{0.0f, -30.0f, 14.0f};

enum class Part : int { skin = 0, eye_left, eye_right, teeth, tongue, mouth };
inline constexpr int kNumParts = 6;

// Joints (node order in the file): neck (root), head, jaw, eye_L, eye_R.
enum Joint : int { kNeck = 0, kHead, kJaw, kEyeL, kEyeR, kNumJoints };

struct Mesh {
  std::string name;
  std::vector<glm::vec3> pos;   // mm
  std::vector<glm::vec2> uv;    // atlas coordinates (0..1, v down as in glTF)
  std::vector<std::uint32_t> tri;
  std::vector<std::array<float, kNumJoints>> skin;  // per-vertex weight of each joint
  std::vector<std::vector<glm::vec3>> targets;      // kNumArkit deltas (mm), filled by shapes
};

// Per-vertex annotation of the skin used by texture painting, shapes and the face model.
struct SkinInfo {
  int cols = 0, rows = 0;  // grid size (cols includes the duplicated seam column)
  // Vertex of grid node (i, j): `up` is used by quads above the node, `down` by quads below; they
  // differ only along the eye and mouth slits.
  std::vector<int> up, down;
  std::vector<float> row_y;           // parametric row heights before features (mm)
  std::vector<glm::vec3> param;       // per vertex: position before the eye opening (mm)
  std::vector<int> side;              // per vertex: +1 upper slit copy, -1 lower copy, 0 otherwise
  std::vector<float> jaw;             // per vertex: jaw mask in [0, 1]
  std::vector<int> row;               // per vertex: grid row
  int eye_row = -1, mouth_row = -1;
  int node(int i, int j, bool upper) const { return (upper ? up : down)[j * cols + i]; }
};

struct Landmarks {
  std::array<int, 68> vertex{};                    // skin vertex per iBUG landmark
  std::array<std::vector<int>, 17> contour;        // candidate lines for landmarks 0..16
};

struct Head {
  std::array<Mesh, kNumParts> parts;
  SkinInfo info;
  Landmarks landmarks;
  std::array<glm::vec3, kNumJoints> joint_pos{};   // world positions (mm); rest rotations are identity
  std::array<int, kNumJoints> joint_parent{};
  int tex_size = 1024;
  std::vector<std::uint8_t> texture;               // RGBA8 atlas
  // Per mouth-cavity vertex: the lip (skin) vertex its wall hangs from and how much it follows that
  // lip (1 on the rim, 0 deep in the mouth), so that the cavity moves with every lip shape.
  std::vector<int> mouth_rim;
  std::vector<float> mouth_attach;
};

// Lid margin heights relative to the slit row at |x| (0 outside the fissure).
float lid_upper(float ax);
float lid_lower(float ax);

Head build_geometry();                  // parts, skin info, joints, skin weights
void annotate_landmarks(Head& h);       // landmarks + contour lines
void paint_texture(Head& h);            // the albedo atlas
void build_shapes(Head& h);             // the 52 ARKit targets of every part
std::vector<glm::vec3> compute_normals(const Mesh& m);

// Identity basis (skin only): mode vectors (mm, one std-dev each) and names.
struct IdentityMode {
  std::string name;
  std::vector<glm::vec3> delta;
};
std::vector<IdentityMode> build_identity(const Head& h);

// Painted vermilion outline above / below the mouth line and the brow centre line (mm).
float lip_upper_height(float ax);
float lip_lower_height(float ax);
float brow_center_y(float ax);
float brow_half_thickness(float ax);
// Jaw weight of a skin point; lip_side is +1 for the lower lip and -1 for the upper lip near the slit.
float jaw_mask(const glm::vec3& p, int lip_side);

// The reference camera the default contour annotation is chosen for (mm): frontal, at eye height.
inline const glm::vec3 kRefCamera{0.0f, -20.0f, 650.0f};

FaceModel make_face_model(const Head& h);

bool write_glb(const Head& h, const std::string& path, std::string& err);

}  // namespace persona::head
