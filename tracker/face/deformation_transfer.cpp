// Deformation transfer (Sumner and Popovic 2004), source and target sharing the mesh. For triangle j
// with vertices v1 v2 v3 and fourth vertex v4 = v1 + n / sqrt|n| (n the unnormalised normal), the frame
// V = [v2 - v1, v3 - v1, v4 - v1]; the source's deformation gradient is Q_j = V'_s V_s^-1 and the
// target's T_j = X_j G_j with X_j = [x1 x2 x3 x4] its unknown deformed vertices and G_j = E V_t^-1 (E
// turns the four points into the three edges). Minimising sum_j |X_j G_j - Q_j|_F^2 is one linear
// least-squares problem per coordinate with the same matrix A: A^T A depends only on the target
// neutral, so it is factorised once.
#include <chrono>
#include <cmath>

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "persona/core/log.h"
#include "persona/tracker/face.h"

namespace persona::face {

namespace {

using Frame = Eigen::Matrix3d;

// The triangle's frame [v2 - v1, v3 - v1, v4 - v1]; false for a degenerate triangle.
bool triangle_frame(const Eigen::VectorXf& shape, const std::array<std::uint32_t, 3>& tri, Frame& out) {
  const Eigen::Vector3d a = shape.segment<3>(Eigen::Index(3) * tri[0]).cast<double>();
  const Eigen::Vector3d e1 = shape.segment<3>(Eigen::Index(3) * tri[1]).cast<double>() - a;
  const Eigen::Vector3d e2 = shape.segment<3>(Eigen::Index(3) * tri[2]).cast<double>() - a;
  const Eigen::Vector3d n = e1.cross(e2);
  const double len = n.norm();
  if (!(len > 1e-14)) return false;  // below (0.1 um)^2 of area: a collapsed triangle
  out.col(0) = e1;
  out.col(1) = e2;
  out.col(2) = n / std::sqrt(len);
  return true;
}

// The vertices no unit moves.
std::vector<bool> unmoved_vertices(const FaceModel& model) {
  std::vector<bool> fixed(model.vertex_count(), true);
  for (std::size_t v = 0; v < fixed.size(); ++v)
    if (model.units.middleRows(Eigen::Index(3 * v), 3).cwiseAbs().maxCoeff() > 0.0f) fixed[v] = false;
  return fixed;
}

}  // namespace

struct DeformationTransfer::Impl {
  FaceModel model;                    // a copy: the transfer outlives the caller's model
  Eigen::VectorXf target;             // 3V
  std::vector<int> triangles;         // the used ones: not degenerate, not all fixed (indices into model.triangles)
  std::vector<Frame> source_inverse;  // V_s^-1 per used triangle
  std::vector<Eigen::Matrix<double, 4, 3>> g;  // G_j = E V_t^-1
  std::vector<int> unknown_of;        // per point (V vertices + one per used triangle): unknown index or -1
  std::vector<bool> fixed;            // per vertex
  Eigen::Index unknowns = 0;
  Eigen::SparseMatrix<double> a;      // rows: 3 per used triangle; columns: all points (fixed ones too)
  Eigen::SparseMatrix<double> a_free; // the columns of the unknowns
  Eigen::SparseMatrix<double> a_fixed;  // the columns of the fixed vertices
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;

