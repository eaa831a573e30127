#pragma once
/// Particle factories built from code, and the registry that reads them from a scenario's YAML
/// (`factories: [...]`). A factory places particles at t = 0 and/or feeds them during the run, drawing
/// every random number from the run's seeded stream:
///
///     dem::MassFlowFactory::Options feed;
///     feed.templates = {scenario.template_index("40_feed")};
///     feed.fractions = {1.0};
///     feed.rate = 300.0 / 3.6;  // 300 t/h in kg/s
///     feed.lo = {0, -0.3, 0.5};
///     feed.hi = {0.2, 0.3, 0.6};
///     feed.velocity = {1.5, 0, 0};
///     scenario.factories.push_back(std::make_shared<dem::MassFlowFactory>(feed));
#include <memory>
#include <optional>
#include <functional>
#include <random>
#include <vector>

#include "core/registry.hpp"
#include "dem/system.hpp"

namespace st::dem {

/// Places particles into a system: once at the start (lattice, random box fill) and/or continuously
/// during the run (feeding a belt at a mass flow), drawing from seeded streams.
/// Progress of the placement at t = 0: particles placed so far and in all [-].
using PlacingProgress = std::function<void(long placed, long total)>;

class Factory {
 public:
  virtual ~Factory() = default;
  /// At t = 0; `progress` (may be empty) is told every few thousand particles.
  virtual void place(System&, std::mt19937&, const PlacingProgress& /*progress*/) const {}
  /// Every step of length `dt` [s]; `owed` is this factory's running mass balance [kg] (kept by the run
  /// and the checkpoint).
  virtual void feed(System&, std::mt19937&, double /*dt*/, double& /*owed*/) const {}
  /// What the factory will insert, for the size estimate before a run: particles at t = 0 per template
  /// index, and the mass flow fed during the run per template index [-, kg/s].
  struct Size {
    std::vector<std::pair<int, long>> placed;
    std::vector<std::pair<int, double>> fed;
  };
  virtual Size size() const = 0;
};

/// Particles on a simple cubic lattice, filled along x, then y, then z.
class LatticeFactory final : public Factory {
 public:
  struct Options {
    int tmpl = 0;                      ///< template index [-]
    long count = 1;                    ///< particles [-]
    Vec3 origin = Vec3::Zero();        ///< centre of the first particle [m]
    double spacing = 0.1;              ///< lattice pitch [m]
    long per_row = 1;                  ///< particles along x [-]
    long per_layer = 1;                ///< rows along y [-]
    Vec3 velocity = Vec3::Zero();      ///< initial velocity [m/s]
    Vec3 angular_velocity = Vec3::Zero();  ///< initial angular velocity [1/s]
    bool random_orientation = true;    ///< seeded random orientations (section 10.4)
  };
  explicit LatticeFactory(Options o);
  void place(System& sys, std::mt19937& rng, const PlacingProgress& progress) const override;
  Size size() const override { return {{{m_o.tmpl, m_o.count}}, {}}; }

 private:
  Options m_o;
};

/// Particles at seeded random non-overlapping positions (bounding spheres) in a box.
class BoxFillFactory final : public Factory {
 public:
  struct Options {
    int tmpl = 0;                      ///< template index [-]
    long count = 1;                    ///< particles [-]
    Vec3 lo = Vec3::Zero();            ///< lower corner [m]
    Vec3 hi = Vec3::Zero();            ///< upper corner [m]
    Vec3 velocity = Vec3::Zero();      ///< initial velocity [m/s]
    Vec3 angular_velocity = Vec3::Zero();  ///< initial angular velocity [1/s]
    bool random_orientation = true;    ///< seeded random orientations
  };
  /// `where`: the YAML node a "no room" error is located at (none: std::runtime_error).
  explicit BoxFillFactory(Options o, std::optional<core::ConfigNode> where = std::nullopt);
  /// Rejection sampling against a hash grid of the particles already present: O(1) per attempt.
  void place(System& sys, std::mt19937& rng, const PlacingProgress& progress) const override;
  Size size() const override { return {{{m_o.tmpl, m_o.count}}, {}}; }

 private:
  Options m_o;
  std::optional<core::ConfigNode> m_where;
};

/// Feeds particles at a mass flow with a PSD given as mass fractions per template: the next template is
/// drawn with probability proportional to fraction / particle mass (so masses follow the PSD), and
/// inserted at a random free place of the inlet box when the mass owed covers it.
class MassFlowFactory final : public Factory {
 public:
  struct Options {
    std::vector<int> templates;        ///< template indices [-]
    std::vector<double> fractions;     ///< mass fraction per template (normalised by the factory) [-]
    double rate = 0.0;                 ///< mass flow [kg/s]
    Vec3 lo = Vec3::Zero();            ///< inlet box, lower corner [m]
    Vec3 hi = Vec3::Zero();            ///< inlet box, upper corner [m]
    Vec3 velocity = Vec3::Zero();      ///< velocity of inserted particles [m/s]
    Vec3 angular_velocity = Vec3::Zero();  ///< angular velocity of inserted particles [1/s]
    bool random_orientation = true;    ///< seeded random orientations
  };
  /// std::invalid_argument for mismatched lists, negative fractions or no positive one.
  explicit MassFlowFactory(Options o);
  void feed(System& sys, std::mt19937& rng, double dt, double& owed) const override;
  Size size() const override {
    Size s;
    for (std::size_t k = 0; k < m_o.templates.size(); ++k) s.fed.emplace_back(m_o.templates[k], m_o.rate * m_o.fractions[k]);
    return s;
  }

 private:
  Options m_o;
};

/// Bodies listed one by one, each with its own pose and motion (impact benchmarks, set-ups from a script).
class BodiesFactory final : public Factory {
 public:
  struct Body {
    int tmpl = 0;                          ///< template index [-]
    Vec3 position = Vec3::Zero();          ///< centre of mass [m]
    Quat orientation = Quat::Identity();   ///< body to world
    Vec3 velocity = Vec3::Zero();          ///< [m/s]
    Vec3 angular_velocity = Vec3::Zero();  ///< [1/s]
  };
  explicit BodiesFactory(std::vector<Body> bodies) : m_bodies(std::move(bodies)) {}
  void place(System& sys, std::mt19937& rng, const PlacingProgress& progress) const override;
  Size size() const override;

 private:
  std::vector<Body> m_bodies;
};

struct Scenario;
/// The registered factory types; a factory names its templates, so it reads them from the scenario.
using FactoryRegistry = core::Registry<Factory, const Scenario&>;
const FactoryRegistry& factory_types();

}  // namespace st::dem
