#include "plant/flowsheet.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <set>

#include "plant/transfer.hpp"
#include "plant/units.hpp"

namespace st::plant {

namespace {
constexpr double inf = std::numeric_limits<double>::infinity();

struct FeedRef {
  std::string unit, port;
  core::ConfigNode where;
};

std::vector<FeedRef> read_feeds(const core::ConfigNode& node) {
  std::vector<FeedRef> out;
  if (!node.defined()) return out;
  std::vector<core::ConfigNode> items = node.is_list() ? node.elements() : std::vector<core::ConfigNode>{node};
  for (const auto& it : items) {
    const std::string s = it.scalar("a feed: 'unit' or 'unit.outlet', or a list of them");
    const auto dot = s.find('.');
    FeedRef f;
    f.unit = dot == std::string::npos ? s : s.substr(0, dot);
    f.port = dot == std::string::npos ? "" : s.substr(dot + 1);
    f.where = it;
    out.push_back(f);
  }
  return out;
}

/// Applies "unit.key=value" or "section.key=value"; returns the key path it set ("units[5].drop_height").
std::string apply_override(YAML::Node root, const std::string& text, const std::string& option, const core::Schema& top) {
  const core::Location at{option + " " + text, 0, 0};
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) throw core::ConfigError(at, "", "KEY.PATH=VALUE", "'" + text + "'");
  std::vector<std::string> path;
  std::string key = text.substr(0, eq);
  std::size_t start = 0;
  while (true) {
    const auto d = key.find('.', start);
    path.push_back(key.substr(start, d == std::string::npos ? std::string::npos : d - start));
    if (d == std::string::npos) break;
    start = d + 1;
  }
  YAML::Node value;
  try {
    value = YAML::Load(text.substr(eq + 1));
  } catch (const YAML::Exception& e) {
    throw core::ConfigError(at, key, "a YAML value after '='", "a syntax error (" + e.msg + ")");
  }
  YAML::Node target = root;
  std::size_t k = 0;
  std::string resolved;
  // a first component naming a unit addresses that unit's map
  if (root["units"] && root["units"].IsSequence()) {
    YAML::Node list = root["units"];
    for (std::size_t i = 0; i < list.size(); ++i) {
      YAML::Node u = list[i];
      if (u.IsMap() && u["name"] && u["name"].Scalar() == path[0]) {
        target.reset(u);
        k = 1;
        resolved = fmt::format("units[{}]", i);
      }
    }
  }
  // a documented top-level key the file leaves at its default: set (a section is created)
  const bool documented = k == 0 && top.find(path[0]) != nullptr;
  if (documented && path.size() > 1 && !root[path[0]]) root[path[0]] = YAML::Node(YAML::NodeType::Map);
  if (k == 0 && !documented && !root[path[0]]) {
    std::vector<std::string> names;
    for (const auto& k : top.keys()) names.push_back(k);
    if (root["units"])
      for (std::size_t i = 0; i < root["units"].size(); ++i)
        if (root["units"][i].IsMap() && root["units"][i]["name"]) names.push_back(root["units"][i]["name"].Scalar());
    throw core::ConfigError(at, key, "a unit name or top-level key (closest: '" +
                            core::closest(path[0], names) + "')", "'" + path[0] + "'");
  }
  if (k == path.size()) throw core::ConfigError(at, key, "a key inside the unit", "the unit itself");
  for (std::size_t q = k; q < path.size(); ++q) resolved += (resolved.empty() ? "" : ".") + path[q];
  for (; k + 1 < path.size(); ++k) {
    if (!target[path[k]] || !target[path[k]].IsMap()) {
      if (target[path[k]] && !target[path[k]].IsNull())
        throw core::ConfigError(at, key, fmt::format("'{}' to be a map of keys", path[k]), "a value that is not a map");
      target[path[k]] = YAML::Node(YAML::NodeType::Map);
    }
    YAML::Node next = target[path[k]];
    target.reset(next);
  }
  target[path.back()] = value;
  return resolved;
}
}  // namespace

