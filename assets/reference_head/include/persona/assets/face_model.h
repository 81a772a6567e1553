#pragma once
// The face model the tracker fits (paper section 4.2): a neutral skin mesh, a PCA-like identity
// basis with variances, 46 expression units (FaceWarehouse semantics, each the sum of the ARKit
// targets it drives through persona::arkit_source), the 68 iBUG landmark vertices and, for the 17
// jaw-line landmarks, the candidate vertex lines of the contour update. File format: FORMAT.md.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <glm/glm.hpp>

#include "persona/core/blendshapes.h"
#include "persona/core/error.h"

namespace persona {

struct FaceModel {
  // Shapes are stacked xyz per vertex (x0 y0 z0 x1 ...), metres, in the avatar's model frame
  // (x = subject's left, y up, z forward).
  Eigen::VectorXf neutral;                    // 3V
  Eigen::MatrixXf identity;                   // 3V x K, orthonormal columns
  Eigen::VectorXf identity_variance;          // K: variance of each coefficient (m^2)
  std::vector<std::string> identity_names;    // K: what each mode varies (before orthonormalisation)
  Eigen::MatrixXf units;                      // 3V x 46: delta of each unit at coefficient 1
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::array<int, 68> landmarks{};            // vertex per landmark, iBUG/dlib order
  std::array<std::vector<int>, 17> contour;   // candidate vertices for landmarks 0..16, ordered

  std::size_t vertex_count() const { return std::size_t(neutral.size() / 3); }
  // neutral + identity * alpha + units * beta  (alpha: K, beta: 46)
  Eigen::VectorXf shape(const Eigen::VectorXf& alpha, const Eigen::VectorXf& beta) const;
};

Result<FaceModel> load_face_model(const std::string& path);
Result<void> save_face_model(const FaceModel& model, const std::string& path);

// Pixel positions of `vertices` of `positions` (world space) under view_proj, in an image of
// width x height: x right, y down, pixel centres at +0.5, Vulkan clip space (NDC y down).
std::vector<glm::vec2> project_landmarks(std::span<const glm::vec3> positions, std::span<const int> vertices,
                                         const glm::mat4& view_proj, int width, int height);

// The landmark annotation an avatar file carries (reference_head.glb: mesh.extras.landmarks68 and
// mesh.extras.contour17, vertex indices into primitive 0 of mesh 0).
struct LandmarkAnnotation {
  int mesh = 0;
  int primitive = 0;
  std::array<int, 68> landmarks{};
  std::array<std::vector<int>, 17> contour;
};
// Reads the annotation from a .glb or .gltf; ErrorCode::not_found when the file has none.
Result<LandmarkAnnotation> read_landmark_annotation(const std::string& path);

// The landmark vertices for one view (the contour update of the paper's section 4.2): the 51 inner
// landmarks as annotated; each jaw-line landmark takes the vertex of its candidate line that lies
// furthest out on the projected outline, measured from the projected nose. `positions` are the
// model's vertices (any deformation), `view_proj` maps them to clip space.
std::array<int, 68> landmarks_for_view(const std::array<int, 68>& landmarks,
                                       const std::array<std::vector<int>, 17>& contour,
                                       std::span<const glm::vec3> positions, const glm::mat4& view_proj);
inline std::array<int, 68> landmarks_for_view(const FaceModel& model, std::span<const glm::vec3> positions,
                                              const glm::mat4& view_proj) {
  return landmarks_for_view(model.landmarks, model.contour, positions, view_proj);
}

// {"landmarks": [[x, y], ...]}
Result<void> write_landmarks_json(const std::string& path, std::span<const glm::vec2> points);

}  // namespace persona
