#include "study/study.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>
#include <sstream>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/hdf5.hpp"
#include "core/text.hpp"
#include "plant/compare.hpp"
#include "plant/flowsheet.hpp"
#include "plant/forecast.hpp"

namespace st::study {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Student t quantile of 0.975 with `df` degrees of freedom (the 95 % interval of a mean).
double t975(int df) {
  static const double table[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                                 2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                                 2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  if (df < 1) return kNaN;
  if (df <= 30) return table[df - 1];
  return 1.959963984540054 + 2.4 / df;  // within 0.003 of the quantile beyond 30
}

std::string flow_yaml(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

std::vector<std::string> string_list(const core::ConfigNode& n, const std::string& what) {
  std::vector<std::string> out;
  if (!n.defined()) return out;
  n.require_list("a list of " + what);
  for (const core::ConfigNode& e : n.elements()) {
    const std::string s = e.scalar(what);
    if (s.find('=') == std::string::npos || s.find('.') == std::string::npos || s.find('.') > s.find('='))
      e.fail("an override unit.key=value", "'" + s + "'");
    out.push_back(s);
  }
  return out;
}

std::string pct(double v, int digits = 2) { return fmt::format("{:.{}f} %", 100.0 * v, digits); }

std::string machine_text() {
  std::string cpu;
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return fmt::format("{} cores{}", std::thread::hardware_concurrency(), cpu.empty() ? "" : ", " + cpu);
}

const OptionResult* find_option(const StudyResult& r, const std::string& label) {
  for (const OptionResult& o : r.options)
    if (o.label == label) return &o;
  return nullptr;
}

std::vector<std::string> split_labels(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string t; std::getline(ss, t, ',');) {
    t.erase(0, t.find_first_not_of(' '));
    t.erase(t.find_last_not_of(' ') + 1);
    if (!t.empty()) out.push_back(t);
  }
  return out;
}

/// Agreement of a number with ours: inside our 95 % interval widened by the check's tolerance.
/// `null`: the figure of no effect (0 for a difference, 1 for a ratio; NaN: none): an interval that holds
/// both the thesis's figure and no effect cannot tell them apart.
void judge(CheckResult& c, double ours, double half, double theirs, double tolerance, double null, bool fraction) {
  auto show = [fraction](double v) { return fraction ? pct(v, 3) : fmt::format("{:.3g}", v); };
  if (!std::isfinite(ours) || !std::isfinite(half)) {
    c.verdict = "not compared";
    c.why = "our figure is undefined (too few replicates or no fines made by the baseline)";
    return;
  }
  const double miss = std::abs(ours - theirs);
  if (miss <= half + tolerance && std::isfinite(null) && theirs != null && std::abs(ours - null) <= half) {
    c.verdict = "inconclusive";
    c.why = fmt::format("our 95 % interval {} +- {} holds the thesis's {} and also {} (no effect): more replicates or particles needed",
                        show(ours), show(half), show(theirs), show(null));
    return;
  }
  if (miss <= half + tolerance && !std::isfinite(null) && half > std::max(std::abs(theirs), tolerance)) {
    c.verdict = "inconclusive";
    c.why = fmt::format("our 95 % half width {} is wider than the thesis's figure {}: more replicates or particles needed", show(half),
                        show(std::abs(theirs)));
    return;
  }
  c.verdict = miss <= half + tolerance ? "agrees" : "disagrees";
  c.why = fmt::format("|ours - thesis| = {}, against our 95 % half width {} + tolerance {}", show(miss), show(half), show(tolerance));
}

/// The plant's return fines of an option with its 95 % interval, in t/h.
std::string return_fines_text(const OptionResult& o) {
  return o.return_fines95 ? fmt::format("{:.3f} [{:.3f}, {:.3f}]", 3.6 * o.return_fines, 3.6 * o.return_fines95->first, 3.6 * o.return_fines95->second)
                          : fmt::format("{:.3f}", 3.6 * o.return_fines);
}
/// An option's return fines against the baseline with the interval of paired draws, in t/h.
std::string difference_text(const OptionResult& o) {
  return fmt::format("{:+.3f}", 3.6 * o.return_fines_difference) +
         (o.return_fines_difference95
              ? fmt::format(" [{:+.3f}, {:+.3f}]", 3.6 * o.return_fines_difference95->first, 3.6 * o.return_fines_difference95->second)
              : std::string());
}

/// An option's overrides of the flowsheet: the node's matrix first (so that later ones may change its
/// keys: `node.matrix.particles=30`), then the study's, then the option's.
std::vector<std::string> option_sets(const StudyDefinition& s, const StudyOption& o) {
  std::vector<std::string> sets{o.unit + ".matrix=" + s.matrix};
  sets.insert(sets.end(), s.sets.begin(), s.sets.end());
  sets.insert(sets.end(), o.sets.begin(), o.sets.end());
  return sets;
}

/// The ratio of two options' figures with the 95 % half width of the delta method (replicate standard
/// errors); not compared when the baseline's interval reaches zero (the ratio is then unbounded).
CheckResult ratio_check(const ReferenceCheck& c, const Spread& a, const Spread& b, const std::string& what) {
  CheckResult out{c, "", fmt::format("{:.2f}", c.value), "", ""};
  const double hb = b.half_width95();
  if (!(b.mean > 0.0) || !(hb < b.mean)) {
    out.ours = fmt::format("undetermined ({} of {}: {} +- {})", what, c.baseline, pct(b.mean, 3), std::isfinite(hb) ? pct(hb, 3) : "?");
    out.verdict = "not compared";
    out.why = fmt::format("the {} of {} are not distinguishable from zero (95 % interval), so their ratio is unbounded", what, c.baseline);
    return out;
  }
  const double ratio = a.mean / b.mean;
  const double ra = a.mean != 0.0 ? a.standard_error() / a.mean : 0.0;
  const double rb = b.standard_error() / b.mean;
  const double half = t975(std::min(a.n, b.n) - 1) * std::abs(ratio) * std::sqrt(ra * ra + rb * rb);
  out.ours = fmt::format("{:.2f} +- {:.2f}", ratio, half);
  judge(out, ratio, half, c.value, c.tolerance, 1.0, false);
  return out;
}

/// The 95 % half width of the difference of two options' means (replicate standard errors, Student t).
double difference_half_width(const Spread& a, const Spread& b) {
  return t975(std::min(a.n, b.n) - 1) * std::hypot(a.standard_error(), b.standard_error());
}

/// The option with the least of a figure against the thesis's labels: agrees when it is one of them and
/// the next option is apart from it beyond the 95 % interval of their difference, disagrees when another
/// option is lowest beyond that interval, inconclusive otherwise.
CheckResult lowest_check(const StudyResult& r, const ReferenceCheck& c, const std::function<const Spread&(const OptionResult&)>& of,
                         const std::string& what) {
  CheckResult out{c, "", c.expected, "", ""};
  std::size_t k = 0;
  for (std::size_t i = 1; i < r.options.size(); ++i)
    if (of(r.options[i]).mean < of(r.options[k]).mean) k = i;
  const OptionResult& low = r.options[k];
  out.ours = fmt::format("{} ({})", low.label, pct(of(low).mean, 3));
  const std::vector<std::string> want = split_labels(c.expected);
  const bool hit = std::find(want.begin(), want.end(), low.label) != want.end();
  // the nearest rival: the next lowest option outside the thesis's labels (a hit), or the thesis's best (a miss)
  const OptionResult* rival = nullptr;
  for (const OptionResult& o : r.options) {
    const bool wanted = std::find(want.begin(), want.end(), o.label) != want.end();
    if (&o == &low || wanted != !hit) continue;
    if (!rival || of(o).mean < of(*rival).mean) rival = &o;
  }
  if (!rival) {
    out.verdict = hit ? "agrees" : "disagrees";
    out.why = fmt::format("{} has the least {}", low.label, what);
    return out;
  }
  const double gap = of(*rival).mean - of(low).mean, half = difference_half_width(of(*rival), of(low));
  const bool apart = std::isfinite(half) && gap > half;
  out.verdict = apart ? (hit ? "agrees" : "disagrees") : "inconclusive";
  out.why = fmt::format("{} has the least {}; {} has {} more, against a 95 % half width of {} for that difference", low.label, what, rival->label,
                        pct(gap, 3), std::isfinite(half) ? pct(half, 3) : std::string("undefined"));
  return out;
}

}  // namespace

double Spread::standard_error() const { return n >= 1 ? sd / std::sqrt(static_cast<double>(n)) : kNaN; }
double Spread::half_width95() const { return n >= 2 ? t975(n - 1) * standard_error() : kNaN; }

Spread spread_of(const std::vector<double>& v) {
  Spread s;
  s.n = static_cast<int>(v.size());
  if (v.empty()) return s;
  s.mean = std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
  double ss = 0.0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// ---------------------------------------------------------------------------------------------------------
// the study file

const core::Schema& StudyDefinition::schema() {
  static const core::Schema s =
      core::Schema("study", "a validation or application study: one transfer point of a flowsheet under several options, by DEM replicates")
          .text("title", std::nullopt, "what is studied, one line")
          .text("sections", "", "the thesis's sections it follows")
          .text("description", "", "what is simulated and why, and the simplifications made")
          .text("discussion", "", "what the results mean and the likely reasons where they disagree with the thesis (the validation page)")
          .text("flowsheet", std::nullopt, "the flowsheet (relative to the study file)")
          .text("node", std::nullopt, "the transfer point studied (its matrix is built by the DEM in every option)")
          .integer("replicates", 3, 1, 100, "independent DEM runs (seeds) per option; figures are their mean and spread")
          .integer("seed", 1, 0, 4294967295L, "seed of the first replicate (replicate r: seed + r)")
          .node("matrix", false,
                "the node's DEM matrix keys (as a transfer unit's `matrix: {source: dem, ...}`); replicates, seed and a single "
                "round (precision 0) are the study's")
          .node("set", false, "overrides of the flowsheet common to every option: a list of unit.key=value")
          .node("options", true, "the options compared: a list of {label, set: [unit.key=value, ...], doc}")
          .text("baseline", "", "the option that ratios and differences refer to (default: the first)")
          .flag("analytic", false,
                "also resolve the node by the analytic model (the material's breakage function at the device's impacts) and put it "
                "beside the DEM's, with the convergence of the cumulative mean towards it")
          .text("reference", "", "the file of the thesis's statements (relative to the study file); empty: none")
          .text("reference_key", "", "the study's entry in the reference file (default: the study file's stem)");
  return s;
}

const core::Schema& StudyDefinition::option_schema() {
  static const core::Schema s = core::Schema("study option", "one option of a study")
                                    .text("label", std::nullopt, "name of the option (tables, plots, the reference's checks)")
                                    .node("set", false, "overrides of the flowsheet: a list of unit.key=value")
                                    .text("node", "", "the transfer point this option changes and is measured at (default: the study's); "
                                                      "a plant study compares options at several points by the plant's return fines")
                                    .text("doc", "", "one line");
  return s;
}

const core::Schema& StudyDefinition::check_schema() {
  static const core::Schema s =
      core::Schema("reference check", "a statement of the thesis that a study checks (an entry of a reference file's `checks`)")
          .text("kind", std::nullopt, "the kind of check (see the list of check kinds)")
          .text("option", "", "the option it is about (label)")
          .text("baseline", "", "the option it compares with (default: the study's baseline)")
          .node("value", false, "the thesis's number (a ratio, or a mass fraction that may carry %)")
          .node("tolerance", false, "what counts as agreement beyond our 95 % interval, in the value's unit (default 0)")
          .text("expected", "", "the thesis's answer as option labels, comma separated (lowest_fines, largest_power)")
          .text("text", std::nullopt, "the thesis's words")
          .text("source", "", "section, table or figure")
          .text("compared", "", "for statements not compared by number: why, and what is shown instead");
  return s;
}

StudyDefinition StudyDefinition::load(const std::string& path, const std::vector<std::string>& overrides,
                                      const std::vector<std::string>& matrix_keys) {
  const core::ConfigNode root = core::load_yaml_file(path);
  root.require_map("a study: a map of keys (see `sintertwin schema study`)");
  const core::Params p = core::read_params(root, schema());
  StudyDefinition s;
  s.file = path;
  s.name = fs::path(path).stem().string();
  s.title = p.text("title");
  s.sections = p.text("sections");
  s.description = p.text("description");
  s.discussion = p.text("discussion");
  s.flowsheet = core::resolve_path(path, p.text("flowsheet"));
  if (!fs::is_regular_file(s.flowsheet)) p.node("flowsheet").fail("a readable flowsheet file", "'" + s.flowsheet + "'");
  s.node = p.text("node");
  s.replicates = static_cast<int>(p.integer("replicates"));
  s.seed = static_cast<std::uint32_t>(p.integer("seed"));
  // the node's matrix: the user's DEM keys, with the study's replicates, seed and one round
  YAML::Node m(YAML::NodeType::Map);
  if (p.given("matrix")) {
    const core::ConfigNode& mn = p.node("matrix");
    if (mn.is_scalar()) {
      if (mn.scalar() != "dem") mn.fail("dem, or a map of the dem source's keys");
    } else {
      mn.require_map("a map of the dem source's keys");
      for (const auto& [k, v] : mn.entries()) {
        const std::string key = k.scalar();
        if (key == "replicates" || key == "seed" || key == "precision" || key == "max_particles")
          k.fail("a key of the dem source other than replicates, seed, precision and max_particles (the study sets them)", "'" + key + "'");
        if (key == "source" && v.scalar() != "dem") v.fail("dem (a study resolves its node by the DEM)");
      }
      m = YAML::Clone(mn.yaml());
    }
  }
  for (const std::string& kv : matrix_keys) {
    const auto eq = kv.find('=');
    const std::string key = eq == std::string::npos ? std::string() : kv.substr(0, eq);
    if (key.empty() || key.find_first_of(" .{}[]:") != std::string::npos)
      throw core::ConfigError(core::Location{"--matrix", 0, 0}, kv, "key=value (a key of the dem source)", "'" + kv + "'");
    if (key == "replicates" || key == "seed" || key == "precision" || key == "max_particles" || key == "source")
      throw core::ConfigError(core::Location{"--matrix", 0, 0}, kv, "a key of the dem source other than source, replicates, seed, precision and max_particles",
                              "'" + key + "'");
    m[key] = YAML::Load(kv.substr(eq + 1));
  }
  m["source"] = "dem";
  m["replicates"] = s.replicates;
  m["seed"] = s.seed;
  m["precision"] = 0;
  s.matrix = flow_yaml(m);
  s.sets = string_list(p.node("set"), "overrides");
  for (const std::string& o : overrides) s.sets.push_back(o);
  const core::ConfigNode& on = p.node("options");
  on.require_list("a list of options, each {label, set: [...]}");
  if (on.size() < 1) on.fail("at least one option", "an empty list");
  std::set<std::string> labels;
  for (const core::ConfigNode& e : on.elements()) {
    e.require_map("an option: {label, set: [unit.key=value, ...], doc}");
    const core::Params q = core::read_params(e, option_schema());
    StudyOption o;
    o.label = q.text("label");
    o.doc = q.text("doc");
    o.sets = string_list(q.node("set"), "overrides");
    o.unit = q.text("node").empty() ? s.node : q.text("node");
    o.node = e;
    if (!labels.insert(o.label).second) q.node("label").fail("a label no other option has", "'" + o.label + "' twice");
    s.options.push_back(std::move(o));
  }
  s.baseline = p.text("baseline").empty() ? s.options.front().label : p.text("baseline");
  s.analytic = p.flag("analytic");
  if (!labels.count(s.baseline)) p.node("baseline").fail("the label of an option", "'" + s.baseline + "'");
  // the nodes are transfer points of the flowsheet, and every option's flowsheet loads: errors before any DEM run
  {
    const plant::Flowsheet f = plant::Flowsheet::load(s.flowsheet);
    std::string transfers;
    for (const auto& u : f.units())
      if (u->type() == "transfer") transfers += (transfers.empty() ? "'" : ", '") + u->name() + "'";
    auto is_transfer = [&](const std::string& n) {
      for (const auto& u : f.units())
        if (u->name() == n && u->type() == "transfer") return true;
      return false;
    };
    const std::string expected = fmt::format("a transfer unit of the flowsheet ({})", transfers.empty() ? "it has none" : transfers);
    if (!is_transfer(s.node)) p.node("node").fail(expected, "'" + s.node + "'");
    for (const StudyOption& o : s.options)
      if (!is_transfer(o.unit)) o.node.child("node").fail(expected, "'" + o.unit + "'");
  }
  for (const StudyOption& o : s.options) {
    const std::vector<std::string> sets = option_sets(s, o);
    (void)plant::Flowsheet::load(s.flowsheet, sets, "study option '" + o.label + "':");
  }
  // the reference
  if (!p.text("reference").empty()) {
    s.reference_file = core::resolve_path(path, p.text("reference"));
    if (!fs::is_regular_file(s.reference_file)) p.node("reference").fail("a readable reference file", "'" + s.reference_file + "'");
    s.reference_key = p.text("reference_key").empty() ? s.name : p.text("reference_key");
    const core::ConfigNode ref = core::load_yaml_file(s.reference_file);
    ref.require_map("a map of studies, each {source, compared, checks}");
    const core::ConfigNode entry = ref.child(s.reference_key);
    if (!entry.defined()) (p.given("reference_key") ? p.node("reference_key") : p.node("reference")).fail(
        "a study entry of the reference file", "no entry '" + s.reference_key + "' in " + s.reference_file);
    entry.require_map("a study entry: {source, compared, checks}");
    core::reject_unknown_keys(entry, {"source", "compared", "checks"});
    if (entry.child("source").defined()) s.reference_source = entry.child("source").scalar();
    if (entry.child("compared").defined()) s.comparison_note = entry.child("compared").scalar();
    const core::ConfigNode checks = entry.child("checks");
    if (checks.defined()) {
      checks.require_list("a list of checks");
      for (const core::ConfigNode& e : checks.elements()) {
        e.require_map("a check: {kind, option, baseline, value, tolerance, expected, text, source}");
        const core::Params q = core::read_params(e, check_schema());
        ReferenceCheck c;
        c.kind = q.text("kind");
        c.option = q.text("option");
        c.baseline = q.text("baseline").empty() ? s.baseline : q.text("baseline");
        c.expected = q.text("expected");
        c.text = q.text("text");
        c.source = q.text("source");
        c.node = e;
        if (q.given("value")) c.value = core::read_quantity(q.node("value"), "fraction", "");
        if (q.given("tolerance")) c.tolerance = core::read_quantity(q.node("tolerance"), "fraction", "");
        std::vector<std::string> kinds;
        bool known = false;
        for (const CheckKind& k : check_kinds()) kinds.push_back(k.name), known = known || k.name == c.kind;
        if (!known) q.node("kind").fail("one of: " + fmt::format("{}", fmt::join(kinds, ", ")), "'" + c.kind + "'");
        for (const std::string* l : {&c.option, &c.baseline})
          if (!l->empty() && !labels.count(*l)) q.node(l == &c.option ? "option" : "baseline").fail("the label of an option of the study", "'" + *l + "'");
        for (const std::string& l : split_labels(c.expected))
          if (!labels.count(l)) q.node("expected").fail("labels of options of the study", "'" + l + "'");
        const bool numeric = c.kind == "fines_ratio" || c.kind == "breakage_ratio" || c.kind == "fines_difference" || c.kind == "fines_increase";
        if (c.kind == "analytic_fines" && !s.analytic) e.fail("a study with 'analytic: true' (an analytic_fines check compares with it)");
        if (c.kind == "converged_by" && (c.option.empty() || !std::isfinite(c.value)))
          e.fail("an 'option' and a 'value' (a converged_by check: the option and the thesis's particle count)");
        if (c.kind == "analytic_fines" && c.option.empty()) e.fail("an 'option' (an analytic_fines check is about one option)");
        if (numeric && !std::isfinite(c.value)) e.fail(fmt::format("a 'value' (a {} check compares a number)", c.kind));
        if (numeric && c.option.empty()) e.fail(fmt::format("an 'option' (a {} check is about one option)", c.kind));
        if ((c.kind == "lowest_fines" || c.kind == "lowest_breakage" || c.kind == "largest_power") && c.expected.empty())
          e.fail(fmt::format("'expected': the option labels the thesis found ({})", c.kind));
        c.compared = q.text("compared");
        s.checks.push_back(std::move(c));
      }
    }
  }
  return s;
}

void StudyDefinition::select(const std::vector<std::string>& keep) {
  if (keep.empty()) return;
  std::vector<StudyOption> chosen;
  for (const std::string& l : keep) {
    auto it = std::find_if(options.begin(), options.end(), [&](const StudyOption& o) { return o.label == l; });
    if (it == options.end()) {
      std::string all;
      for (const StudyOption& o : options) all += (all.empty() ? "'" : ", '") + o.label + "'";
      throw std::invalid_argument(fmt::format("--options: '{}' is not an option of {} (its options: {})", l, file, all));
    }
    chosen.push_back(*it);
  }
  options = std::move(chosen);
  auto has = [&](const std::string& l) {
    return l.empty() || std::any_of(options.begin(), options.end(), [&](const StudyOption& o) { return o.label == l; });
  };
  if (!has(baseline)) baseline = options.front().label;
  std::vector<ReferenceCheck> kept;
  for (const ReferenceCheck& c : checks) {
    const bool ranking = c.kind == "lowest_fines" || c.kind == "lowest_breakage" || c.kind == "largest_power";
    if (ranking || !has(c.option) || !has(c.baseline)) {
      ++dropped_checks;
      continue;
    }
    kept.push_back(c);
  }
  checks = std::move(kept);
}

// ---------------------------------------------------------------------------------------------------------
// the checks

const std::vector<CheckKind>& check_kinds() {
  static const std::vector<CheckKind> kinds = {
      {"fines_ratio", "fines made by 'option' over those made by 'baseline' (value: the thesis's ratio)",
       [](const StudyResult& r, const ReferenceCheck& c) { return ratio_check(c, find_option(r, c.option)->fines, find_option(r, c.baseline)->fines, "fines"); }},
      {"breakage_ratio", "mass broken out of its class by 'option' over that by 'baseline' (value: the thesis's ratio)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         return ratio_check(c, find_option(r, c.option)->broken, find_option(r, c.baseline)->broken, "broken mass");
       }},
      {"fines_difference", "fines made by 'option' minus those made by 'baseline', as a mass fraction of the feed (value may carry %)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         CheckResult out{c, "", pct(c.value), "", ""};
         const OptionResult& a = *find_option(r, c.option);
         const OptionResult& b = *find_option(r, c.baseline);
         const double d = a.fines.mean - b.fines.mean;
         const double half = difference_half_width(a.fines, b.fines);
         out.ours = fmt::format("{} +- {}", pct(d), pct(half));
         judge(out, d, half, c.value, c.tolerance, 0.0, true);
         return out;
       }},
      {"fines_increase", "fines made by 'option' as a mass fraction of the feed (value may carry %)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         CheckResult out{c, "", pct(c.value), "", ""};
         const OptionResult& a = *find_option(r, c.option);
         const double half = a.fines.half_width95();
         out.ours = fmt::format("{} +- {}", pct(a.fines.mean), pct(half));
         judge(out, a.fines.mean, half, c.value, c.tolerance, 0.0, true);
         return out;
       }},
      {"analytic_fines", "fines made by 'option' against the analytic model's for the same inflow (the material's breakage function at the "
                         "device's impacts, i.e. the impact tests' table; needs 'analytic: true')",
       [](const StudyResult& r, const ReferenceCheck& c) {
         const OptionResult& a = *find_option(r, c.option);
         CheckResult out{c, "", "", "", ""};
         if (!std::isfinite(a.analytic_fines)) {
           out.ours = pct(a.fines.mean, 3);
           out.verdict = "not compared";
           out.why = a.analytic_note.empty() ? "no analytic model for this option" : a.analytic_note;
           return out;
         }
         out.theirs = pct(a.analytic_fines, 3) + " (analytic)";
         const double half = a.fines.half_width95();
         out.ours = fmt::format("{} +- {}", pct(a.fines.mean, 3), pct(half, 3));
         judge(out, a.fines.mean, half, a.analytic_fines, c.tolerance, kNaN, true);
         return out;
       }},
      {"converged_by", "the particles after which the cumulative mean PSD of 'option' stays within 'tolerance' (%^2, summed squared "
                       "deviation over the classes, default 1) of its final mean (value: the thesis's particle count)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         const OptionResult& a = *find_option(r, c.option);
         const double limit = c.tolerance > 0.0 ? c.tolerance : 1.0;
         CheckResult out{c, "", fmt::format("{:.0f} particles", c.value), "", ""};
         std::size_t from = a.convergence_particles.empty() ? 0 : a.convergence_particles.back();
         for (std::size_t k = a.convergence_particles.size(); k-- > 0;) {
           if (a.convergence_to_final[k] > limit) break;
           from = a.convergence_particles[k];
         }
         out.ours = fmt::format("{} particles (of {})", from, a.convergence_particles.empty() ? 0 : a.convergence_particles.back());
         if (a.convergence_particles.size() < 3) {
           out.verdict = "not compared";
           out.why = "fewer than three replicates";
           return out;
         }
         // settled only in the last fifth of the sample: the final mean itself is not known well enough to tell
         const bool late = static_cast<double>(from) > 0.8 * static_cast<double>(a.convergence_particles.back());
         out.verdict = late ? "inconclusive" : (static_cast<double>(from) <= c.value ? "agrees" : "disagrees");
         out.why = late ? fmt::format("the cumulative mean comes within {:.3g} %^2 of the final mean only in the last fifth of the sample "
                                      "({} particles): more replicates needed to tell",
                                      limit, from)
                        : fmt::format("within {:.3g} %^2 of the final mean from {} particles on", limit, from);
         return out;
       }},
      {"lowest_fines", "the option that makes the least fines (expected: the thesis's, comma separated)",
       [](const StudyResult& r, const ReferenceCheck& c) { return lowest_check(r, c, [](const OptionResult& o) -> const Spread& { return o.fines; }, "fines"); }},
      {"lowest_breakage", "the option that breaks the least mass out of its class (expected: the thesis's, comma separated)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         return lowest_check(r, c, [](const OptionResult& o) -> const Spread& { return o.broken; }, "broken mass");
       }},
      {"largest_power", "the option whose rotating wall gives the most power output, peak smoothed torque times speed as section 12.4.4 "
                        "(expected: the thesis's, comma separated)",
       [](const StudyResult& r, const ReferenceCheck& c) {
         CheckResult out{c, "", c.expected, "", ""};
         const OptionResult* best = nullptr;
         for (const OptionResult& o : r.options)
           if (o.power_peak && (!best || o.power_peak->mean > best->power_peak->mean)) best = &o;
         if (!best) {
           out.ours = "no rotating wall";
           out.verdict = "not compared";
           out.why = "no option has a rotating wall";
           return out;
         }
         out.ours = fmt::format("{} ({:.1f} W)", best->label, best->power_peak->mean);
         const std::vector<std::string> want = split_labels(c.expected);
         const bool hit = std::find(want.begin(), want.end(), best->label) != want.end();
         out.verdict = hit ? "agrees" : "disagrees";
         out.why = hit ? best->label + " takes the most power" : best->label + " takes the most power, not " + c.expected;
         return out;
       }},
      {"statement", "a statement the study cannot compare by number ('compared': why, and what is shown instead)",
       [](const StudyResult&, const ReferenceCheck& c) {
         CheckResult out{c, "see the tables", "", "not compared", c.compared};
         return out;
       }},
  };
  return kinds;
}