const core::Schema& Flowsheet::schema() {
  static const core::Schema s =
      core::Schema("flowsheet", "the sinter path from sinter plant to blast furnace")
          .text("name", "flowsheet", "title of the flowsheet")
          .text("description", "", "free text")
          .node("size_classes", false, "size class grid and return-fines cut (default: the thesis grid, 6.3 mm)")
          .node("materials", true, "map material name -> material file (relative to this file)")
          .text("default_material", "", "material of units that cannot inherit one from their feeds")
          .node("economics", false, "prices and energy of return fines")
          .node("steady", false, "steady-state solver: tolerance, max_iterations")
          .node("dynamic", false, "dynamic run: output_interval, rtol")
          .node("intervals", false, "the forecast's intervals from its DEM matrices: samples, seed, level")
          .node("transfer_matrix", false, "matrix source of every transfer point without its own 'matrix' (a name or a map "
                                          "with 'source' and its keys; default analytic)")
          .node("units", true, "list of units, each a map with 'name', 'type', 'feed' and its type's keys");
  return s;
}

const core::Schema& Flowsheet::economics_schema() {
  static const core::Schema s =
      core::Schema("economics", "what return fines cost")
          .number("return_fines_cost", "cost_per_mass", "EUR/t", 20.0, 0.0, 1e5, "cost of re-sintering one tonne")
          .number("resintering_energy", "specific_energy", "MJ/t", 2265.0, 0.0, 1e6, "energy to re-sinter one tonne")
          .number("operating_hours", "time", "h", 8000.0, 0.0, 8784.0, "operating hours per year");
  return s;
}

const core::Schema& Flowsheet::steady_schema() {
  static const core::Schema s =
      core::Schema("steady", "steady-state solver")
          .number("tolerance", "dimensionless", "", 1e-10, 1e-15, 1e-2, "tear-stream convergence (relative)")
          .integer("max_iterations", 500, 1, 100000, "sweeps at most")
          .integer("coupling_iterations", 5, 1, 100, "two-way coupling: most solves, each after rebuilding the DEM matrices whose "
                                                     "inflow drifted beyond their tolerance (matrix key rebuild_drift)")
          .node("method", false, "tear-stream method: 'wegstein' (default, bounded) or 'substitution', or a map "
                                 "with 'method' and its keys (sintertwin schema flowsheet lists them)");
  return s;
}

const core::Schema& Flowsheet::intervals_schema() {
  static const core::Schema s =
      core::Schema("intervals", "intervals of the forecast from the sampling error of its estimated (DEM) matrices")
          .integer("samples", 400, 0, 100000, "bootstrap draws of every DEM matrix, each solved through the flowsheet; 0: no intervals")
          .integer("seed", 1, 0, 4294967295L, "seed of the draws")
          .number("level", "fraction", "%", 95.0, 50.0, 99.9, "coverage of the intervals");
  return s;
}

const core::Schema& Flowsheet::dynamic_schema() {
  static const core::Schema s =
      core::Schema("dynamic", "dynamic run")
          .number("output_interval", "time", "min", 10.0, 1e-3, 1e6, "time between recorded points")
          .number("rtol", "dimensionless", "", 1e-6, 1e-12, 1e-2, "CVODE relative tolerance");
  return s;
}

const core::Schema& Flowsheet::size_classes_schema() {
  static const core::Schema s =
      core::Schema("size_classes", "class edges and the return-fines cut")
          .number_list("edges", "length", "mm", false, 0.0, 1e4, "class edges, increasing, usually from 0")
          .number("return_fines_cut", "length", "mm", 6.3, 0.01, 1e3, "return fines are below this size (6.3 or 5 mm)");
  return s;
}

