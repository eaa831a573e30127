#pragma once
/// The return-fines forecast of a steady state: per unit mass flows, fines made and returned, PSD;
/// plant totals with cost and energy; and the writers for the console, CSV, JSON and HTML/SVG.
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "plant/flowsheet.hpp"
#include "plant/transfer.hpp"

namespace st::plant {

struct UnitForecast {
  std::string name, type;
  double inflow = 0.0;          ///< [kg/s]
  double outflow = 0.0;         ///< all outlets [kg/s]
  double fines_made = 0.0;      ///< fines this unit made (or, for a source, brought) [kg/s]
  double fines_returned = 0.0;  ///< of those, reaching a return-fines sink [kg/s]
  double coarse_returned = 0.0; ///< coarse material reaching a return-fines sink that this screen misplaced into
                                ///< its undersize (a sink: coarse that reached it unscreened) [kg/s]
  std::vector<double> psd;      ///< mass fractions of the first outlet (inlet for sinks)
  std::vector<std::pair<std::string, std::string>> details;
  std::optional<ImpactSpectrum> spectrum;  ///< the impacts behind a DEM matrix, by part, class and E_cs
};

/// A two-sided interval of a forecast figure (a percentile bootstrap interval).
struct Interval {
  double lo = 0.0;  ///< lower end, in the figure's unit
  double hi = 0.0;  ///< upper end, in the figure's unit
};

/// The forecast's uncertainty from its estimated (DEM) matrices: the flowsheet solved again with every
/// uncertain matrix replaced by a bootstrap draw of its fed particles (pbm::ParticleOutcomes), so the
/// entries of a column move together and every unit downstream sees the same draw; the intervals are
/// the draws' percentiles. No independence between entries, units or figures is assumed.
struct ForecastIntervals {
  int samples = 0;                   ///< bootstrap draws [-]
  double level = 0.95;               ///< coverage of the intervals [-]
  std::uint32_t seed = 1;            ///< of the draws [-]
  std::vector<std::string> sources;  ///< the units whose matrices were resampled
  Interval return_fines;             ///< [kg/s]
  Interval degradation_fines;        ///< [kg/s]
  Interval fines_charged;            ///< [kg/s]
  Interval cost_per_year;            ///< [EUR/a]
  Interval energy_per_year;          ///< [J/a]
  std::vector<Interval> fines_made;  ///< per unit, as Forecast::units [kg/s]
  std::vector<Interval> returned;    ///< per unit: fines and misplaced coarse reaching the sinks [kg/s]
  std::vector<double> return_fines_draws;             ///< every draw's return fines, in draw order [kg/s]
  std::vector<std::vector<double>> fines_made_draws;  ///< per unit, every draw's fines made [kg/s]
};

/// The `level` interval of draws by their percentiles (linear between order statistics).
Interval percentile_interval(std::vector<double> draws, double level);

struct Forecast {
  std::string name;
  std::vector<std::string> class_labels;
  std::vector<UnitForecast> units;
  double produced = 0.0;        ///< sinter from the sources [kg/s]
  double charged = 0.0;         ///< charged into blast furnaces [kg/s]
  double return_fines = 0.0;    ///< reaching return-fines sinks [kg/s]
  double fines_charged = 0.0;   ///< fines in the charged sinter [kg/s]
  double spilled = 0.0;         ///< bunker overflows [kg/s]
  double degradation_fines = 0.0;  ///< fines made along the path, not brought by the sources [kg/s]
  double mass_balance_error = 0.0; ///< |produced - charged - return_fines - spilled| / produced [-]
  double cost_per_year = 0.0;      ///< [EUR/a]
  double energy_per_year = 0.0;    ///< [J/a]
  int iterations = 0;              ///< sweeps of the steady solver
  double residual = 0.0;           ///< last relative change of the tear streams [-]
  std::string solver;              ///< tear-stream method of the steady solver
  int coupling_iterations = 1;     ///< solves of the two-way coupling (SteadyState) [-]
  double coupling_drift = 0.0;     ///< largest inflow drift of an inflow-dependent matrix at the end [-]
  std::string coupling_node;       ///< where
  bool coupling_converged = true;  ///< within every tolerance
  bool inflow_dependent = false;   ///< some matrix depends on its inflow (DEM)
  std::vector<double> charged_psd; ///< mass fractions charged to the blast furnaces [-]
  std::optional<ForecastIntervals> intervals;  ///< when some matrix is an estimate (DEM) and samples > 0
};

Forecast make_forecast(const Flowsheet& fs, const SteadyState& s);
/// Adds the intervals to `f` (the forecast of fs's steady state): fs is solved `options.samples` times
/// with bootstrap draws of every uncertain matrix source, then restored. Nothing happens when no source is
/// uncertain or samples is 0.
void add_intervals(Flowsheet& fs, Forecast& f, const IntervalOptions& options);

void print_forecast(std::ostream& out, const Forecast& f);
void write_forecast_csv(const std::string& path, const Forecast& f);
void write_streams_csv(const std::string& path, const Flowsheet& fs, const SteadyState& s);
void write_forecast_json(const std::string& path, const Forecast& f);
void write_forecast_html(const std::string& path, const Forecast& f);
/// Side-by-side table of several forecasts (sintertwin compare).
void print_comparison(std::ostream& out, const std::vector<std::string>& labels, const std::vector<Forecast>& fs);

}  // namespace st::plant