// ---------------------------------------------------------------------------------------------------------
// the run

std::vector<ReplicateFigures> replicate_figures(const coupling::DemMatrix& m, const Eigen::VectorXd& inflow, int count,
                                                std::size_t first_fines) {
  const std::size_t n = m.outcomes.classes();
  if (static_cast<std::size_t>(inflow.size()) != n) throw std::invalid_argument("replicate_figures: the inflow does not match the matrix's classes");
  std::vector<std::size_t> sizes = m.replicate_particles;
  if (sizes.empty()) throw std::runtime_error("the matrix file holds no replicate boundaries (an earlier version's file): delete it to rebuild");
  if (std::accumulate(sizes.begin(), sizes.end(), std::size_t{0}) != m.outcomes.size())
    throw std::logic_error("replicate_figures: the replicates' particle counts do not add up");
  const auto& feed = m.outcomes.feed_classes();
  const auto& mass = m.outcomes.masses();
  const auto& out = m.outcomes.outcomes();
  std::vector<ReplicateFigures> reps;
  std::size_t at = 0;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    pbm::ParticleOutcomes o(n);
    for (std::size_t p = at; p < at + sizes[r]; ++p)
      o.add(static_cast<std::size_t>(feed[p]), mass[p], std::vector<double>(out.begin() + static_cast<std::ptrdiff_t>(p * n),
                                                                           out.begin() + static_cast<std::ptrdiff_t>((p + 1) * n)));
    at += sizes[r];
    ReplicateFigures f;
    f.particles = sizes[r];
    const Eigen::MatrixXd b = o.matrix().matrix();
    Eigen::VectorXd q = inflow;
    Eigen::MatrixXd bn = Eigen::MatrixXd::Identity(b.rows(), b.cols());
    for (int k = 0; k < std::max(1, count); ++k) q = b * q, bn = b * bn;
    f.broken = (inflow.array() * (1.0 - bn.diagonal().array())).sum();
    f.psd_after = q;
    f.increase = q - inflow;
    f.fines = f.increase.tail(static_cast<Eigen::Index>(n - first_fines)).sum();
    if (r < m.rotors.size() && !m.rotors[r].empty()) {
      const coupling::RotorRecord& rr = m.rotors[r].front();
      const std::vector<double>& t = rr.torque;
      std::size_t lo = 0, hi = t.size();
      while (lo < hi && t[lo] == 0.0) ++lo;
      while (hi > lo && t[hi - 1] == 0.0) --hi;
      const double sign = rr.omega < 0.0 ? -1.0 : 1.0;  // torque in the sense of rotation
      if (hi > lo) {
        double sum = 0.0;
        for (std::size_t b2 = lo; b2 < hi; ++b2) sum += sign * t[b2];
        const double active = static_cast<double>(hi - lo) * rr.bin;
        f.torque_mean = sum / static_cast<double>(hi - lo);
        f.power = rr.work / active;
        const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.1 / rr.bin)));
        double peak = -std::numeric_limits<double>::infinity(), run = 0.0;
        for (std::size_t b2 = lo; b2 < hi; ++b2) {
          run += sign * t[b2];
          if (b2 >= lo + w) run -= sign * t[b2 - w];
          if (b2 + 1 >= lo + w || hi - lo < w) peak = std::max(peak, run / static_cast<double>(std::min(w, b2 + 1 - lo)));
        }
        f.torque_peak = peak;
        f.power_peak = peak * std::abs(rr.omega);
      } else {
        f.torque_mean = f.torque_peak = f.power = f.power_peak = 0.0;
      }
    }
    reps.push_back(std::move(f));
  }
  return reps;
}