Flowsheet Flowsheet::load(const std::string& path, const std::vector<std::string>& overrides, const std::string& option) {
  core::ConfigNode root = core::load_yaml_file(path);
  root.require_map("a flowsheet: a map with 'materials' and 'units'");
  std::vector<std::pair<std::string, std::string>> applied;  // key path set, the override's text
  {
    YAML::Node y = root.yaml();
    for (const auto& o : overrides) applied.emplace_back(apply_override(y, o, option, schema()), o);
  }
  try {
    return from_root(root, path);
  } catch (const core::ConfigError& e) {
    // an error inside an overridden value is the option's, not the file's (the last override of a path wins)
    for (auto it = applied.rbegin(); it != applied.rend(); ++it) {
      const std::string& k = it->first;
      const std::string& kp = e.key_path();
      if (kp == k || (kp.size() > k.size() && kp.compare(0, k.size(), k) == 0 && (kp[k.size()] == '.' || kp[k.size()] == '[')))
        throw core::ConfigError(core::Location{option + " " + it->second, 0, 0}, kp, e.expected(), e.found());
    }
    throw;
  }
}

Flowsheet Flowsheet::from_root(const core::ConfigNode& root, const std::string& path) {
  const core::Params p = core::read_params(root, schema());
  Flowsheet fs;
  fs.m_path = path;
  fs.m_name = p.text("name");

  // size classes
  {
    const core::Params sc = core::read_params(p.node("size_classes"), size_classes_schema());
    std::vector<double> edges = sc.number_list("edges");
    if (edges.empty()) edges = pbm::SizeClasses::standard().edges();
    try {
      fs.m_classes = std::make_unique<pbm::SizeClasses>(edges, sc.number("return_fines_cut"));
    } catch (const std::invalid_argument& e) {
      const core::ConfigNode& where = sc.given("edges") ? sc.node("edges") : p.node("size_classes");
      where.fail("a valid class grid", e.what());
    }
  }
  // economics and solver options
  {
    const core::Params e = core::read_params(p.node("economics"), economics_schema());
    fs.m_economics.return_fines_cost = e.number("return_fines_cost");
    fs.m_economics.resintering_energy = e.number("resintering_energy");
    fs.m_economics.operating_time = e.number("operating_hours");
    const core::Params st = core::read_params(p.node("steady"), steady_schema());
    fs.m_steady.tolerance = st.number("tolerance");
    fs.m_steady.max_iterations = static_cast<int>(st.integer("max_iterations"));
    fs.m_steady.coupling_iterations = static_cast<int>(st.integer("coupling_iterations"));
    fs.m_steady.tear = tear_methods().create(st.node("method"), {});
    const core::ConfigNode& m = st.node("method");
    fs.m_steady.method = !m.defined() ? std::string("wegstein") : m.is_scalar() ? m.scalar() : m.child("method").scalar();
    const core::Params dy = core::read_params(p.node("dynamic"), dynamic_schema());
    fs.m_dynamic.output_interval = dy.number("output_interval");
    fs.m_dynamic.rtol = dy.number("rtol");
    const core::Params iv = core::read_params(p.node("intervals"), intervals_schema());
    fs.m_intervals.samples = static_cast<int>(iv.integer("samples"));
    fs.m_intervals.seed = static_cast<std::uint32_t>(iv.integer("seed"));
    fs.m_intervals.level = iv.number("level");
  }
  // materials
  {
    const core::ConfigNode& mats = p.node("materials");
    mats.require_map("a map material name -> material file");
    for (const auto& [k, v] : mats.entries()) {
      const std::string file = core::resolve_path(path, v.scalar("a material file path"));
      if (!std::filesystem::exists(file)) v.fail("a readable material file", "'" + file + "' (no such file)");
      auto m = std::make_shared<const pbm::Material>(pbm::Material::load(file));
      fs.m_materials[k.scalar()] = m;
    }
    if (fs.m_materials.empty()) mats.fail("at least one material");
  }

  // pass 1: names, feeds, explicit materials
  const core::ConfigNode& units = p.node("units");
  units.require_list("a list of units");
  const auto items = units.elements();
  if (items.empty()) units.fail("at least one unit");
  std::vector<std::string> names;
  std::vector<std::vector<FeedRef>> feeds;
  std::vector<std::string> explicit_material;
  for (const auto& u : items) {
    u.require_map("a unit: a map with 'name', 'type' and its keys");
    const core::ConfigNode n = u.child("name");
    if (!n.defined()) u.fail("the key 'name'");
    const std::string name = n.scalar("a unit name");
    if (std::find(names.begin(), names.end(), name) != names.end()) n.fail("a unique unit name", "'" + name + "' a second time");
    if (name.find('.') != std::string::npos || name.empty()) n.fail("a name without '.'");
    names.push_back(name);
    feeds.push_back(read_feeds(u.child("feed")));
    const core::ConfigNode m = u.child("material");
    std::string mat;
    if (m.defined()) {
      mat = m.scalar("a material name");
      if (!fs.m_materials.count(mat)) {
        std::vector<std::string> known;
        for (const auto& [k, v] : fs.m_materials) known.push_back(k);
        m.fail("a material of 'materials' (closest: '" + core::closest(mat, known) + "')", "'" + mat + "'");
      }
    }
    explicit_material.push_back(mat);
  }
  const std::size_t n = names.size();
  auto find_unit = [&](const FeedRef& f) {
    auto it = std::find(names.begin(), names.end(), f.unit);
    if (it == names.end()) f.where.fail("the name of a unit (closest: '" + core::closest(f.unit, names) + "')", "'" + f.unit + "'");
    return static_cast<std::size_t>(it - names.begin());
  };
  std::vector<std::vector<std::size_t>> feeders(n);
  for (std::size_t u = 0; u < n; ++u)
    for (const auto& f : feeds[u]) feeders[u].push_back(find_unit(f));

  // materials along the graph
  std::vector<std::string> mat = explicit_material;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t u = 0; u < n; ++u) {
      if (!mat[u].empty()) continue;
      std::set<std::string> up;
      for (std::size_t f : feeders[u])
        if (!mat[f].empty()) up.insert(mat[f]);
      if (up.size() > 1) items[u].fail("the key 'material': its feeds carry different materials");
      if (up.size() == 1) {
        mat[u] = *up.begin();
        changed = true;
      }
    }
  }
  std::string default_material = p.text("default_material");
  if (default_material.empty() && fs.m_materials.size() == 1) default_material = fs.m_materials.begin()->first;
  if (!default_material.empty() && !fs.m_materials.count(default_material))
    p.node("default_material").fail("a material of 'materials'");
  for (std::size_t u = 0; u < n; ++u) {
    if (mat[u].empty()) mat[u] = default_material;
    if (mat[u].empty()) items[u].fail("the key 'material' (several materials are defined and none reaches this unit)");
    fs.m_unit_material.push_back(fs.m_materials.at(mat[u]).get());
  }

  // pass 2: build the units
  for (std::size_t u = 0; u < n; ++u) {
    BuildContext ctx;
    ctx.classes = fs.m_classes.get();
    ctx.n_origins = n;
    ctx.material = fs.m_unit_material[u];
    ctx.index = u;
    ctx.name = names[u];
    if (p.given("transfer_matrix")) ctx.transfer_matrix = p.node("transfer_matrix");
    fs.m_units.push_back(unit_types().create(items[u], common_unit_keys(), ctx));
    if (fs.m_units.back()->is_source() && !feeds[u].empty())
      items[u].child("feed").fail("no 'feed': a " + fs.m_units.back()->type() + " is a source");
    if (!fs.m_units.back()->is_source() && feeds[u].empty()) items[u].fail("the key 'feed' (which unit feeds this one)");
  }

  // the rows of misplaced coarse mass that dynamic states carry: the screens'
  {
    std::vector<std::size_t> markers;
    for (std::size_t u = 0; u < n; ++u)
      if (fs.m_units[u]->misplaces()) markers.push_back(u);
    for (auto& unit : fs.m_units) unit->set_marker_rows(markers);
  }

  // edges with ports
  fs.m_in.assign(n, {});
  fs.m_out.assign(n, {});
  for (std::size_t u = 0; u < n; ++u) fs.m_out[u].assign(fs.m_units[u]->outlets().size(), -1);
  for (std::size_t u = 0; u < n; ++u) {
    for (std::size_t k = 0; k < feeds[u].size(); ++k) {
      const FeedRef& f = feeds[u][k];
      const std::size_t from = feeders[u][k];
      const auto outs = fs.m_units[from]->outlets();
      if (outs.empty()) f.where.fail("a unit with outlets ('" + f.unit + "' is a sink)");
      std::size_t port = 0;
      if (!f.port.empty()) {
        auto it = std::find(outs.begin(), outs.end(), f.port);
        std::string all;
        for (const auto& o : outs) all += (all.empty() ? "" : ", ") + o;
        if (it == outs.end()) f.where.fail("an outlet of '" + f.unit + "' (" + all + ")", "'" + f.port + "'");
        port = static_cast<std::size_t>(it - outs.begin());
      }
      if (fs.m_out[from][port] >= 0)
        f.where.fail("an outlet that feeds one unit only (use a splitter)",
                     "'" + f.unit + "." + outs[port] + "', which already feeds '" + names[fs.m_edges[static_cast<std::size_t>(fs.m_out[from][port])].to] + "'");
      fs.m_out[from][port] = static_cast<long>(fs.m_edges.size());
      fs.m_in[u].push_back(fs.m_edges.size());
      fs.m_edges.push_back(Edge{from, port, u, false});
    }
  }
  for (std::size_t u = 0; u < n; ++u) {
    const auto outs = fs.m_units[u]->outlets();
    for (std::size_t k = 0; k < outs.size(); ++k)
      if (fs.m_out[u][k] < 0 && outs[k] != "overflow")
        items[u].fail("every outlet connected: some unit must take '" + names[u] + "." + outs[k] + "'",
                      "no unit that takes it");
  }

  // links: neighbours and the blast furnace each bunker follows
  for (std::size_t u = 0; u < n; ++u) {
    std::vector<const Unit*> f, r;
    for (std::size_t e : fs.m_in[u]) f.push_back(fs.m_units[fs.m_edges[e].from].get());
    for (long e : fs.m_out[u])
      if (e >= 0) r.push_back(fs.m_units[fs.m_edges[static_cast<std::size_t>(e)].to].get());
    fs.m_units[u]->link(f, r);
  }
  for (std::size_t u = 0; u < n; ++u) {
    // the first unit with a demand downstream of each unit (searched through non-bunker units)
    std::vector<bool> seen(n, false);
    std::deque<std::size_t> q{u};
    while (!q.empty()) {
      const std::size_t v = q.front();
      q.pop_front();
      for (long e : fs.m_out[v]) {
        if (e < 0) continue;
        const std::size_t w = fs.m_edges[static_cast<std::size_t>(e)].to;
        if (seen[w] || fs.m_units[w]->type() == "bunker") continue;
        seen[w] = true;
        if (const DemandSource* d = fs.m_units[w]->demand_source()) {
          fs.m_units[u]->follow_demand(d);
          q.clear();
          break;
        }
        q.push_back(w);
      }
    }
  }

  // evaluation order: depth-first from the sources marks back edges as tears, then topological order
  {
    std::vector<int> state(n, 0);  // 0 new, 1 on stack, 2 done
    std::function<void(std::size_t)> dfs = [&](std::size_t v) {
      state[v] = 1;
      for (long e : fs.m_out[v]) {
        if (e < 0) continue;
        Edge& ed = fs.m_edges[static_cast<std::size_t>(e)];
        if (state[ed.to] == 1) ed.tear = true;
        else if (state[ed.to] == 0) dfs(ed.to);
      }
      state[v] = 2;
    };
    for (std::size_t u = 0; u < n; ++u)
      if (fs.m_units[u]->is_source() && state[u] == 0) dfs(u);
    // what no source reaches is a loop fed only by itself: it would run with zero flows
    for (std::size_t u = 0; u < n; ++u)
      if (state[u] == 0) {
        std::string loop;
        std::vector<char> on(n, 0);
        for (std::size_t v = u; !on[v];) {
          on[v] = 1;
          loop += (loop.empty() ? "" : " -> ") + fs.m_units[v]->name();
          std::size_t next = v;
          for (long e : fs.m_out[v])
            if (e >= 0 && state[fs.m_edges[static_cast<std::size_t>(e)].to] == 0) next = fs.m_edges[static_cast<std::size_t>(e)].to;
          if (next == v) break;
          if (on[next]) loop += " -> " + fs.m_units[next]->name();
          v = next;
        }
        items[u].child("feed").fail("a feed that a source's stream reaches (a sinter plant)",
                                    fmt::format("a loop without a source: {}", loop));
      }
    fs.m_order = fs.topological_order([](const Edge& e) { return !e.tear; });
    if (fs.m_order.size() != n) throw std::logic_error("flowsheet ordering failed");
  }
  return fs;
}

