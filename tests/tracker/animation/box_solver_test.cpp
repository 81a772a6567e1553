#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include <Eigen/Cholesky>

#include "persona/tracker/box_solver.h"

using namespace persona::animation;

namespace {

double qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& x) {
  return 0.5 * x.dot(H * x) - g.dot(x);
}

// Reference: try every assignment of each variable to {lower, upper, free}, solve the free part
// exactly, keep the best feasible point.
Eigen::VectorXd brute_force(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::VectorXd& lo,
                            const Eigen::VectorXd& hi) {
  const int n = static_cast<int>(g.size());
  int combos = 1;
  for (int i = 0; i < n; ++i) combos *= 3;
  Eigen::VectorXd best = lo;
  double fbest = qp(H, g, lo);
  for (int c = 0; c < combos; ++c) {
    Eigen::VectorXd x(n);
    std::vector<int> free;
    int code = c;
    for (int i = 0; i < n; ++i, code /= 3) {
      const int s = code % 3;
      if (s == 0) x[i] = lo[i];
      if (s == 1) x[i] = hi[i];
      if (s == 2) free.push_back(i);
    }
    if (!free.empty()) {
      const int nf = static_cast<int>(free.size());
      Eigen::MatrixXd Hf(nf, nf);
      Eigen::VectorXd r(nf);
      for (int a = 0; a < nf; ++a) {
        r[a] = g[free[a]];
        for (int i = 0; i < n; ++i) {
          bool is_free = std::find(free.begin(), free.end(), i) != free.end();
          if (!is_free) r[a] -= H(free[a], i) * x[i];
        }
        for (int b = 0; b < nf; ++b) Hf(a, b) = H(free[a], free[b]);
      }
      Eigen::VectorXd xf = Hf.ldlt().solve(r);
      bool feasible = true;
      for (int a = 0; a < nf; ++a) {
        if (xf[a] < lo[free[a]] - 1e-12 || xf[a] > hi[free[a]] + 1e-12) feasible = false;
        x[free[a]] = xf[a];
      }
      if (!feasible) continue;
    }
    const double f = qp(H, g, x);
    if (f < fbest) {
      fbest = f;
      best = x;
    }
  }
  return best;
}

}  // namespace

TEST(BoxSolver, MatchesTheClosedFormOfTheAudioEnergy) {
  // 15 ||b - Mp||^2 + 10 ||b - b_prev||^2: H = 25 I, g = 15 Mp + 10 b_prev, minimiser clamp(g / 25).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 1.6);
  const int n = 47;
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd target(n), prev(n);
    for (int i = 0; i < n; ++i) target[i] = u(rng), prev[i] = std::clamp(u(rng), 0.0, 1.0);
    const Eigen::MatrixXd H = 25.0 * Eigen::MatrixXd::Identity(n, n);
    const Eigen::VectorXd g = 15.0 * target + 10.0 * prev;
    Eigen::VectorXd x = prev;
    auto r = solve_box_qp(H, g, x, Eigen::VectorXd::Zero(n), Eigen::VectorXd::Ones(n));
    ASSERT_TRUE(r.ok()) << r.error().describe();
    EXPECT_TRUE(r->converged);
    const Eigen::VectorXd expected = (g / 25.0).cwiseMax(0.0).cwiseMin(1.0);
    EXPECT_LT((x - expected).lpNorm<Eigen::Infinity>(), 1e-9) << "trial " << trial;
  }
}

TEST(BoxSolver, MatchesBruteForceOnNonDiagonalSpdProblems) {
  std::mt19937 rng(11);
  std::normal_distribution<double> nd(0.0, 1.0);
  const int n = 6;
  int some_active = 0;
  for (int trial = 0; trial < 30; ++trial) {
    Eigen::MatrixXd A(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) A(i, j) = nd(rng);
    const Eigen::MatrixXd H = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);  // ill-ish conditioned
    Eigen::VectorXd g(n);
    for (int i = 0; i < n; ++i) g[i] = 3.0 * nd(rng);
    const Eigen::VectorXd lo = Eigen::VectorXd::Zero(n), hi = Eigen::VectorXd::Ones(n);
    const Eigen::VectorXd ref = brute_force(H, g, lo, hi);
    Eigen::VectorXd x = Eigen::VectorXd::Constant(n, 0.5);
    auto r = solve_box_qp(H, g, x, lo, hi);
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->converged) << "trial " << trial << " pg " << r->projected_gradient;
    EXPECT_LT((x - ref).lpNorm<Eigen::Infinity>(), 1e-7) << "trial " << trial;
    EXPECT_LE(qp(H, g, x), qp(H, g, ref) + 1e-10);
    if (((ref.array() <= 0.0) || (ref.array() >= 1.0)).any()) ++some_active;
  }
  EXPECT_GT(some_active, 10) << "the problems should exercise the bounds";
}

TEST(BoxSolver, MinimizeBoxHandlesANonQuadraticObjective) {
  // Rosenbrock in 2D with the minimiser (1, 1) outside the box [-1, 0.5]^2: solution on the bound x=0.5.
  BoxObjective f = [](const Eigen::VectorXd& x, Eigen::VectorXd& g) {
    const double a = 1 - x[0], b = x[1] - x[0] * x[0];
    g[0] = -2 * a - 400 * x[0] * b;
    g[1] = 200 * b;
    return a * a + 100 * b * b;
  };
  Eigen::VectorXd x(2);
  x << -0.5, -0.5;
  auto r = minimize_box(f, x, Eigen::VectorXd::Constant(2, -1.0), Eigen::VectorXd::Constant(2, 0.5),
                        {.tolerance = 1e-8, .max_iterations = 500, .memory = 6});
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(x[0], 0.5, 1e-5);
  EXPECT_NEAR(x[1], 0.25, 1e-4);
}

TEST(BoxSolver, RejectsBadInput) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(3);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_FALSE(solve_box_qp(H, Eigen::VectorXd::Zero(2), x, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3)).ok());
  EXPECT_FALSE(solve_box_qp(H, Eigen::VectorXd::Zero(3), x, Eigen::VectorXd::Ones(3), Eigen::VectorXd::Zero(3)).ok());
  Eigen::VectorXd nan = Eigen::VectorXd::Constant(3, std::nan(""));
  EXPECT_FALSE(solve_box_qp(H, nan, x, Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3)).ok());
}