std::pair<std::vector<double>, std::vector<double>> smoothed_torque(const coupling::RotorRecord& r, double window) {
  std::vector<double> t, v;
  const double sign = r.omega < 0.0 ? -1.0 : 1.0;
  const auto n = r.torque.size();
  const auto half = static_cast<std::size_t>(std::max(0L, std::lround(0.5 * window / r.bin)));
  for (std::size_t b = 0; b < n; ++b) {
    const std::size_t lo = b >= half ? b - half : 0, hi = std::min(n, b + half + 1);
    double sum = 0.0;
    for (std::size_t k = lo; k < hi; ++k) sum += r.torque[k];
    t.push_back((static_cast<double>(b) + 0.5) * r.bin);
    v.push_back(sign * sum / static_cast<double>(hi - lo));
  }
  return {t, v};
}

StudyResult run_study(const StudyDefinition& s, coupling::DemContext& dem, const std::function<void(const std::string&)>& log) {
  const auto t0 = std::chrono::steady_clock::now();
  StudyResult r;
  r.definition = s;
  r.machine = machine_text();
  struct Seen {
    bool set = false;
    coupling::DemMatrix matrix;
    Eigen::VectorXd inflow;
    double mass_flow = 0.0;
    int count = 1;
    std::optional<Eigen::MatrixXd> analytic;
    std::string analytic_note;
  };
  Seen seen;
  std::string current;  // the node of the option running
  auto previous = dem.on_matrix;
  dem.on_matrix = [&](const plant::TransferSpec& x, const coupling::DemMatrix& m) {
    if (previous) previous(x, m);
    if (x.node != current) return;
    seen.set = true;
    seen.matrix = m;
    seen.inflow = x.inflow_psd;
    seen.mass_flow = x.mass_flow;
    seen.count = x.count;
    if (s.analytic) {
      // the same point by the analytic model: the plant's own source, for the same spec and inflow
      const auto* e = plant::matrix_sources().find("analytic");
      try {
        if (!e) throw std::logic_error("the analytic matrix source is not registered");
        const std::unique_ptr<plant::MatrixSource> src = e->make(core::read_params(core::ConfigNode(), e->schema), core::ConfigNode(), x);
        seen.analytic = src->matrix(x).matrix();
      } catch (const std::exception& ex) {
        seen.analytic.reset();
        seen.analytic_note = std::string("the analytic model cannot resolve this point: ") + ex.what();
      }
    }
  };
  struct Restore {
    coupling::DemContext& d;
    std::function<void(const plant::TransferSpec&, const coupling::DemMatrix&)> f;
    ~Restore() { d.on_matrix = f; }
  } restore{dem, previous};
  std::vector<plant::Forecast> forecasts;  // per option: the paired differences to the baseline
  for (std::size_t k = 0; k < s.options.size(); ++k) {
    const StudyOption& o = s.options[k];
    if (log) log(fmt::format("option {} of {}: {}", k + 1, s.options.size(), o.label));
    const std::vector<std::string> sets = option_sets(s, o);
    seen = Seen{};
    current = o.unit;
    plant::Flowsheet f = plant::Flowsheet::load(s.flowsheet, sets, "study option '" + o.label + "':");
    if (r.class_labels.empty()) {
      for (std::size_t i = 0; i < f.classes().size(); ++i) r.class_labels.push_back(f.classes().label(i));
      r.first_fines = f.classes().first_fines();
    }
    plant::Forecast fc;
    try {
      fc = plant::make_forecast(f, f.solve_steady());
      plant::add_intervals(f, fc, f.interval_options());
    } catch (const coupling::BuildInterrupted&) {
      throw;  // Ctrl-C: the command says how to resume
    } catch (const core::ConfigError& e) {
      // located at the node (a failed replicate: a blockage, a guard) or at the override: the option is named
      throw core::ConfigError(e.where(), e.key_path(), e.expected(), e.found() + fmt::format(" (study option '{}')", o.label));
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("study '{}', option '{}': {}", s.name, o.label, e.what()));
    }
    if (!seen.set) throw std::logic_error(fmt::format("study '{}', option '{}': the node '{}' was not resolved by the DEM", s.name, o.label, o.unit));
    OptionResult res;
    res.label = o.label;
    res.node = o.unit;
    res.inflow = seen.inflow;
    res.inflow_mass = seen.mass_flow;
    res.report = seen.matrix.report;
    res.replicates = replicate_figures(seen.matrix, seen.inflow, seen.count, r.first_fines);
    const std::size_t n = static_cast<std::size_t>(seen.inflow.size());
    const auto nf = static_cast<Eigen::Index>(n - r.first_fines);
    Eigen::VectorXd analytic_after;
    if (seen.analytic) {
      analytic_after = seen.inflow;
      for (int k = 0; k < std::max(1, seen.count); ++k) analytic_after = *seen.analytic * analytic_after;
      res.analytic_increase = analytic_after - seen.inflow;
      res.analytic_fines = res.analytic_increase->tail(nf).sum();
    }
    res.analytic_note = seen.analytic_note;
    {
      Eigen::VectorXd final_mean = Eigen::VectorXd::Zero(seen.inflow.size()), cum = final_mean;
      for (const ReplicateFigures& q : res.replicates) final_mean += q.psd_after / static_cast<double>(res.replicates.size());
      std::size_t particles = 0;
      for (std::size_t k = 0; k < res.replicates.size(); ++k) {
        cum += res.replicates[k].psd_after;
        particles += res.replicates[k].particles;
        const Eigen::VectorXd mean = cum / static_cast<double>(k + 1);
        res.convergence_particles.push_back(particles);
        res.convergence_to_final.push_back((100.0 * (mean - final_mean)).squaredNorm());
        res.convergence_to_analytic.push_back(seen.analytic ? (100.0 * (mean - analytic_after)).squaredNorm() : kNaN);
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::vector<double> v;
      for (const ReplicateFigures& q : res.replicates) v.push_back(q.increase(static_cast<Eigen::Index>(i)));
      res.increase.push_back(spread_of(v));
    }
    std::vector<double> fines, broken, tm, tp, pw, pp;
    for (const ReplicateFigures& q : res.replicates) {
      fines.push_back(q.fines);
      broken.push_back(q.broken);
      if (std::isfinite(q.torque_mean)) tm.push_back(q.torque_mean), tp.push_back(q.torque_peak), pw.push_back(q.power), pp.push_back(q.power_peak);
    }
    res.fines = spread_of(fines);
    res.broken = spread_of(broken);
    if (!tm.empty()) {
      res.torque_mean = spread_of(tm);
      res.torque_peak = spread_of(tp);
      res.power = spread_of(pw);
      res.power_peak = spread_of(pp);
      res.rotor_speed = seen.matrix.rotors.front().front().omega;
      std::tie(res.torque_time, res.torque_smoothed) = smoothed_torque(seen.matrix.rotors.front().front(), 0.1);
    }
    res.return_fines = fc.return_fines;
    if (fc.intervals) res.return_fines95 = std::make_pair(fc.intervals->return_fines.lo, fc.intervals->return_fines.hi);
    res.wall_seconds = res.report.wall_seconds;  // the DEM build's, as its matrix file records it (also when read)
    r.build_seconds += res.wall_seconds;
    r.options.push_back(std::move(res));
    forecasts.push_back(std::move(fc));
  }
  std::size_t base = 0;
  for (std::size_t k = 0; k < r.options.size(); ++k)
    if (r.options[k].label == s.baseline) base = k;
  for (std::size_t k = 0; k < r.options.size(); ++k) {
    OptionResult& o = r.options[k];
    o.return_fines_difference = o.return_fines - r.options[base].return_fines;
    if (forecasts[k].intervals && forecasts[base].intervals) {
      const plant::Interval iv = plant::difference_interval(forecasts[k], forecasts[base], std::numeric_limits<std::size_t>::max(), 0.95);
      o.return_fines_difference95 = std::make_pair(iv.lo, iv.hi);
    }
  }
  for (const ReferenceCheck& c : s.checks)
    for (const CheckKind& k : check_kinds())
      if (k.name == c.kind) r.checks.push_back(k.evaluate(r, c));
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// ---------------------------------------------------------------------------------------------------------
// the writers

void print_study(std::ostream& out, const StudyResult& r) {
  const StudyDefinition& s = r.definition;
  out << s.title << "\n";
  if (!s.sections.empty()) out << "thesis: " << s.sections << "\n";
  out << fmt::format("node '{}' of {}, {} replicates per option\n\n", s.node, s.flowsheet, s.replicates);
  out << "Increase of mass fraction per class (mean +- standard deviation over replicates, percentage points):\n";
  out << fmt::format("{:<12}", "class");
  for (const OptionResult& o : r.options) out << fmt::format(" {:>22}", o.label);
  out << "\n";
  for (std::size_t i = 0; i < r.class_labels.size(); ++i) {
    out << fmt::format("{:<12}", r.class_labels[i]);
    for (const OptionResult& o : r.options) out << fmt::format(" {:>22}", fmt::format("{:+.3f} +- {:.3f}", 100 * o.increase[i].mean, 100 * o.increase[i].sd));
    out << "\n";
  }
  out << fmt::format("{:<12}", "fines");
  for (const OptionResult& o : r.options) out << fmt::format(" {:>22}", fmt::format("{:+.3f} +- {:.3f}", 100 * o.fines.mean, 100 * o.fines.sd));
  out << fmt::format("\n{:<12}", "broken");
  for (const OptionResult& o : r.options) out << fmt::format(" {:>22}", fmt::format("{:.3f} +- {:.3f}", 100 * o.broken.mean, 100 * o.broken.sd));
  out << "\n(broken: the share of the feed that left its class)\n";
  if (r.definition.analytic) {
    out << "\nThe analytic model for the same inflow (the material's breakage function at the device's impacts), percentage points:\n";
    out << fmt::format("{:<12}", "class");
    for (const OptionResult& o : r.options) out << fmt::format(" {:>22}", o.label);
    out << "\n";
    for (std::size_t i = 0; i < r.class_labels.size(); ++i) {
      out << fmt::format("{:<12}", r.class_labels[i]);
      for (const OptionResult& o : r.options)
        out << fmt::format(" {:>22}", o.analytic_increase ? fmt::format("{:+.3f}", 100 * (*o.analytic_increase)(static_cast<Eigen::Index>(i))) : "-");
      out << "\n";
    }
    out << "\nConvergence with sample size (Figure 11.4): particles, then the sum of squared deviations of the cumulative mean PSD "
           "from the analytic model's [%^2]\n";
    for (const OptionResult& o : r.options) {
      out << fmt::format("  {}:", o.label);
      for (std::size_t k = 0; k < o.convergence_particles.size(); ++k)
        out << fmt::format(" {} {:.3g}{}", o.convergence_particles[k], o.convergence_to_analytic[k], k + 1 < o.convergence_particles.size() ? "," : "");
      out << "\n";
    }
  }
  out << "\n";
  out << fmt::format("{:<16} {:<14} {:<6} {:>10} {:>10} {:>9} {:>12} {:>22} {:>12} {:>12} {:>10} {:>10}\n", "option", "node", "matrix", "particles",
                     "breakages", "wall s",
                     "fines %", "plant return fines t/h", "torque N m", "peak N m", "power W", "output W");
  for (const OptionResult& o : r.options) {
    out << fmt::format("{:<16} {:<14} {:<6} {:>10} {:>10} {:>9.1f} {:>12} {:>22} {:>12} {:>12} {:>10} {:>10}\n", o.label, o.node,
                       o.report.from_cache ? "cache" : "built", o.report.particles, o.report.breakages,
                       o.wall_seconds, fmt::format("{:.3f}", 100 * o.fines.mean), return_fines_text(o),
                       o.torque_mean ? fmt::format("{:.2f}", o.torque_mean->mean) : "-",
                       o.torque_peak ? fmt::format("{:.2f}", o.torque_peak->mean) : "-", o.power ? fmt::format("{:.1f}", o.power->mean) : "-",
                       o.power_peak ? fmt::format("{:.1f}", o.power_peak->mean) : "-");
  }
  out << fmt::format("\nPlant return fines against '{}' (95 % interval of paired draws), t/h:\n", r.definition.baseline);
  for (const OptionResult& o : r.options)
    out << fmt::format("  {:<16} {}\n", o.label, difference_text(o));
  if (r.definition.dropped_checks > 0)
    out << fmt::format("\n({} of the thesis's checks left out: they compare options not run here, or rank all options)\n", r.definition.dropped_checks);
  if (!r.checks.empty()) {
    out << "\nThe thesis against ours:\n";
    for (const CheckResult& c : r.checks) {
      out << fmt::format("- [{}] {}{}\n", c.verdict, c.check.text, c.check.source.empty() ? "" : " (" + c.check.source + ")");
      if (c.check.kind != "statement") out << fmt::format("    thesis {}, ours {}: {}\n", c.theirs, c.ours, c.why);
      else if (!c.why.empty()) out << "    " << c.why << "\n";
    }
  }
  out << fmt::format("\nDEM builds {:.1f} s (as the matrix files record them; 'wall s' per option), this run {:.1f} s, on {}\n", r.build_seconds,
                     r.wall_seconds, r.machine);
}

void write_study_csv(const std::string& path, const StudyResult& r) {
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "option,figure,class,replicate,value,unit\n";
    auto num = [](double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); };
    for (const OptionResult& opt : r.options) {
      for (std::size_t i = 0; i < r.class_labels.size(); ++i) {
        o << fmt::format("{},inflow,{},,{},-\n", opt.label, r.class_labels[i], num(opt.inflow(static_cast<Eigen::Index>(i))));
        for (std::size_t q = 0; q < opt.replicates.size(); ++q)
          o << fmt::format("{},increase,{},{},{},-\n", opt.label, r.class_labels[i], q, num(opt.replicates[q].increase(static_cast<Eigen::Index>(i))));
        o << fmt::format("{},increase_mean,{},,{},-\n{},increase_sd,{},,{},-\n", opt.label, r.class_labels[i], num(opt.increase[i].mean), opt.label,
                         r.class_labels[i], num(opt.increase[i].sd));
      }
      for (std::size_t q = 0; q < opt.replicates.size(); ++q) {
        const ReplicateFigures& f = opt.replicates[q];
        o << fmt::format("{0},fines,,{1},{2},-\n{0},broken,,{1},{3},-\n", opt.label, q, num(f.fines), num(f.broken));
        if (std::isfinite(f.torque_mean))
          o << fmt::format("{0},torque_mean,,{1},{2},N m\n{0},torque_peak,,{1},{3},N m\n{0},power,,{1},{4},W\n{0},power_peak,,{1},{5},W\n", opt.label, q,
                           num(f.torque_mean), num(f.torque_peak), num(f.power), num(f.power_peak));
      }
      o << fmt::format("{0},fines_mean,,,{1},-\n{0},fines_sd,,,{2},-\n{0},broken_mean,,,{3},-\n{0},broken_sd,,,{4},-\n", opt.label, num(opt.fines.mean),
                       num(opt.fines.sd), num(opt.broken.mean), num(opt.broken.sd));
      o << fmt::format("{},plant_return_fines,,,{},kg/s\n", opt.label, num(opt.return_fines));
      if (opt.return_fines95)
        o << fmt::format("{0},plant_return_fines_lo95,,,{1},kg/s\n{0},plant_return_fines_hi95,,,{2},kg/s\n", opt.label, num(opt.return_fines95->first),
                         num(opt.return_fines95->second));
    }
  });
}

