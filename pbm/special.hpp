#pragma once
/// Special functions the breakage models need.
namespace st::pbm {
/// Regularised incomplete beta function I_x(a, b), a, b > 0, 0 <= x <= 1 (continued fraction, Lentz).
double incomplete_beta(double x, double a, double b);
}  // namespace st::pbm