  std::size_t point_of_triangle(std::size_t used) const { return model.vertex_count() + used; }
};

DeformationTransfer::DeformationTransfer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DeformationTransfer::~DeformationTransfer() = default;
DeformationTransfer::DeformationTransfer(DeformationTransfer&&) noexcept = default;
DeformationTransfer& DeformationTransfer::operator=(DeformationTransfer&&) noexcept = default;

std::size_t DeformationTransfer::fixed_vertex_count() const {
  return std::size_t(std::count(impl_->fixed.begin(), impl_->fixed.end(), true));
}

Result<DeformationTransfer> DeformationTransfer::create(const FaceModel& model, const Eigen::VectorXf& target_neutral) {
  if (target_neutral.size() != model.neutral.size())
    return Error{ErrorCode::invalid_argument, "the target neutral has " + std::to_string(target_neutral.size() / 3) +
                                                  " vertices, the model " + std::to_string(model.vertex_count()),
                 "deformation transfer"};
  if (!target_neutral.allFinite())
    return Error{ErrorCode::invalid_argument, "the target neutral is not finite", "deformation transfer"};
  return capture([&] {
    const auto start = std::chrono::steady_clock::now();
    auto impl = std::make_unique<Impl>();
    impl->model = model;
    impl->target = target_neutral;
    const std::size_t vcount = model.vertex_count();
    for (const auto& tri : model.triangles)
      for (std::uint32_t v : tri)
        if (v >= vcount) fail(ErrorCode::invalid_data, "a triangle's vertex is out of range", "face model");
    // E maps the four points to the three edges: [x1 x2 x3 x4] E = [x2 - x1, x3 - x1, x4 - x1].
    Eigen::Matrix<double, 4, 3> e;
    e << -1, -1, -1, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    impl->fixed = unmoved_vertices(model);
    for (std::size_t j = 0; j < model.triangles.size(); ++j) {
      // A triangle of fixed vertices constrains only its own fourth vertex: leave it out.
      const auto& tri = model.triangles[j];
      if (impl->fixed[tri[0]] && impl->fixed[tri[1]] && impl->fixed[tri[2]]) continue;
      Frame vs, vt;
      if (!triangle_frame(model.neutral, model.triangles[j], vs) || !triangle_frame(target_neutral, model.triangles[j], vt))
        continue;
      impl->triangles.push_back(int(j));
      impl->source_inverse.push_back(vs.inverse());
      impl->g.push_back(e * vt.inverse());
    }
    log::debug("deformation transfer: {} of {} triangles used (the others are degenerate or fixed)",
               impl->triangles.size(), model.triangles.size());

    const std::size_t points = vcount + impl->triangles.size();
    impl->unknown_of.assign(points, -1);
    std::vector<int> fixed_index(vcount, -1);
    Eigen::Index fixed_count = 0;
    for (std::size_t p = 0; p < points; ++p) {
      if (p < vcount && impl->fixed[p]) fixed_index[p] = int(fixed_count++);
      else impl->unknown_of[p] = int(impl->unknowns++);
    }
    if (fixed_count == 0) fail(ErrorCode::invalid_data, "every vertex moves in some unit: nothing anchors the transfer");

    // Three rows per triangle (the columns of T_j), four entries each.
    std::vector<Eigen::Triplet<double>> free_entries, fixed_entries;
    free_entries.reserve(impl->triangles.size() * 12);
    for (std::size_t u = 0; u < impl->triangles.size(); ++u) {
      const auto& tri = model.triangles[std::size_t(impl->triangles[u])];
      const std::size_t pts[4] = {tri[0], tri[1], tri[2], impl->point_of_triangle(u)};
      for (int col = 0; col < 3; ++col)
        for (int i = 0; i < 4; ++i) {
          const Eigen::Index row = Eigen::Index(3 * u) + col;
          const double value = impl->g[u](i, col);
          if (impl->unknown_of[pts[i]] >= 0) free_entries.emplace_back(row, impl->unknown_of[pts[i]], value);
          else fixed_entries.emplace_back(row, fixed_index[pts[i]], value);
        }
    }
    const Eigen::Index rows = Eigen::Index(3 * impl->triangles.size());
    impl->a_free.resize(rows, impl->unknowns);
    impl->a_free.setFromTriplets(free_entries.begin(), free_entries.end());
    impl->a_fixed.resize(rows, fixed_count);
    impl->a_fixed.setFromTriplets(fixed_entries.begin(), fixed_entries.end());
    Eigen::SparseMatrix<double> normal = impl->a_free.transpose() * impl->a_free;
    const auto assembled = std::chrono::steady_clock::now();
    impl->solver.compute(normal);
    if (impl->solver.info() != Eigen::Success)
      fail(ErrorCode::invalid_data, "the deformation-transfer system is singular (a vertex in no usable triangle?)",
           "deformation transfer");
    log::debug("deformation transfer: {} unknowns, {} fixed vertices; assembly {:.1f} ms, factorisation {:.1f} ms",
               impl->unknowns, fixed_count,
               std::chrono::duration<double, std::milli>(assembled - start).count(),
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - assembled).count());
    return DeformationTransfer(std::move(impl));
  });
}