void write_study_h5(const std::string& path, const StudyResult& r) {
  core::Hdf5Writer h5(path);
  const auto no = static_cast<std::uint64_t>(r.options.size()), nc = static_cast<std::uint64_t>(r.class_labels.size());
  const auto nr = static_cast<std::uint64_t>(r.options.empty() ? 0 : r.options.front().replicates.size());
  std::vector<std::string> labels;
  std::vector<double> inflow, inc, inc_mean, inc_sd, fines, fines_mean, fines_sd, broken, rf, rf_lo, rf_hi, tm, tp, pw, pp, wall;
  for (const OptionResult& o : r.options) {
    labels.push_back(o.label);
    if (o.replicates.size() != nr) throw std::logic_error("write_study_h5: options with different replicate counts");
    for (std::size_t i = 0; i < nc; ++i) {
      inflow.push_back(o.inflow(static_cast<Eigen::Index>(i)));
      inc_mean.push_back(o.increase[i].mean);
      inc_sd.push_back(o.increase[i].sd);
    }
    for (const ReplicateFigures& q : o.replicates) {
      for (std::size_t i = 0; i < nc; ++i) inc.push_back(q.increase(static_cast<Eigen::Index>(i)));
      fines.push_back(q.fines);
      broken.push_back(q.broken);
      tm.push_back(q.torque_mean);
      tp.push_back(q.torque_peak);
      pw.push_back(q.power);
      pp.push_back(q.power_peak);
    }
    fines_mean.push_back(o.fines.mean);
    fines_sd.push_back(o.fines.sd);
    rf.push_back(o.return_fines);
    rf_lo.push_back(o.return_fines95 ? o.return_fines95->first : kNaN);
    rf_hi.push_back(o.return_fines95 ? o.return_fines95->second : kNaN);
    wall.push_back(o.wall_seconds);
  }
  h5.write_strings("/classes", r.class_labels);
  h5.write_strings("/options", labels);
  std::vector<std::string> nodes;
  for (const OptionResult& o : r.options) nodes.push_back(o.node);
  h5.write_strings("/nodes", nodes);
  h5.write("/inflow_psd", inflow, {no, nc}, "mass fraction per (option, class)");
  h5.write("/increase", inc, {no, nr, nc}, "increase of mass fraction per (option, replicate, class)");
  h5.write("/increase_mean", inc_mean, {no, nc}, "mean over replicates");
  h5.write("/increase_sd", inc_sd, {no, nc}, "sample standard deviation over replicates");
  h5.write("/fines", fines, {no, nr}, "increase of the fines classes together per (option, replicate)");
  h5.write("/broken", broken, {no, nr}, "share of the inflow that left its class per (option, replicate)");
  h5.write("/fines_mean", fines_mean, {no}, "-");
  h5.write("/fines_sd", fines_sd, {no}, "-");
  h5.write("/torque_mean", tm, {no, nr}, "N m: mean torque of the stream on the rotating wall (NaN: none)");
  h5.write("/torque_peak", tp, {no, nr}, "N m: largest 0.1 s moving mean of that torque");
  h5.write("/power", pw, {no, nr}, "W: work of the stream on the rotating wall over the time it passes");
  h5.write("/power_peak", pp, {no, nr}, "W: peak smoothed torque times the rotation speed (section 12.4.4's power output)");
  h5.write("/plant_return_fines", rf, {no}, "kg/s");
  h5.write("/plant_return_fines_lo95", rf_lo, {no}, "kg/s");
  h5.write("/plant_return_fines_hi95", rf_hi, {no}, "kg/s");
  {
    std::vector<double> dv, dlo, dhi;
    for (const OptionResult& o : r.options) {
      dv.push_back(o.return_fines_difference);
      dlo.push_back(o.return_fines_difference95 ? o.return_fines_difference95->first : kNaN);
      dhi.push_back(o.return_fines_difference95 ? o.return_fines_difference95->second : kNaN);
    }
    h5.write("/plant_return_fines_difference", dv, {no}, "kg/s: option minus the baseline option");
    h5.write("/plant_return_fines_difference_lo95", dlo, {no}, "kg/s: paired bootstrap draws");
    h5.write("/plant_return_fines_difference_hi95", dhi, {no}, "kg/s: paired bootstrap draws");
  }
  h5.write("/wall_seconds", wall, {no}, "s: building each option's DEM matrix, as its file records it");
  {
    std::vector<double> ai, af, cf, ca;
    std::vector<std::uint64_t> cp;
    for (const OptionResult& o : r.options) {
      for (std::size_t i = 0; i < nc; ++i) ai.push_back(o.analytic_increase ? (*o.analytic_increase)(static_cast<Eigen::Index>(i)) : kNaN);
      af.push_back(o.analytic_fines);
      for (std::size_t k = 0; k < nr; ++k) {
        cp.push_back(o.convergence_particles.at(k));
        cf.push_back(o.convergence_to_final.at(k));
        ca.push_back(o.convergence_to_analytic.at(k));
      }
    }
    h5.write("/analytic_increase", ai, {no, nc}, "the analytic model's increase per (option, class) for the same inflow (NaN: not asked or none)");
    h5.write("/analytic_fines", af, {no}, "-");
    bool h5_has_group = false;
    for (std::size_t k = 0; k < r.options.size(); ++k)
      if (!r.options[k].torque_time.empty()) {
        if (!h5_has_group) h5.group("/torque_curves"), h5_has_group = true;
        const auto len = static_cast<std::uint64_t>(r.options[k].torque_time.size());
        std::vector<double> tv;
        for (std::size_t q = 0; q < r.options[k].torque_time.size(); ++q) tv.push_back(r.options[k].torque_time[q]), tv.push_back(r.options[k].torque_smoothed[q]);
        h5.write(fmt::format("/torque_curves/{}", k), tv, {len, 2}, "s, N m: the first replicate's smoothed torque (0.1 s) against time; option index as in /options");
      }
    h5.group("/convergence");
    h5.write("/convergence/particles", cp, {no, nr});  // fed particles of the first k replicates
    h5.write("/convergence/to_final", cf, {no, nr}, "%^2: squared deviation of the cumulative mean PSD from the final mean, summed over classes");
    h5.write("/convergence/to_analytic", ca, {no, nr}, "%^2: the same from the analytic model's PSD (eq. 11.1)");
  }
  std::vector<std::string> ct, co, cth, cv, cw;
  for (const CheckResult& c : r.checks) ct.push_back(c.check.text), co.push_back(c.ours), cth.push_back(c.theirs), cv.push_back(c.verdict), cw.push_back(c.why);
  if (!r.checks.empty()) {
    h5.group("/checks");
    h5.write_strings("/checks/text", ct);
    h5.write_strings("/checks/thesis", cth);
    h5.write_strings("/checks/ours", co);
    h5.write_strings("/checks/verdict", cv);
    h5.write_strings("/checks/why", cw);
  }
  h5.attribute("/", "title", r.definition.title);
  h5.attribute("/", "study", r.definition.file);
  h5.attribute("/", "flowsheet", r.definition.flowsheet);
  h5.attribute("/", "node", r.definition.node);
  h5.attribute("/", "machine", r.machine);
  h5.attribute("/", "command", r.command);
  h5.commit();
}

