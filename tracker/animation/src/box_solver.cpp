#include "persona/tracker/box_solver.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <LBFGSB.h>

namespace persona::animation {
namespace {

Error invalid(std::string msg) { return Error{ErrorCode::invalid_argument, std::move(msg), "box solver"}; }

std::optional<Error> check_box(const Eigen::VectorXd& x, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi) {
  if (lo.size() != x.size() || hi.size() != x.size()) return invalid("bounds and x differ in size");
  if (x.size() == 0) return invalid("no variables");
  if (!x.allFinite()) return invalid("the start point is not finite");
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (std::isnan(lo[i]) || std::isnan(hi[i]) || lo[i] > hi[i]) return invalid("lower bound above upper bound");
  }
  return std::nullopt;
}

// Projected-Newton steps for a convex quadratic: solve on the variables that may move, project, back
// off until the objective drops. Ends at the exact minimiser once the active set is right.
int polish_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::VectorXd& x, const Eigen::VectorXd& lo,
              const Eigen::VectorXd& hi, double tol) {
  const Eigen::Index n = x.size();
  auto objective = [&](const Eigen::VectorXd& v) { return 0.5 * v.dot(H * v) - g.dot(v); };
  int steps = 0;
  for (int it = 0; it < 4 * static_cast<int>(n) + 10; ++it) {
    const Eigen::VectorXd grad = H * x - g;
    if (projected_gradient_norm(x, grad, lo, hi) <= tol) break;
    std::vector<Eigen::Index> free;
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool at_lo = x[i] <= lo[i] && grad[i] > 0;
      const bool at_hi = x[i] >= hi[i] && grad[i] < 0;
      if (!at_lo && !at_hi) free.push_back(i);
    }
    if (free.empty()) break;
    const auto nf = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd Hf(nf, nf);
    Eigen::VectorXd gf(nf);
    for (Eigen::Index a = 0; a < nf; ++a) {
      gf[a] = grad[free[static_cast<std::size_t>(a)]];
      for (Eigen::Index b = 0; b < nf; ++b) Hf(a, b) = H(free[static_cast<std::size_t>(a)], free[static_cast<std::size_t>(b)]);
    }
    Eigen::LDLT<Eigen::MatrixXd> ldlt(Hf);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd d = ldlt.solve(-gf);
    if (!d.allFinite()) break;
    const double f0 = objective(x);
    double step = 1.0;
    bool moved = false;
    for (int k = 0; k < 30; ++k, step *= 0.5) {
      Eigen::VectorXd trial = x;
      for (Eigen::Index a = 0; a < nf; ++a) {
        const Eigen::Index i = free[static_cast<std::size_t>(a)];
        trial[i] = std::clamp(x[i] + step * d[a], lo[i], hi[i]);
      }
      // Accept round-off ties: near the optimum the exact step barely changes the objective.
      if (objective(trial) <= f0 + 1e-14 * std::max(1.0, std::abs(f0)) ||
          (trial - x).lpNorm<Eigen::Infinity>() == 0.0) {
        moved = (trial - x).lpNorm<Eigen::Infinity>() > 0.0;
        x = trial;
        break;
      }
    }
    ++steps;
    if (!moved) break;
  }
  return steps;
}

}  // namespace

double projected_gradient_norm(const Eigen::VectorXd& x, const Eigen::VectorXd& grad, const Eigen::VectorXd& lo,
                               const Eigen::VectorXd& hi) {
  double m = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double p = std::clamp(x[i] - grad[i], lo[i], hi[i]) - x[i];
    m = std::max(m, std::abs(p));
  }
  return m;
}

Result<BoxSolverReport> minimize_box(const BoxObjective& f, Eigen::VectorXd& x, const Eigen::VectorXd& lo,
                                     const Eigen::VectorXd& hi, const BoxSolverOptions& options) {
  if (auto e = check_box(x, lo, hi)) return *e;
  if (!f) return invalid("no objective");
  x = x.cwiseMax(lo).cwiseMin(hi);

  LBFGSpp::LBFGSBParam<double> param;
  param.m = std::max(options.memory, 1);
  param.epsilon = std::max(options.tolerance, 0.0);
  param.epsilon_rel = 0.0;
  param.max_iterations = std::max(options.max_iterations, 1);
  param.max_linesearch = 40;
  LBFGSpp::LBFGSBSolver<double> solver(param);

  BoxSolverReport report;
  Eigen::VectorXd grad(x.size());
  Eigen::VectorXd best = x;
  double fbest = f(best, grad);
  if (!std::isfinite(fbest) || !grad.allFinite()) return invalid("the objective is not finite at the start point");
  double fx = fbest;
  try {
    // LBFGSpp calls f(const Vector&, Vector&); adapt the std::function.
    auto fun = [&](const Eigen::VectorXd& v, Eigen::VectorXd& gr) { return f(v, gr); };
    report.iterations = solver.minimize(fun, x, fx, lo, hi);
  } catch (const std::exception&) {
    // Line-search failure near the optimum (round-off) is common; keep the better point.
    report.iterations = param.max_iterations;
  }
  if (!x.allFinite()) x = best;
  x = x.cwiseMax(lo).cwiseMin(hi);
  fx = f(x, grad);
  if (!(fx <= fbest)) {
    x = best;
    fx = f(x, grad);
  }
  report.objective = fx;
  report.projected_gradient = projected_gradient_norm(x, grad, lo, hi);
  report.converged = report.projected_gradient <= std::max(options.tolerance, 0.0) * 10.0;
  return report;
}

Result<BoxSolverReport> solve_box_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::VectorXd& x,
                                     const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const BoxSolverOptions& options) {
  if (auto e = check_box(x, lo, hi)) return *e;
  if (H.rows() != x.size() || H.cols() != x.size() || g.size() != x.size())
    return invalid("H, g and x differ in size");
  if (!H.allFinite() || !g.allFinite()) return invalid("H or g is not finite");
  auto f = [&](const Eigen::VectorXd& v, Eigen::VectorXd& grad) {
    grad.noalias() = H * v - g;
    return 0.5 * v.dot(H * v) - g.dot(v);
  };
  auto r = minimize_box(f, x, lo, hi, options);
  if (!r) return r.error();
  BoxSolverReport report = r.value();
  report.iterations += polish_qp(H, g, x, lo, hi, options.tolerance);
  const Eigen::VectorXd grad = H * x - g;
  report.objective = 0.5 * x.dot(H * x) - g.dot(x);
  report.projected_gradient = projected_gradient_norm(x, grad, lo, hi);
  report.converged = report.projected_gradient <= std::max(options.tolerance, 1e-14) * 10.0;
  return report;
}

}  // namespace persona::animation
