#include "pbm/stream.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace st::pbm {

Stream Stream::empty(const SizeClasses& c, std::size_t n_origins) {
  Stream s;
  s.mass = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(c.size()));
  s.fines_origin = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_origins), static_cast<Eigen::Index>(c.n_fines()));
  s.misplaced = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_origins), static_cast<Eigen::Index>(c.n_coarse()));
  return s;
}

Stream Stream::from_psd(const SizeClasses& c, std::size_t n_origins, double total, const Eigen::VectorXd& psd,
                        std::size_t origin, double temperature) {
  if (psd.size() != static_cast<Eigen::Index>(c.size())) throw std::invalid_argument("PSD has the wrong number of classes");
  if (origin >= n_origins) throw std::invalid_argument("origin index out of range");
  Stream s = empty(c, n_origins);
  s.mass = total * psd;
  s.temperature = temperature;
  const auto nf = static_cast<Eigen::Index>(c.n_fines());
  s.fines_origin.row(static_cast<Eigen::Index>(origin)) = s.mass.tail(nf).transpose();
  return s;
}

Eigen::VectorXd Stream::psd() const {
  const double t = total();
  if (t <= 0.0) return Eigen::VectorXd::Zero(mass.size());
  return mass / t;
}

void Stream::add(const Stream& o) {
  if (o.mass.size() != mass.size() || o.fines_origin.rows() != fines_origin.rows() || o.misplaced.rows() != misplaced.rows())
    throw std::invalid_argument("adding streams of different shapes");
  const double m1 = total(), m2 = o.total();
  if (m1 + m2 > 0.0) temperature = (m1 * temperature + m2 * o.temperature) / (m1 + m2);
  else temperature = o.temperature;
  mass += o.mass;
  fines_origin += o.fines_origin;
  misplaced += o.misplaced;
}

Stream Stream::scaled(double s) const {
  Stream r = *this;
  r.mass *= s;
  r.fines_origin *= s;
  r.misplaced *= s;
  return r;
}

void Stream::apply(const BreakageMatrix& b, const SizeClasses& c, std::size_t origin) {
  const auto nc = static_cast<Eigen::Index>(c.n_coarse());
  const auto nf = static_cast<Eigen::Index>(c.n_fines());
  const Eigen::MatrixXd& B = b.matrix();
  // fines made from coarse classes in this event
  const Eigen::VectorXd made = B.bottomLeftCorner(nf, nc) * mass.head(nc);
  // existing fines move within the fines classes (identity for the built-in breakage functions)
  fines_origin = fines_origin * B.bottomRightCorner(nf, nf).transpose();
  fines_origin.row(static_cast<Eigen::Index>(origin)) += made.transpose();
  // misplaced coarse that stays coarse keeps its mark; what broke into fines is the breaker's (above)
  misplaced = misplaced * B.topLeftCorner(nc, nc).transpose();
  mass = B * mass;
}

Eigen::VectorXd Stream::unmarked_coarse() const {
  return mass.head(misplaced.cols()) - misplaced.colwise().sum().transpose();
}

void Stream::mark_misplaced(std::size_t screen) {
  misplaced.row(static_cast<Eigen::Index>(screen)) += unmarked_coarse().transpose();
}

Stream Stream::split(const Eigen::VectorXd& to_first, const SizeClasses& c, Stream& rest) const {
  const auto nf = static_cast<Eigen::Index>(c.n_fines());
  const auto nc = static_cast<Eigen::Index>(c.n_coarse());
  Stream first = *this;
  first.mass = mass.cwiseProduct(to_first);
  rest = *this;
  rest.mass = mass - first.mass;  // exact complement
  const Eigen::VectorXd f = to_first.tail(nf);
  first.fines_origin = fines_origin * f.asDiagonal();
  rest.fines_origin = fines_origin - first.fines_origin;
  const Eigen::VectorXd g = to_first.head(nc);
  first.misplaced = misplaced * g.asDiagonal();
  rest.misplaced = misplaced - first.misplaced;
  return first;
}

double Stream::attribution_error(const SizeClasses& c) const {
  const auto nf = static_cast<Eigen::Index>(c.n_fines());
  const Eigen::VectorXd col = fines_origin.colwise().sum().transpose();
  double err = (col - mass.tail(nf)).cwiseAbs().maxCoeff();
  if (misplaced.size() > 0) {
    err = std::max(err, -misplaced.minCoeff());
    err = std::max(err, -unmarked_coarse().minCoeff());
  }
  return err;
}

}  // namespace st::pbm