void write_study_html(const std::string& path, const StudyResult& r) {
  using core::html_escape;
  const StudyDefinition& s = r.definition;
  static const char* colours[] = {"#2b8cd9", "#d9822b", "#3a9e4f", "#b04ac0", "#c23b3b", "#7f7f7f", "#1fb5b5", "#9c7a2b"};
  core::write_file_atomically(path, [&](std::ostream& o) {
    o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << html_escape(s.title)
      << "</title>\n<style>body{font-family:sans-serif;max-width:70em;margin:2em auto;color:#222}"
         "table{border-collapse:collapse}td,th{padding:.2em .6em;border-bottom:1px solid #ddd;text-align:right}"
         "td:first-child,th:first-child{text-align:left}.agrees{color:#2a7}.disagrees{color:#c33}</style></head><body>\n";
    o << "<h1>" << html_escape(s.title) << "</h1>\n";
    if (!s.sections.empty()) o << "<p>Thesis: " << html_escape(s.sections) << "</p>\n";
    if (!s.description.empty()) o << "<p>" << html_escape(s.description) << "</p>\n";
    o << fmt::format("<p>Node <code>{}</code> of <code>{}</code>; {} replicates (seeds) per option; error bars: one standard deviation "
                     "over the replicates, as the thesis's figures. DEM builds {:.0f} s on {} (this run {:.0f} s).</p>\n",
                     html_escape(s.node), html_escape(s.flowsheet), s.replicates, r.build_seconds, html_escape(r.machine), r.wall_seconds);
    // chart: increase per class, grouped bars with error bars
    double vmax = 1e-6;
    for (const OptionResult& op : r.options)
      for (const Spread& sp : op.increase) vmax = std::max(vmax, std::abs(sp.mean) + sp.sd);
    const int nc = static_cast<int>(r.class_labels.size()), no = static_cast<int>(r.options.size());
    const int gw = std::max(60, 18 * no + 20), left = 70, height = 300, top = 20;
    const int width = left + nc * gw + 20;
    const double mid = top + height / 2.0, scale = (height / 2.0 - 10) / vmax;
    o << "<h2>Increase of mass fraction per class</h2>\n";
    o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", width, height + top + 60);
    o << fmt::format("<line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" stroke=\"#444\"/>\n", left, mid, width - 10, mid);
    for (int tick = -2; tick <= 2; ++tick) {
      const double v = vmax * tick / 2.0;
      o << fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\" font-size=\"11\">{:+.2f} %</text>\n", left - 4, mid - v * scale + 4, 100 * v);
    }
    for (int i = 0; i < nc; ++i) {
      const int x0 = left + i * gw + 10;
      o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\" font-size=\"12\">{}</text>\n", x0 + (gw - 20) / 2, top + height + 16,
                       html_escape(r.class_labels[static_cast<std::size_t>(i)]));
      for (int k = 0; k < no; ++k) {
        const Spread& sp = r.options[static_cast<std::size_t>(k)].increase[static_cast<std::size_t>(i)];
        const double x = x0 + k * 18.0, y = mid - std::max(0.0, sp.mean) * scale, h = std::abs(sp.mean) * scale;
        o << fmt::format("<rect class=\"bar\" x=\"{:.1f}\" y=\"{:.1f}\" width=\"14\" height=\"{:.1f}\" fill=\"{}\"/>", x, y, h, colours[k % 8]);
        if (sp.n > 1)
          o << fmt::format("<path class=\"error-bar\" d=\"M{0:.1f},{1:.1f}V{2:.1f}M{3:.1f},{1:.1f}H{4:.1f}M{3:.1f},{2:.1f}H{4:.1f}\" stroke=\"#222\"/>",
                           x + 7, mid - (sp.mean + sp.sd) * scale, mid - (sp.mean - sp.sd) * scale, x + 3, x + 11);
        o << "\n";
      }
    }
    for (int k = 0; k < no; ++k)
      o << fmt::format("<rect x=\"{}\" y=\"{}\" width=\"12\" height=\"12\" fill=\"{}\"/><text x=\"{}\" y=\"{}\" font-size=\"12\">{}</text>\n",
                       left + k * 150, top + height + 30, colours[k % 8], left + k * 150 + 16, top + height + 41,
                       html_escape(r.options[static_cast<std::size_t>(k)].label));
    o << "</svg>\n";
    // table of the increases
    o << "<table><tr><th>class</th>";
    for (const OptionResult& op : r.options) o << "<th>" << html_escape(op.label) << " %</th>";
    o << "</tr>\n";
    for (std::size_t i = 0; i < r.class_labels.size(); ++i) {
      o << "<tr><td>" << html_escape(r.class_labels[i]) << "</td>";
      for (const OptionResult& op : r.options) o << fmt::format("<td>{:+.3f} &plusmn; {:.3f}</td>", 100 * op.increase[i].mean, 100 * op.increase[i].sd);
      o << "</tr>\n";
    }
    o << "<tr><td><b>fines</b></td>";
    for (const OptionResult& op : r.options) o << fmt::format("<td><b>{:+.3f} &plusmn; {:.3f}</b></td>", 100 * op.fines.mean, 100 * op.fines.sd);
    o << "</tr>\n<tr><td>broken (left its class)</td>";
    for (const OptionResult& op : r.options) o << fmt::format("<td>{:.3f} &plusmn; {:.3f}</td>", 100 * op.broken.mean, 100 * op.broken.sd);
    o << "</tr></table>\n";
    // options
    o << "<h2>Options</h2>\n<table><tr><th>option</th><th>node</th><th>fed particles</th><th>breakages</th><th>build s</th><th>fines made %</th>"
         "<th>plant return fines t/h (95 %)</th><th>against the baseline t/h (95 %, paired)</th><th>rotor torque N m</th><th>peak torque N m</th><th>power W</th><th>power output W (peak)</th></tr>\n";
    for (const OptionResult& op : r.options) {
      auto sp = [](const std::optional<Spread>& x, const char* f) {
        return x ? fmt::format(fmt::runtime(f), x->mean) + fmt::format(" &plusmn; {:.2g}", x->sd) : std::string("-");
      };
      o << fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0f}</td><td>{:.3f} &plusmn; {:.3f}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                       html_escape(op.label), html_escape(op.node), op.report.particles, op.report.breakages, op.wall_seconds,
                       100 * op.fines.mean, 100 * op.fines.sd, return_fines_text(op), difference_text(op), sp(op.torque_mean, "{:.2f}"), sp(op.torque_peak, "{:.2f}"), sp(op.power, "{:.1f}"),
                       sp(op.power_peak, "{:.1f}"));
    }
    o << "</table>\n";
    {
      // Figure 12.15: the smoothed torque curves per option
      double tmax = 0.0, vmax2 = 0.0, vmin2 = 0.0;
      for (const OptionResult& op : r.options)
        for (std::size_t q = 0; q < op.torque_time.size(); ++q) {
          tmax = std::max(tmax, op.torque_time[q]);
          vmax2 = std::max(vmax2, op.torque_smoothed[q]);
          vmin2 = std::min(vmin2, op.torque_smoothed[q]);
        }
      if (tmax > 0.0 && vmax2 > vmin2) {
        const int L = 70, W = 520, H = 220, T = 10;
        auto X = [&](double x) { return L + W * x / tmax; };
        auto Y = [&](double y) { return T + H * (vmax2 - y) / (vmax2 - vmin2); };
        o << "<h2>Torque on the rotating wall (smoothed, 0.1 s)</h2>\n<p>The first replicate of each option, in the sense of rotation: "
             "positive when the stream drives it (Figure 12.15's curves).</p>\n";
        o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", L + W + 160, T + H + 30);
        o << fmt::format("<path d=\"M{},{}V{}H{}\" stroke=\"#444\" fill=\"none\"/><line x1=\"{}\" y1=\"{:.1f}\" x2=\"{}\" y2=\"{:.1f}\" "
                         "stroke=\"#bbb\"/>\n", L, T, T + H, L + W, L, Y(0.0), L + W, Y(0.0));
        o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{:.0f} N m</text><text x=\"{}\" y=\"{:.1f}\" "
                         "font-size=\"11\" text-anchor=\"end\">{:.0f}</text><text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{:.2f} s</text>\n",
                         L - 4, T + 10, vmax2, L - 4, Y(vmin2), vmin2, L + W, T + H + 16, tmax);
        for (std::size_t k = 0; k < r.options.size(); ++k) {
          const OptionResult& op = r.options[k];
          if (op.torque_time.empty()) continue;
          std::string d;
          for (std::size_t q = 0; q < op.torque_time.size(); ++q) d += fmt::format("{}{:.1f},{:.1f}", q == 0 ? "M" : "L", X(op.torque_time[q]), Y(op.torque_smoothed[q]));
          o << fmt::format("<path class=\"torque\" d=\"{}\" stroke=\"{}\" fill=\"none\"/><text x=\"{}\" y=\"{}\" font-size=\"12\" fill=\"{}\">{}</text>\n", d,
                           colours[k % 8], L + W + 10, T + 14 + 16 * static_cast<int>(k), colours[k % 8], html_escape(op.label));
        }
        o << "</svg>\n";
      }
    }
    if (s.analytic) {
      o << "<h2>The analytic model beside the DEM</h2>\n<p>The same inflow through the analytic model: the material's breakage function "
           "at the device's impacts (what the impact tests' tables give).</p>\n<table><tr><th>class</th>";
      for (const OptionResult& op : r.options) o << "<th>" << html_escape(op.label) << " DEM %</th><th>analytic %</th>";
      o << "</tr>\n";
      for (std::size_t i = 0; i < r.class_labels.size(); ++i) {
        o << "<tr><td>" << html_escape(r.class_labels[i]) << "</td>";
        for (const OptionResult& op : r.options)
          o << fmt::format("<td>{:+.3f} &plusmn; {:.3f}</td><td>{}</td>", 100 * op.increase[i].mean, 100 * op.increase[i].sd,
                           op.analytic_increase ? fmt::format("{:+.3f}", 100 * (*op.analytic_increase)(static_cast<Eigen::Index>(i))) : "-");
        o << "</tr>\n";
      }
      o << "</table>\n";
      // convergence: the squared deviation from the analytic PSD against the particles (log scale)
      double ymax = 1e-12, ymin = 1e300, xmax = 1;
      for (const OptionResult& op : r.options)
        for (std::size_t k = 0; k < op.convergence_particles.size(); ++k)
          if (std::isfinite(op.convergence_to_analytic[k]) && op.convergence_to_analytic[k] > 0) {
            ymax = std::max(ymax, op.convergence_to_analytic[k]);
            ymin = std::min(ymin, op.convergence_to_analytic[k]);
            xmax = std::max(xmax, static_cast<double>(op.convergence_particles[k]));
          }
      if (ymin < 1e300) {
        ymin = std::min(ymin, ymax / 10.0);
        const int L = 70, W = 480, H = 220, T = 10;
        auto X = [&](double x) { return L + W * x / xmax; };
        auto Y = [&](double y) { return T + H * (1.0 - (std::log10(y) - std::log10(ymin)) / (std::log10(ymax) - std::log10(ymin))); };
        o << "<h2>Convergence with sample size (Figure 11.4)</h2>\n<p>Sum over the classes of the squared deviation of the cumulative "
             "mean PSD from the analytic model's (eq. 11.1 with it in place of the lost test results), against the particles fed.</p>\n";
        o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", L + W + 20, T + H + 40);
        o << fmt::format("<path d=\"M{},{}V{}H{}\" stroke=\"#444\" fill=\"none\"/>\n", L, T, T + H, L + W);
        o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{:.3g}</text><text x=\"{}\" y=\"{}\" font-size=\"11\" "
                         "text-anchor=\"end\">{:.3g}</text>\n", L - 4, T + 10, ymax, L - 4, T + H, ymin);
        o << fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"11\" text-anchor=\"end\">{:.0f} particles</text>\n", L + W, T + H + 16, xmax);
        for (std::size_t k = 0; k < r.options.size(); ++k) {
          const OptionResult& op = r.options[k];
          std::string d;
          for (std::size_t q = 0; q < op.convergence_particles.size(); ++q)
            if (std::isfinite(op.convergence_to_analytic[q]) && op.convergence_to_analytic[q] > 0)
              d += fmt::format("{}{:.1f},{:.1f}", d.empty() ? "M" : "L", X(static_cast<double>(op.convergence_particles[q])),
                               Y(op.convergence_to_analytic[q]));
          if (!d.empty()) o << fmt::format("<path class=\"convergence\" d=\"{}\" stroke=\"{}\" fill=\"none\"/>\n", d, colours[k % 8]);
        }
        o << "</svg>\n";
      }
    }
    // fines per option: horizontal bars with error bars
    {
      double fmax = 1e-9;
      for (const OptionResult& op : r.options) fmax = std::max(fmax, std::abs(op.fines.mean) + op.fines.sd);
      const int bh = 24, l2 = 180, w2 = 420;
      o << "<h2>Fines made per option</h2>\n";
      o << fmt::format("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\">\n", l2 + w2 + 120, no * bh + 10);
      for (int k = 0; k < no; ++k) {
        const Spread& sp = r.options[static_cast<std::size_t>(k)].fines;
        const int y = k * bh + 4;
        const double w = w2 * std::max(0.0, sp.mean) / fmax;
        o << fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\" font-size=\"12\">{}</text>", l2 - 6, y + 14,
                         html_escape(r.options[static_cast<std::size_t>(k)].label));
        o << fmt::format("<rect class=\"bar\" x=\"{}\" y=\"{}\" width=\"{:.1f}\" height=\"{}\" fill=\"{}\"/>", l2, y, w, bh - 8, colours[k % 8]);
        if (sp.n > 1)
          o << fmt::format("<path class=\"error-bar\" d=\"M{0:.1f},{1:.1f}H{2:.1f}\" stroke=\"#222\"/>", l2 + w2 * std::max(0.0, sp.mean - sp.sd) / fmax,
                           y + (bh - 8) / 2.0, l2 + w2 * (sp.mean + sp.sd) / fmax);
        o << fmt::format("<text x=\"{:.1f}\" y=\"{}\" font-size=\"12\">{:.3f} %</text>\n", l2 + w2 * (sp.mean + sp.sd) / fmax + 6, y + 14, 100 * sp.mean);
      }
      o << "</svg>\n";
    }
    if (!r.checks.empty()) {
      o << "<h2>The thesis against ours</h2>\n<table><tr><th>the thesis</th><th>thesis</th><th>ours</th><th>verdict</th><th>why</th></tr>\n";
      for (const CheckResult& c : r.checks)
        o << fmt::format("<tr><td>{}{}</td><td>{}</td><td>{}</td><td class=\"{}\">{}</td><td>{}</td></tr>\n", html_escape(c.check.text),
                         c.check.source.empty() ? "" : " (" + html_escape(c.check.source) + ")", html_escape(c.theirs), html_escape(c.ours),
                         c.verdict, c.verdict, html_escape(c.why));
      o << "</table>\n";
      if (!s.comparison_note.empty()) o << "<p>" << html_escape(s.comparison_note) << "</p>\n";
    }
    if (!s.discussion.empty()) o << "<h2>Discussion</h2>\n<p>" << html_escape(s.discussion) << "</p>\n";
    o << "<p>Command: <code>" << html_escape(r.command) << "</code></p>\n</body></html>\n";
  });
}

