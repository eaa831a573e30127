#include "dem/pattern_library.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "core/hdf5.hpp"

namespace st::dem {

namespace {
std::vector<double> option_numbers(const LibraryOptions& o) {
  std::vector<double> v{static_cast<double>(o.levels), static_cast<double>(o.seeds_per_level), static_cast<double>(o.max_seeds),
                        o.min_volume_fraction, static_cast<double>(o.seed), static_cast<double>(o.classes.size())};
  v.insert(v.end(), o.classes.uppers().begin(), o.classes.uppers().end());
  v.insert(v.end(), o.class_mean_mass.begin(), o.class_mean_mass.end());
  if (o.breakable_down_to > 0.0) v.push_back(o.breakable_down_to);  // (absent: the key of a fixed L is unchanged)
  return v;
}
std::vector<double> root_numbers(const System& system, const std::vector<std::pair<int, std::size_t>>& roots) {
  std::vector<double> v;
  for (const auto& [t, c] : roots) {
    const ParticleTemplate& pt = system.particle_template(t);
    v.push_back(static_cast<double>(c));
    v.push_back(pt.density);
    v.push_back(static_cast<double>(pt.shape.polyhedron ? pt.shape.polyhedron->vertices().size() : 0));
    if (pt.shape.polyhedron)
      for (const Vec3& x : pt.shape.polyhedron->vertices()) v.insert(v.end(), {x.x(), x.y(), x.z()});
  }
  return v;
}
}  // namespace

PatternLibrary::PatternLibrary(LibraryOptions options) : m_options(std::move(options)) {
  // the grid type checks its own edges (decreasing uppers, the finest reaching 0)
  if (m_options.classes.size() == 0) throw std::invalid_argument("pattern library: no size classes");
  if (m_options.class_mean_mass.size() != m_options.classes.size())
    throw std::invalid_argument("pattern library: one mean mass per class is needed");
  for (double m : m_options.class_mean_mass)
    if (!(m > 0.0)) throw std::invalid_argument("pattern library: class mean masses must be positive");
  if (!(m_options.breakable_down_to >= 0.0)) throw std::invalid_argument("pattern library: breakable_down_to >= 0");
  if (m_options.levels < 1 || m_options.seeds_per_level < 2 || m_options.max_seeds < 1)
    throw std::invalid_argument("pattern library: levels >= 1, seeds per level >= 2, max seeds >= 1");
}

std::string PatternLibrary::class_label(std::size_t cls) const {
  return fmt::format("{:g}", std::round(m_options.classes.uppers().at(cls) * 1e7) / 1e4);
}

bool PatternLibrary::step_fragments_breakable(int level, std::size_t target) const {
  if (target + 1 >= m_options.classes.size()) return false;  // never the finest class (the fines)
  if (m_options.breakable_down_to > 0.0) return m_options.classes.upper(target) >= m_options.breakable_down_to * (1.0 - 1e-9);
  return level < m_options.levels;
}

std::size_t PatternLibrary::fragment_templates() const {
  std::size_t n = 0;
  for (const auto& p : m_patterns)
    if (p.kind != LibraryPattern::Kind::compound) n += p.pattern.templates.size();
  return n;
}

int PatternLibrary::add_body(int tmpl, std::size_t cls, int level, int number) {
  BreakableBody b;
  b.tmpl = tmpl;
  b.cls = cls;
  b.level = level;
  b.number = number;
  b.pattern.assign(m_options.classes.size(), -1);
  m_bodies.push_back(b);
  return static_cast<int>(m_bodies.size()) - 1;
}

std::vector<Fragment> PatternLibrary::body_fragments(const System& system, int body, int seeds, int number) const {
  if (m_replay) {
    const std::size_t k = m_patterns.size();
    if (k >= m_replay->size() || (*m_replay)[k].empty()) throw std::runtime_error("pattern cache: structure differs");
    return (*m_replay)[k];
  }
  const ParticleTemplate& t = system.particle_template(m_bodies[static_cast<std::size_t>(body)].tmpl);
  std::seed_seq seq{m_options.seed, static_cast<std::uint32_t>(number)};
  std::uint32_t s = 0;
  seq.generate(&s, &s + 1);
  TessellationOptions o;
  o.seeds = seeds;
  o.seed = s;
  o.min_volume_fraction = m_options.min_volume_fraction;
  return tessellate(t.shape.polyhedron->mesh(), o);
}

int PatternLibrary::register_pattern(System& system, int body, std::size_t target, LibraryPattern::Kind kind,
                                     const std::vector<Fragment>& fragments) {
  const BreakableBody b = m_bodies[static_cast<std::size_t>(body)];
  LibraryPattern lp;
  lp.kind = kind;
  lp.body = body;
  lp.target = target;
  lp.number = ++m_counter;
  lp.pattern = make_pattern(system, b.tmpl, fragments, fmt::format("{}_ptc_{}", class_label(target), lp.number));
  double area = 0.0;
  for (const auto& f : fragments) area += surface_area(f.mesh);
  lp.new_surface = area - surface_area(system.particle_template(b.tmpl).shape.polyhedron->mesh());
  lp.fragment_bodies.assign(fragments.size(), -1);
  // step fragments of a body below the last level are breakable (never the fines class)
  if (kind == LibraryPattern::Kind::step && step_fragments_breakable(b.level, target))
    for (std::size_t k = 0; k < fragments.size(); ++k)
      lp.fragment_bodies[k] = add_body(lp.pattern.templates[k], target, b.level + 1, lp.number);
  m_patterns.push_back(lp);
  m_made.push_back(fragments);
  const int index = static_cast<int>(m_patterns.size()) - 1;
  m_bodies[static_cast<std::size_t>(body)].pattern[target] = index;
  return index;
}

int PatternLibrary::ensure_pattern(System& system, int body, std::size_t target) {
  {
    const int have = m_bodies[static_cast<std::size_t>(body)].pattern[target];
    if (have >= 0) return have;
  }
  const BreakableBody b = m_bodies[static_cast<std::size_t>(body)];
  const int step = b.pattern[b.cls + 1];
  const std::vector<int> children = step >= 0 ? m_patterns[static_cast<std::size_t>(step)].fragment_bodies : std::vector<int>{};
  const bool breakable_children = !children.empty() && children.front() >= 0;
  if (breakable_children) {
    // compound: every step fragment replaced by its own pattern for the target (two steps in one)
    std::vector<int> child_patterns;
    for (int c : children) child_patterns.push_back(ensure_pattern(system, c, target));
    const Pattern& sp = m_patterns[static_cast<std::size_t>(step)].pattern;
    LibraryPattern lp;
    lp.kind = LibraryPattern::Kind::compound;
    lp.body = body;
    lp.target = target;
    lp.number = ++m_counter;
    lp.pattern.name = fmt::format("{}_ptc_{}", class_label(target), lp.number);
    lp.new_surface = m_patterns[static_cast<std::size_t>(step)].new_surface;
    for (std::size_t k = 0; k < children.size(); ++k) {
      const LibraryPattern& cp = m_patterns[static_cast<std::size_t>(child_patterns[k])];
      lp.new_surface += cp.new_surface;
      for (std::size_t j = 0; j < cp.pattern.templates.size(); ++j) {
        lp.pattern.templates.push_back(cp.pattern.templates[j]);
        lp.pattern.rotations.push_back((sp.rotations[k] * cp.pattern.rotations[j]).normalized());
        lp.pattern.offsets.push_back(sp.offsets[k] + sp.rotations[k] * cp.pattern.offsets[j]);
        lp.fragment_bodies.push_back(cp.fragment_bodies[j]);
      }
    }
    m_patterns.push_back(lp);
    m_made.emplace_back();
    const int index = static_cast<int>(m_patterns.size()) - 1;
    m_bodies[static_cast<std::size_t>(body)].pattern[target] = index;
    return index;
  }
  // direct: eq. 10.1 seeds for the target class's mean mass
  const double m = system.particle_template(b.tmpl).mass;
  const int seeds = std::min(m_options.max_seeds, seeds_for_fraction(m, m_options.class_mean_mass[target]));
  const int number = m_counter + 1;
  return register_pattern(system, body, target, LibraryPattern::Kind::direct, body_fragments(system, body, seeds, number));
}

void PatternLibrary::add_root(System& system, int root_template, std::size_t cls) {
  const ParticleTemplate& t = system.particle_template(root_template);
  if (!t.shape.polyhedron) throw std::invalid_argument("breakable template '" + t.name + "' must be a polyhedron");
  if (cls >= m_options.classes.size()) throw std::invalid_argument("breakable template '" + t.name + "': class out of range");
  for (const auto& b : m_bodies)
    if (b.tmpl == root_template) throw std::invalid_argument("template '" + t.name + "' is breakable twice");
  m_roots.emplace_back(root_template, cls);
  {
    const std::vector<double> key = root_numbers(system, {{root_template, cls}});
    m_root_shapes.insert(m_root_shapes.end(), key.begin(), key.end());
  }
  const std::size_t first = m_bodies.size();
  add_body(root_template, cls, 1, ++m_counter);
  const std::size_t n = m_options.classes.size();
  // step patterns breadth first (the numbering of Table 10.3); m_bodies grows while we walk it
  for (std::size_t b = first; b < m_bodies.size(); ++b) {
    if (m_bodies[b].cls + 1 >= n) continue;
    const int number = m_counter + 1;
    register_pattern(system, static_cast<int>(b), m_bodies[b].cls + 1, LibraryPattern::Kind::step,
                     body_fragments(system, static_cast<int>(b), m_options.seeds_per_level, number));
  }
  const std::size_t last = m_bodies.size();
  for (std::size_t b = first; b < last; ++b)
    for (std::size_t c = m_bodies[b].cls + 2; c < n; ++c) ensure_pattern(system, static_cast<int>(b), c);
  index_templates();
}

void PatternLibrary::index_templates() {
  std::size_t count = 0;
  for (const auto& p : m_patterns)
    for (int t : p.pattern.templates) count = std::max(count, static_cast<std::size_t>(t) + 1);
  for (const auto& b : m_bodies) count = std::max(count, static_cast<std::size_t>(b.tmpl) + 1);
  m_body_of_template.assign(count, -1);
  for (std::size_t b = 0; b < m_bodies.size(); ++b) m_body_of_template[static_cast<std::size_t>(m_bodies[b].tmpl)] = static_cast<int>(b);
}


void PatternLibrary::save(const std::string& path) const {
  if (!std::filesystem::path(path).parent_path().empty()) std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  core::Hdf5Writer out(path);
  out.group("/library");
  const std::vector<double> o = option_numbers(m_options);
  out.write("/library/options", o, {o.size()}, "levels, seeds per level, max seeds, min volume fraction, seed, classes, upper edges m, mean masses kg");
  std::vector<std::int64_t> roots;
  for (const auto& [t, c] : m_roots) roots.insert(roots.end(), {t, static_cast<std::int64_t>(c)});
  out.write("/library/roots", roots, {m_roots.size(), 2});
  out.write("/library/root_shapes", m_root_shapes, {m_root_shapes.size()}, "per root: class, density kg/m3, vertex count, vertices m");
  std::vector<std::int64_t> frag_pattern, vert_offset{0}, tri_offset{0}, tris;
  std::vector<double> verts;
  for (std::size_t p = 0; p < m_made.size(); ++p)
    for (const Fragment& f : m_made[p]) {
      frag_pattern.push_back(static_cast<std::int64_t>(p));
      for (const Vec3& v : f.mesh.vertices) verts.insert(verts.end(), {v.x(), v.y(), v.z()});
      for (const auto& t : f.mesh.triangles) tris.insert(tris.end(), {t[0], t[1], t[2]});
      vert_offset.push_back(static_cast<std::int64_t>(verts.size() / 3));
      tri_offset.push_back(static_cast<std::int64_t>(tris.size() / 3));
    }
  out.write("/library/patterns", std::vector<std::int64_t>{static_cast<std::int64_t>(m_patterns.size())}, {1});
  out.write("/library/fragment_pattern", frag_pattern, {frag_pattern.size()});
  out.write("/library/fragment_vertex_offset", vert_offset, {vert_offset.size()});
  out.write("/library/fragment_triangle_offset", tri_offset, {tri_offset.size()});
  out.write("/library/vertices", verts, {verts.size() / 3, 3}, "m (the breaking body's frame)");
  out.write("/library/triangles", tris, {tris.size() / 3, 3});
  std::vector<std::string> names;
  for (const auto& p : m_patterns) names.push_back(p.pattern.name);
  out.write_strings("/library/pattern_names", names);
  out.commit();
}

bool PatternLibrary::load(const std::string& path, System& system, const LibraryOptions& options,
                          const std::vector<std::pair<int, std::size_t>>& roots, PatternLibrary& out) {
  if (!std::filesystem::is_regular_file(path)) return false;
  std::vector<std::vector<Fragment>> replay;
  try {
    core::Hdf5Reader in(path);
    if (in.doubles("/library/options") != option_numbers(options)) return false;
    std::vector<std::int64_t> r = in.i64("/library/roots");
    if (r.size() != 2 * roots.size()) return false;
    for (std::size_t k = 0; k < roots.size(); ++k)
      if (r[2 * k] != roots[k].first || r[2 * k + 1] != static_cast<std::int64_t>(roots[k].second)) return false;
    if (!in.exists("/library/root_shapes") || in.doubles("/library/root_shapes") != root_numbers(system, roots)) return false;
    const std::size_t np = static_cast<std::size_t>(in.i64("/library/patterns").at(0));
    const auto fp = in.i64("/library/fragment_pattern"), vo = in.i64("/library/fragment_vertex_offset"),
               to = in.i64("/library/fragment_triangle_offset"), tr = in.i64("/library/triangles");
    const auto vx = in.doubles("/library/vertices");
    if (vo.size() != fp.size() + 1 || to.size() != fp.size() + 1) return false;
    replay.resize(np);
    for (std::size_t f = 0; f < fp.size(); ++f) {
      if (fp[f] < 0 || static_cast<std::size_t>(fp[f]) >= np) return false;
      Fragment frag;
      for (auto v = vo[f]; v < vo[f + 1]; ++v)
        frag.mesh.vertices.emplace_back(vx.at(3 * static_cast<std::size_t>(v)), vx.at(3 * static_cast<std::size_t>(v) + 1),
                                        vx.at(3 * static_cast<std::size_t>(v) + 2));
      for (auto t = to[f]; t < to[f + 1]; ++t) {
        std::array<int, 3> tri{};
        for (int c = 0; c < 3; ++c) {
          const auto idx = tr.at(3 * static_cast<std::size_t>(t) + static_cast<std::size_t>(c));
          if (idx < 0 || idx >= vo[f + 1] - vo[f]) return false;
          tri[static_cast<std::size_t>(c)] = static_cast<int>(idx);
        }
        frag.mesh.triangles.push_back(tri);
      }
      const MassProperties mp = mass_properties(frag.mesh);
      frag.volume = mp.volume;
      frag.centroid = mp.centroid;
      replay[static_cast<std::size_t>(fp[f])].push_back(std::move(frag));
    }
  } catch (const std::exception&) {
    return false;
  }
  PatternLibrary lib(options);
  lib.m_replay = &replay;
  for (const auto& [t, c] : roots) lib.add_root(system, t, c);
  lib.m_replay = nullptr;
  if (lib.m_patterns.size() != replay.size()) throw std::runtime_error("pattern cache '" + path + "': structure differs");
  out = std::move(lib);
  return true;
}

}  // namespace st::dem