Result<Eigen::VectorXf> DeformationTransfer::transfer_delta(const Eigen::VectorXf& source_delta) const {
  const Impl& m = *impl_;
  if (source_delta.size() != m.model.neutral.size())
    return Error{ErrorCode::invalid_argument, "the source shape's size differs from the model's", "deformation transfer"};
  return capture([&] {
    const std::size_t vcount = m.model.vertex_count();
    const Eigen::VectorXf deformed = m.model.neutral + source_delta;
    const Eigen::Index rows = Eigen::Index(3 * m.triangles.size());
    // b: per coordinate c, the rows of Q_j's c-th row (T_j's entries (c, col)).
    Eigen::MatrixXd b(rows, 3);
    for (std::size_t u = 0; u < m.triangles.size(); ++u) {
      Frame vd;
      const auto& tri = m.model.triangles[std::size_t(m.triangles[u])];
      if (!triangle_frame(deformed, tri, vd)) {
        // A shape that collapses a triangle: take its edges and no normal (the gradient is then singular).
        vd.col(0) = (deformed.segment<3>(Eigen::Index(3) * tri[1]) - deformed.segment<3>(Eigen::Index(3) * tri[0])).cast<double>();
        vd.col(1) = (deformed.segment<3>(Eigen::Index(3) * tri[2]) - deformed.segment<3>(Eigen::Index(3) * tri[0])).cast<double>();
        vd.col(2).setZero();
      }
      const Frame q = vd * m.source_inverse[u];
      for (int col = 0; col < 3; ++col) b.row(Eigen::Index(3 * u) + col) = q.col(col).transpose();
    }
    // The fixed vertices sit at the target neutral.
    Eigen::MatrixXd fixed_positions(m.a_fixed.cols(), 3);
    for (std::size_t v = 0, f = 0; v < vcount; ++v)
      if (m.fixed[v]) fixed_positions.row(Eigen::Index(f++)) = m.target.segment<3>(Eigen::Index(3 * v)).cast<double>().transpose();
    const Eigen::MatrixXd rhs = m.a_free.transpose() * (b - m.a_fixed * fixed_positions);
    const Eigen::MatrixXd x = m.solver.solve(rhs);
    if (m.solver.info() != Eigen::Success) fail(ErrorCode::internal, "back-substitution failed", "deformation transfer");
    Eigen::VectorXf out(Eigen::Index(3 * vcount));
    for (std::size_t v = 0; v < vcount; ++v) {
      const int k = m.unknown_of[v];
      out.segment<3>(Eigen::Index(3 * v)) =
          k >= 0 ? Eigen::Vector3f(x.row(k).transpose().cast<float>()) : Eigen::Vector3f(m.target.segment<3>(Eigen::Index(3 * v)));
    }
    return Eigen::VectorXf(out - m.target);
  });
}

Result<Eigen::MatrixXf> DeformationTransfer::transfer_units() const {
  return capture([&] {
    const auto start = std::chrono::steady_clock::now();
    Eigen::MatrixXf out(impl_->model.units.rows(), impl_->model.units.cols());
    for (Eigen::Index i = 0; i < out.cols(); ++i) {
      auto d = transfer_delta(impl_->model.units.col(i));
      if (!d) throw Exception(d.error());
      out.col(i) = *d;
    }
    log::debug("deformation transfer: {} units in {:.1f} ms", out.cols(),
               std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
    return out;
  });
}

}  // namespace persona::face
