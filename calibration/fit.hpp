#pragma once
/// Least-squares tools of the material calibration: a bounded Levenberg-Marquardt solver for the
/// curve fits of chapter 6 (limited growth, logistic, Weibull, lognormal, exponentially modified
/// Gaussian), the coefficient of determination, and the constrained piecewise-linear regression of
/// the replacement probabilities (section 10.1) as a convex quadratic programme solved by an
/// active-set method: probabilities non-negative and summing to one at every energy.
#include <Eigen/Dense>
#include <functional>
#include <string>
#include <vector>

namespace st::calibration {

/// Result of a nonlinear least-squares fit.
struct LeastSquaresResult {
  Eigen::VectorXd params;   ///< best parameters (model units)
  double rss = 0.0;         ///< residual sum of squares
  int iterations = 0;       ///< Levenberg-Marquardt iterations of the best start
  bool converged = false;   ///< the best start met the convergence test
  /// Asymptotic standard errors sqrt(diag((J'J)^-1) rss / (n - p)); NaN for parameters that are
  /// fixed or at a bound, or when the problem is singular there (not identifiable from the data).
  Eigen::VectorXd std_errors;
};

using Residuals = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

/// Minimises |r(p)|^2 within lower <= p <= upper from each start; returns the best. Parameters whose
/// bounds coincide are held fixed. Non-finite residuals count as an infinitely bad point.
LeastSquaresResult least_squares(const Residuals& r, const std::vector<Eigen::VectorXd>& starts,
                                 const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, int max_iterations = 2000);

/// Coefficient of determination 1 - SS_res / SS_tot of predictions against observations.
double r_squared(const std::vector<double>& observed, const std::vector<double>& predicted);

/// A one-dimensional curve y = f(p, x) fitted to points, with its name, parameter names and R^2.
struct CurveFit {
  std::string model;                 ///< e.g. "logistic (eq. 6.6)"
  std::vector<std::string> names;    ///< parameter names, in the order of `values`
  std::vector<std::string> units;    ///< units of `values` as printed
  std::vector<double> values;        ///< fitted parameters (in the units of `units`)
  std::vector<double> errors;        ///< their standard errors (NaN: fixed, at a bound or not identifiable)
  double r2 = 0.0;                   ///< coefficient of determination
  std::size_t points = 0;            ///< number of fitted points
  bool converged = false;
  bool valid = false;                ///< false when there were too few points to fit
  std::string note;                  ///< why a fit is missing or doubtful
  double value(const std::string& name) const;
};

/// Model curves of chapter 6; parameters in SI.
double limited_growth(double e, double a, double b);                         ///< eq. 6.5 / 2.37
double logistic_curve(double e, double e0, double e_inf, double e_t, double p);  ///< eq. 6.6
/// Exponentially modified Gaussian peak of area `area`, centre `xc`, width `w` and decay `t0` [290].
double emg_peak(double e, double area, double xc, double w, double t0);

/// Piecewise-linear regression of K probability curves over energy with user-given knots:
/// minimises sum_i sum_k (p_k(E_i) - Y(i, k))^2 over the knot values V (knots x K) subject to
/// V >= 0 and sum_k V(j, k) = 1 at every knot, so p_k >= 0 and sum_k p_k = 1 at every energy.
/// Energies beyond the last knot use its values. `pinned_rows` are knot rows fixed to given values
/// (each a row of K values summing to one), e.g. the parent's own class at E = 0.
struct PiecewiseFit {
  std::vector<double> knots;   ///< [J/kg]
  Eigen::MatrixXd values;      ///< knots x K
  double rss = 0.0;
  int iterations = 0;
  Eigen::VectorXd at(double e) const;
};
PiecewiseFit piecewise_linear_simplex_fit(const std::vector<double>& knots, const std::vector<double>& energy,
                                          const Eigen::MatrixXd& y,
                                          const std::vector<std::pair<std::size_t, Eigen::VectorXd>>& pinned_rows = {});

/// Solves min 1/2 z'Hz - g'z subject to C z = d, z >= 0 and z_i = fixed values for `fixed` indices,
/// from a feasible start `z` (primal active-set method). Returns the iteration count.
int active_set_qp(const Eigen::MatrixXd& h, const Eigen::VectorXd& g, const Eigen::MatrixXd& c, const Eigen::VectorXd& d,
                  const std::vector<std::pair<Eigen::Index, double>>& fixed, Eigen::VectorXd& z);

}  // namespace st::calibration
