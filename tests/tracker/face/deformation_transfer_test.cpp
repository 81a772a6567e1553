// Deformation transfer of the 46 generic units: onto the generic neutral itself it must give the units
// back; onto a uniformly scaled neutral, the units scaled (deformation gradients do not change under a
// uniform scale); onto a fitted identity, deltas close to the generic ones in size and direction.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <random>

#include "persona/tracker/face.h"
#include "generated_model.h"

namespace persona::face {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// Largest per-vertex distance between two 3V fields, in millimetres.
double max_vertex_mm(const Eigen::MatrixXf& a, const Eigen::MatrixXf& b) {
  double worst = 0;
  for (Eigen::Index c = 0; c < a.cols(); ++c)
    for (Eigen::Index v = 0; v < a.rows() / 3; ++v)
      worst = std::max(worst, double((a.col(c).segment<3>(3 * v) - b.col(c).segment<3>(3 * v)).norm()));
  return 1000.0 * worst;
}

// Measured: 7.4e-6 mm at worst (float round-off of millimetre-sized deltas). Bound: 1e-3 mm.
TEST(DeformationTransfer, OntoTheGenericNeutralGivesTheUnitsBack) {
  const auto start = std::chrono::steady_clock::now();
  auto dt = DeformationTransfer::create(model(), model().neutral);
  ASSERT_TRUE(dt.ok()) << dt.error().describe();
  const double setup_s = seconds_since(start);
  const auto units_start = std::chrono::steady_clock::now();
  auto units = dt->transfer_units();
  ASSERT_TRUE(units.ok()) << units.error().describe();
  const double units_s = seconds_since(units_start);
  const double worst = max_vertex_mm(*units, model().units);
  std::printf("%zu vertices (%zu fixed), %zu triangles: assembly + factorisation %.3f s, 46 units %.3f s; worst "
              "vertex difference %.2e mm\n", model().vertex_count(), dt->fixed_vertex_count(), model().triangles.size(),
              setup_s, units_s, worst);
  EXPECT_GT(dt->fixed_vertex_count(), 0u);
  EXPECT_LT(worst, 1e-3);
}

// A head 12% larger in every direction: the same expressions, 12% larger. Measured: 7.1e-5 mm at worst.
// Bound: 1e-3 mm.
TEST(DeformationTransfer, UniformScaleScalesTheDeltas) {
  const float s = 1.12f;
  Eigen::VectorXf centre = Eigen::Vector3f::Zero();
  const Eigen::Index n = Eigen::Index(model().vertex_count());
  for (Eigen::Index v = 0; v < n; ++v) centre += model().neutral.segment<3>(3 * v) / float(n);
  Eigen::VectorXf scaled = model().neutral;
  for (Eigen::Index v = 0; v < n; ++v) scaled.segment<3>(3 * v) = centre + s * (model().neutral.segment<3>(3 * v) - centre);
  auto dt = DeformationTransfer::create(model(), scaled);
  ASSERT_TRUE(dt.ok()) << dt.error().describe();
  auto units = dt->transfer_units();
  ASSERT_TRUE(units.ok()) << units.error().describe();
  const Eigen::MatrixXf expected = s * model().units;
  const double worst = max_vertex_mm(*units, expected);
  std::printf("scale %.2f: worst vertex difference from the scaled units %.2e mm\n", double(s), worst);
  EXPECT_LT(worst, 1e-3);
}

// A different identity (two standard deviations on every mode, seeded): each unit's deltas stay close
// to the generic unit in size (norm ratio) and direction (cosine of the stacked deltas). Measured over
// the 42 units that move the skin: ratios 0.86-1.32, cosines >= 0.951 (two standard deviations everywhere
// is a face far from the mean). Bounds: ratio in [0.7, 1.5], cosine >= 0.9.
TEST(DeformationTransfer, OntoAnotherIdentityGivesPlausibleDeltas) {
  std::mt19937 rng(5);
  std::normal_distribution<double> n01;
  Eigen::VectorXf alpha(model().identity.cols());
  for (Eigen::Index k = 0; k < alpha.size(); ++k)
    alpha[k] = float(2.0 * n01(rng) * std::sqrt(double(model().identity_variance[k])));
  auto dt = DeformationTransfer::create(model(), model().neutral + model().identity * alpha);
  ASSERT_TRUE(dt.ok()) << dt.error().describe();
  auto units = dt->transfer_units();
  ASSERT_TRUE(units.ok()) << units.error().describe();
  double lo_ratio = 1e9, hi_ratio = 0, lo_cos = 1;
  for (Eigen::Index i = 0; i < units->cols(); ++i) {
    const Eigen::VectorXf& g = model().units.col(i);
    const Eigen::VectorXf u = units->col(i);
    if (g.norm() == 0.0f) {  // eyeLook* move the eyeballs only, which are not in the model
      EXPECT_LT(u.norm(), 1e-9f) << unit_names()[std::size_t(i)];  // round-off only
      continue;
    }
    const double ratio = double(u.norm() / g.norm());
    const double cosine = double(u.dot(g) / (u.norm() * g.norm()));
    lo_ratio = std::min(lo_ratio, ratio);
    hi_ratio = std::max(hi_ratio, ratio);
    lo_cos = std::min(lo_cos, cosine);
    EXPECT_GT(ratio, 0.7) << unit_names()[std::size_t(i)];
    EXPECT_LT(ratio, 1.5) << unit_names()[std::size_t(i)];
    EXPECT_GT(cosine, 0.9) << unit_names()[std::size_t(i)];
  }
  std::printf("another identity: delta norm ratio %.3f-%.3f, cosine >= %.4f\n", lo_ratio, hi_ratio, lo_cos);
}

TEST(DeformationTransfer, BadInputIsAnError) {
  auto small = DeformationTransfer::create(model(), Eigen::VectorXf::Zero(9));
  ASSERT_FALSE(small.ok());
  EXPECT_EQ(small.error().code, ErrorCode::invalid_argument);
  Eigen::VectorXf nan = model().neutral;
  ASSERT_GT(nan.size(), 4);
  nan[4] = std::numeric_limits<float>::quiet_NaN();
  auto not_finite = DeformationTransfer::create(model(), nan);
  ASSERT_FALSE(not_finite.ok());
  EXPECT_EQ(not_finite.error().code, ErrorCode::invalid_argument);
  auto dt = DeformationTransfer::create(model(), model().neutral);
  ASSERT_TRUE(dt.ok());
  auto wrong_size = dt->transfer_delta(Eigen::VectorXf::Zero(6));
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_EQ(wrong_size.error().code, ErrorCode::invalid_argument);
}

}  // namespace
}  // namespace persona::face