void write_validation_section(std::ostream& o, const StudyResult& r) {
  const StudyDefinition& s = r.definition;
  o << "## " << s.title << "\n\n";
  if (!s.sections.empty()) o << "Thesis: " << s.sections << ". ";
  o << fmt::format("Command: `{}`; {} replicates per option; the DEM builds took {:.0f} s on {} (as the cached matrices record them; this run "
                   "{:.0f} s).\n\n",
                   r.command, s.replicates, r.build_seconds, r.machine, r.wall_seconds);
  bool rotor = false;
  for (const OptionResult& op : r.options) rotor = rotor || op.power_peak.has_value();
  o << "| option | node | fines made there (mean +- sd over replicates) | feed broken out of its class | plant return fines t/h (95 %) | "
       "against " << s.baseline << " t/h (95 %, paired) |"
    << (rotor ? " torque N m (mean, peak) | power output W (peak torque x speed) |\n|---|---|---|---|---|---|---|---|\n" : "\n|---|---|---|---|---|---|\n");
  for (const OptionResult& op : r.options) {
    o << fmt::format("| {} | {} | {:.3f} +- {:.3f} % | {:.2f} +- {:.2f} % | {} | {} |", op.label, op.node, 100 * op.fines.mean, 100 * op.fines.sd,
                     100 * op.broken.mean, 100 * op.broken.sd, return_fines_text(op), difference_text(op));
    if (rotor)
      o << (op.power_peak ? fmt::format(" {:.1f}, {:.1f} | {:.1f} +- {:.1f} |", op.torque_mean->mean, op.torque_peak->mean, op.power_peak->mean,
                                        op.power_peak->sd)
                          : std::string(" - | - |"));
    o << "\n";
  }
  if (!r.checks.empty()) {
    o << "\n| the thesis | thesis | ours | verdict | why |\n|---|---|---|---|---|\n";
    for (const CheckResult& c : r.checks)
      o << fmt::format("| {}{} | {} | {} | **{}** | {} |\n", c.check.text, c.check.source.empty() ? "" : " (" + c.check.source + ")", c.theirs, c.ours,
                       c.verdict, c.why);
  }
  if (!s.comparison_note.empty()) o << "\n" << s.comparison_note << "\n";
  if (!s.discussion.empty()) o << "\n" << s.discussion << "\n";
  o << "\n";
}

