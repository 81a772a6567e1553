#pragma once
// Box-constrained minimisation for the blendshape coefficients b in [0, 1]^n (paper Sec. 4.3: gradient
// projection with a BFGS solver). Two entry points:
//  * minimize_box: any smooth objective with an analytic gradient, by L-BFGS-B (LBFGSpp).
//  * solve_box_qp: the quadratic 0.5 x^T H x - g^T x with H symmetric positive definite (the audio
//    energy, or the joint energy's Gauss-Newton model): L-BFGS-B, then projected-Newton steps on the
//    free variables until the KKT conditions hold, so the result is exact to round-off.
#include <functional>

#include <Eigen/Core>

#include "persona/core/error.h"

namespace persona::animation {

struct BoxSolverOptions {
  double tolerance = 1e-10;  // stop when the projected gradient's infinity norm is below this
  int max_iterations = 200;  // L-BFGS-B iterations
  int memory = 8;            // L-BFGS correction pairs
};

struct BoxSolverReport {
  int iterations = 0;        // L-BFGS-B iterations + Newton steps
  bool converged = false;    // projected gradient below tolerance
  double objective = 0.0;
  double projected_gradient = 0.0;  // infinity norm at the result
};

// f(x, grad) returns the objective and writes its gradient.
using BoxObjective = std::function<double(const Eigen::VectorXd& x, Eigen::VectorXd& grad)>;

// Minimises f over lo <= x <= hi starting from x (clamped into the box first); x holds the result.
// Errors: mismatched sizes, lo > hi, non-finite values (ErrorCode::invalid_argument).
Result<BoxSolverReport> minimize_box(const BoxObjective& f, Eigen::VectorXd& x, const Eigen::VectorXd& lo,
                                     const Eigen::VectorXd& hi, const BoxSolverOptions& options = {});

// Minimises 0.5 x^T H x - g^T x over lo <= x <= hi, warm-started from x.
Result<BoxSolverReport> solve_box_qp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, Eigen::VectorXd& x,
                                     const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                     const BoxSolverOptions& options = {});

// The infinity norm of the projected gradient (0 exactly at a KKT point of the box problem).
double projected_gradient_norm(const Eigen::VectorXd& x, const Eigen::VectorXd& grad, const Eigen::VectorXd& lo,
                               const Eigen::VectorXd& hi);

}  // namespace persona::animation