std::vector<std::size_t> Flowsheet::topological_order(const std::function<bool(const Edge&)>& binds) const {
  const std::size_t n = m_units.size();
  std::vector<int> indeg(n, 0);
  for (const auto& e : m_edges)
    if (binds(e)) ++indeg[e.to];
  std::deque<std::size_t> q;
  for (std::size_t u = 0; u < n; ++u)
    if (indeg[u] == 0) q.push_back(u);
  std::vector<std::size_t> order;
  while (!q.empty()) {
    const std::size_t v = q.front();
    q.pop_front();
    order.push_back(v);
    for (long e : m_out[v]) {
      if (e < 0) continue;
      const Edge& ed = m_edges[static_cast<std::size_t>(e)];
      if (binds(ed) && --indeg[ed.to] == 0) q.push_back(ed.to);
    }
  }
  return order;
}

long Flowsheet::outlet_edge(std::size_t unit, std::size_t port) const { return m_out[unit][port]; }

std::size_t Flowsheet::unit_index(const std::string& name) const {
  for (std::size_t i = 0; i < m_units.size(); ++i)
    if (m_units[i]->name() == name) return i;
  throw std::out_of_range("no unit '" + name + "'");
}

SteadyState Flowsheet::solve_steady() {
  for (int k = 1;; ++k) {
    SteadyState s = solve_once();
    s.coupling_iterations = k;
    std::vector<MatrixSource*> due;
    for (const auto& u : m_units)
      for (MatrixSource* m : u->breakage_sources()) {
        if (!m->depends_on_inflow()) continue;
        s.inflow_dependent = true;
        const double d = m->drift();
        if (d >= s.coupling_drift) {
          s.coupling_drift = d;
          s.coupling_node = u->name();
        }
        if (d > m->drift_tolerance()) due.push_back(m);
      }
    s.coupling_converged = due.empty();
    if (due.empty() || k >= m_steady.coupling_iterations) return s;
    for (MatrixSource* m : due) m->rebuild();  // for the inflow of this solve
  }
}