void write_validation_page(std::ostream& o, const std::vector<StudyResult>& studies) {
  o << "# Validation: the thesis's cases against ours\n\n"
       "Written by `sintertwin study ... --validation-page docs/validation.md` from the studies of `configs/studies/`. For every "
       "study: the thesis's statement or number, ours (mean over DEM replicates with its 95 % interval, Student t), the command "
       "that produced it, the run time and machine, and a verdict by the rule of its check kind (`sintertwin schema study`): "
       "*agrees* (the thesis's figure inside our interval widened by the stated tolerance), *disagrees*, *inconclusive* (our "
       "interval too wide to tell, or the options not separated) or *not compared* (the thesis's data are lost, or our figure "
       "is undefined). The thesis's figures are lost; where a figure would be needed, each section says what was compared "
       "instead.\n\n";
  o << "| study | agrees | disagrees | inconclusive | not compared |\n|---|---|---|---|---|\n";
  for (const StudyResult& r : studies) {
    int n[4] = {0, 0, 0, 0};
    for (const CheckResult& c : r.checks)
      ++n[c.verdict == "agrees" ? 0 : c.verdict == "disagrees" ? 1 : c.verdict == "inconclusive" ? 2 : 3];
    o << fmt::format("| {} | {} | {} | {} | {} |\n", r.definition.title, n[0], n[1], n[2], n[3]);
  }
  o << "\n";
  for (const StudyResult& r : studies) write_validation_section(o, r);
}

}  // namespace st::study