SteadyState Flowsheet::solve_once() {
  SteadyState s;
  const std::size_t n = m_units.size();
  s.edge.assign(m_edges.size(), Stream::empty(*m_classes, n));
  s.outlets.assign(n, {});
  s.solver = m_steady.method;
  std::vector<std::size_t> tears;
  std::vector<long> tear_of(m_edges.size(), -1);
  for (std::size_t e = 0; e < m_edges.size(); ++e)
    if (m_edges[e].tear) {
      tear_of[e] = static_cast<long>(tears.size());
      tears.push_back(e);
    }
  if (tears.empty()) s.solver = "none (no recycle)";
  if (m_steady.tear) m_steady.tear->reset(tears.size());
  std::vector<Stream> produced(tears.size());
  std::vector<double> change(tears.size(), 0.0);
  double scale = 0.0;
  for (int it = 1; it <= m_steady.max_iterations; ++it) {
    for (std::size_t u : m_order) {
      std::vector<Stream> in;
      for (std::size_t e : m_in[u]) in.push_back(s.edge[e]);
      s.outlets[u] = m_units[u]->steady(in);
      if (m_units[u]->is_source()) scale = std::max(scale, s.outlets[u][0].total());
      for (std::size_t k = 0; k < s.outlets[u].size(); ++k) {
        const long e = m_out[u][k];
        if (e < 0) continue;
        const auto ei = static_cast<std::size_t>(e);
        // a torn stream keeps the value its consumer used this sweep (its consumer runs before its producer)
        if (tear_of[ei] >= 0) produced[static_cast<std::size_t>(tear_of[ei])] = s.outlets[u][k];
        else s.edge[ei] = s.outlets[u][k];
      }
    }
    double worst = 0.0;
    for (std::size_t t = 0; t < tears.size(); ++t) {
      // mass and origins: attribution converges with the flows
      const Stream& x = s.edge[tears[t]];
      change[t] = (produced[t].mass - x.mass).cwiseAbs().maxCoeff();
      if (x.fines_origin.size() > 0) change[t] = std::max(change[t], (produced[t].fines_origin - x.fines_origin).cwiseAbs().maxCoeff());
      if (x.misplaced.size() > 0) change[t] = std::max(change[t], (produced[t].misplaced - x.misplaced).cwiseAbs().maxCoeff());
      worst = std::max(worst, change[t]);
    }
    s.iterations = it;
    s.residual = scale > 0.0 ? worst / scale : worst;
    if (tears.empty() || s.residual <= m_steady.tolerance) {
      for (std::size_t t = 0; t < tears.size(); ++t) s.edge[tears[t]] = produced[t];
      return s;
    }
    for (std::size_t t = 0; t < tears.size(); ++t)
      s.edge[tears[t]] = m_steady.tear ? m_steady.tear->next(t, s.edge[tears[t]], produced[t]) : produced[t];
  }
  std::string loops;
  for (std::size_t t = 0; t < tears.size(); ++t)
    if ((scale > 0.0 ? change[t] / scale : change[t]) > m_steady.tolerance)
      loops += fmt::format("{}  {} (relative change {:.3g})", loops.empty() ? "" : ";", loop_of(tears[t]),
                           scale > 0.0 ? change[t] / scale : change[t]);
  throw std::runtime_error(fmt::format("{}: the recycle loop(s) did not converge in {} sweeps with the '{}' method:{}; "
                                       "raise steady.max_iterations, try another steady.method, or check for a "
                                       "recycle of 100 %",
                                       m_path, m_steady.max_iterations, m_steady.method, loops));
}

std::string Flowsheet::loop_of(std::size_t e) const {
  // shortest path from the torn edge's consumer back to its producer, then the torn edge closes it
  const Edge& torn = m_edges.at(e);
  const std::size_t n = m_units.size();
  std::vector<long> prev(n, -1);
  std::vector<bool> seen(n, false);
  std::deque<std::size_t> q{torn.to};
  seen[torn.to] = true;
  while (!q.empty() && !seen[torn.from]) {
    const std::size_t v = q.front();
    q.pop_front();
    for (long oe : m_out[v]) {
      if (oe < 0) continue;
      const std::size_t w = m_edges[static_cast<std::size_t>(oe)].to;
      if (seen[w]) continue;
      seen[w] = true;
      prev[w] = static_cast<long>(v);
      q.push_back(w);
    }
  }
  std::vector<std::size_t> path{torn.from};
  for (long v = prev[torn.from]; v >= 0 && path.size() <= n; v = prev[static_cast<std::size_t>(v)]) path.push_back(static_cast<std::size_t>(v));
  std::string out;
  for (auto it = path.rbegin(); it != path.rend(); ++it) out += m_units[*it]->name() + " -> ";
  return out + m_units[torn.to]->name();
}

}  // namespace st::plant
