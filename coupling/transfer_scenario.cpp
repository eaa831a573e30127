#include "coupling/transfer_scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace st::coupling {

namespace {
using dem::Vec3;
constexpr double g = 9.81;
const Vec3 kAcross(0, 1, 0);

std::string v3(const Vec3& v) { return fmt::format("[{:.9g}, {:.9g}, {:.9g}]", v.x(), v.y(), v.z()); }

/// A rectangle centred at `c` spanned by the half axes `e1`, `e2` (its face normal e1 x e2 points to the
/// particles), as the corners of a `quads` wall.
std::string quad(const Vec3& c, const Vec3& e1, const Vec3& e2) {
  return fmt::format("[{}, {}, {}, {}]", v3(c - e1 - e2), v3(c + e1 - e2), v3(c + e1 + e2), v3(c - e1 + e2));
}
/// A plate facing the stream (one-sided: a second, opposite face at the same place would push a particle
/// touching the front through the plate, since the whole particle lies behind that face).
std::vector<std::string> plate(const Vec3& c, const Vec3& e1, const Vec3& e2) { return {quad(c, e1, e2)}; }
std::string quads_wall(const std::string& name, const std::string& material, const std::vector<std::string>& quads,
                       const std::string& motion = "") {
  std::string q;
  for (const auto& s : quads) q += (q.empty() ? "" : ", ") + s;
  return fmt::format("  - {{name: {}, type: quads, material: {}, quads: [{}]{}}}\n", name, material, q,
                     motion.empty() ? "" : ", motion: " + motion);
}
std::string conveyor(const Vec3& v) { return "{type: conveyor, velocity: " + v3(v) + "}"; }

double fall(double h) { return std::sqrt(2.0 * g * std::max(0.0, h)); }

/// The receiving surface: the plane z = 0, a conveyor belt moving along x at the receiving speed, or a
/// fixed steel plate or sinter bed (a bed of the bulk material's contact properties; its particles are
/// not simulated).
void receiving(Scene& s, const plant::TransferSpec& x, const DemOptions& o) {
  const std::string mat = dem_material_of_surface(x.geometry.surface, o);
  const bool belt = x.geometry.surface == "conveyor_belt";
  s.receiving_velocity = belt ? Vec3(x.geometry.receiving_speed, 0, 0) : Vec3::Zero();
  s.walls += fmt::format("  - {{name: receiving_{}, type: plane, material: {}, point: [0, 0, 0], normal: [0, 0, 1]{}}}\n",
                         x.geometry.surface, mat, belt ? ", motion: " + conveyor(s.receiving_velocity) : std::string());
}

/// Releases the stream so that it reaches `p` with velocity `v_p` after a ballistic flight of about
/// `clearance` metres (the flight before that is free fall, without contacts).
void release_towards(Scene& s, const Vec3& p, const Vec3& v_p, double clearance, double body, double width) {
  const double speed = std::max(v_p.norm(), 0.5);
  const double tau = clearance / speed;
  const Vec3 a = s.gravity;
  const Vec3 v_r = v_p - a * tau;
  s.release = p - v_r * tau - 0.5 * a * tau * tau;
  s.velocity = v_r;
  s.release_half = Vec3(0.5 * body, 0.5 * width, 0.5 * body);
  s.max_speed = std::max(s.max_speed, v_p.norm() + 1.0);
}

double clearance_for(double body) { return 1.5 * body + 0.05; }

/// Belt-to-belt discharge: the stream leaves the head pulley along the discharging belt's incline and
/// falls the drop height onto the receiving surface; an inclined receiving belt is the plane z = 0 of its
/// own frame, gravity tilted by its incline.
Scene free_drop(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const plant::TransferGeometry& geo = x.geometry;
  s.description = fmt::format("free drop of {:.2f} m onto {} (discharging belt at {:.1f} deg, receiving at {:.1f} deg)", geo.drop_height,
                              geo.surface, geo.feed_incline * 180 / M_PI, geo.receiving_incline * 180 / M_PI);
  const double a = geo.receiving_incline;
  s.gravity = Vec3(-g * std::sin(a), 0, -g * std::cos(a));
  receiving(s, x, o);
  // the stream's velocity at the surface, in the world, then in the receiving belt's frame
  const Eigen::Vector2d w = plant::landing_velocity(geo, geo.drop_height);
  const double vx = w.x(), vz = w.y();
  const Vec3 v(vx * std::cos(a) + vz * std::sin(a), 0, -vx * std::sin(a) + vz * std::cos(a));
  release_towards(s, Vec3(0, 0, body), v, clearance_for(body), body, o.stream_width);
  return s;
}

/// A user's own device from an STL mesh (the transfer point's frame: x along the discharging belt, z up,
/// origin on the receiving surface below the head pulley): the stream leaves the head pulley at the drop
/// height along the discharging belt's incline and meets whatever the mesh holds; below the mesh's lowest
/// point nothing of it can add energy.
Scene stl_geometry(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const plant::TransferGeometry& geo = x.geometry;
  const std::string path = stl_path(x);
  const double scale = x.device_params.number("scale");
  const dem::TriMesh mesh = dem::read_stl(path, scale);
  if (mesh.vertices.empty()) throw std::invalid_argument("the STL file '" + path + "' holds no triangles");
  double lowest = mesh.vertices.front().z();
  for (const Vec3& v : mesh.vertices) lowest = std::min(lowest, v.z());
  const std::string mat = dem_material_of_surface(x.device_params.text("mesh_surface"), o);
  s.description = fmt::format("the device of {} ({} triangles), the stream leaving the head pulley {:.2f} m above {}", path,
                              mesh.triangles.size(), geo.drop_height, geo.surface);
  receiving(s, x, o);
  s.walls += fmt::format("  - {{name: device, type: stl, material: {}, file: {}, scale: {:.9g}{}}}\n", mat, path, scale,
                         x.device_params.flag("flip_normals") ? ", flip_normals: true" : "");
  s.release = Vec3(0.5 * body, 0, geo.drop_height);
  s.velocity = Vec3(geo.feed_speed * std::cos(geo.feed_incline), 0, geo.feed_speed * std::sin(geo.feed_incline));
  s.release_half = Vec3(0.5 * body, 0.5 * o.stream_width, 0.5 * body);
  s.max_speed = std::max(s.max_speed, fall(geo.drop_height) + geo.feed_speed + 1.0);
  s.collect_below = std::max(0.0, lowest - 0.01);
  return s;
}

/// Drop into a bunker at a fill level: the stream falls onto the flank of the heap under the inlet, a
/// slope of the bulk material at its angle of repose (38 deg) that runs down in the stream's direction
/// from 0.3 m above the flat material surface z = 0 (the heap's far side and apex are not modelled: a
/// convex crest of one-sided mesh faces would catch particles from behind), in a steel box (back, sides
/// and front, 3.5 m by the stream's width, as high as 0.3 of the fall and at least 1 m) so that the
/// rebounds of a tall bunker's fall settle in it.
Scene bunker_drop(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const double depth = x.device_params.number("depth"), level = x.device_params.number("fill_level");
  const double h = std::max(0.0, x.geometry.drop_height - level * depth), crest = 0.3, beta = 38.0 * M_PI / 180.0;
  const std::string bed = dem_material_of_surface(x.device_params.text("bed_surface"), o);
  s.description = fmt::format("drop of {:.2f} m into a bunker filled to {:.0f} % of {:.1f} m, onto its heap ({})", h, 100 * level, depth,
                              x.device_params.text("bed_surface"));
  s.walls += fmt::format("  - {{name: material_surface, type: plane, material: {}, point: [0, 0, 0], normal: [0, 0, 1]}}\n", bed);
  const double run = crest / std::tan(beta), half = 0.5 * o.stream_width + 0.3;
  const double slope = std::hypot(run, crest);
  const Vec3 down(std::cos(beta), 0, -std::sin(beta));
  const Vec3 top(-0.5 * run, 0, crest), mid(0, 0, 0.5 * crest);  // the slope runs from top to x = 0.5 run
  // the face normal (e1 x e2) points up, out of the heap; the back wall's towards +x
  s.walls += quads_wall("heap", bed, {quad(mid, 0.5 * slope * down, half * kAcross)});
  // a closed box around the landing: a fall of h rebounds off the heap at up to e sqrt(2 g h) (e ~ 0.5:
  // a quarter of h high); the walls stand that high and close the front, so rebounds settle inside
  const double wall = std::max(1.0, 0.3 * h);
  s.walls += quads_wall("bunker_walls", "steel",
                        {quad(top + Vec3(0, 0, 0.5 * wall), half * kAcross, Vec3(0, 0, 0.5 * wall)),
                         quad(Vec3(0.5, -half, 0.5 * wall), Vec3(0, 0, 0.5 * wall), Vec3(1.5, 0, 0)),
                         quad(Vec3(0.5, half, 0.5 * wall), Vec3(1.5, 0, 0), Vec3(0, 0, 0.5 * wall)),
                         quad(Vec3(2.0, 0, 0.5 * wall), Vec3(0, 0, 0.5 * wall), half * kAcross)});
  const Vec3 v(x.geometry.feed_speed, 0, -fall(std::max(0.0, h - 0.5 * crest)));
  const Vec3 n(std::sin(beta), 0, std::cos(beta));
  release_towards(s, mid + body * n, v, clearance_for(body), body, o.stream_width);
  s.max_speed = std::max(s.max_speed, fall(h) + x.geometry.feed_speed + 1.0);
  s.free_flight_below = 0.0;  // the heap lies over the plane where a flight would be fast-forwarded to
  s.retains_all = true;       // what rests on the heap or in the box is the bunker's content
  return s;
}

/// Conventional chute (section 7.2): the stream falls `baffle_drop` onto a plate inclined `baffle_angle`
/// from the vertical facing it, and from the plate the rest of the height onto the receiving surface.
Scene chute_baffle(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const double h = x.geometry.drop_height, alpha = x.device_params.number("baffle_angle");
  const double h1 = std::min(x.device_params.number("baffle_drop"), std::max(0.0, h - 0.3));
  const std::string plate_material = dem_material_of_surface(x.device_params.text("plate_surface"), o);
  s.description = fmt::format("chute: {:.2f} m onto a {} baffle plate at {:.0f} deg from the vertical, then {:.2f} m onto {}", h1,
                              x.device_params.text("plate_surface"), alpha * 180 / M_PI, h - h1, x.geometry.surface);
  receiving(s, x, o);
  const Vec3 p(0, 0, h - h1);
  const Vec3 n(-std::cos(alpha), 0, std::sin(alpha)), up(std::sin(alpha), 0, std::cos(alpha));
  const double above = 0.3, below = std::min(0.5, std::max(0.05, (p.z() - 0.05) / std::max(std::cos(alpha), 1e-3)));
  const Vec3 centre = p + 0.5 * (above - below) * up + 0.5 * body * n;
  s.walls += quads_wall("baffle", plate_material, plate(centre, 0.5 * (above + below) * up, (0.5 * o.stream_width + 0.1) * kAcross));
  release_towards(s, p + body * n, Vec3(x.geometry.feed_speed, 0, -fall(h1)), clearance_for(body), body, o.stream_width);
  s.max_speed = std::max(s.max_speed, fall(h) + x.geometry.feed_speed + 1.0);
  s.collect_below = p.z() - below * std::cos(alpha);
  return s;
}

/// Rock box: the stream falls onto the material retained in the box (a bed of the bulk material at its
/// angle of repose, 38 deg, sloping towards the outlet), slides off its lip and drops `outlet_drop` onto the
/// receiving surface.
Scene rock_box(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const double h = x.geometry.drop_height, beta = 38.0 * M_PI / 180.0, length = 0.4;
  const double h_out = std::min(x.device_params.number("outlet_drop"), std::max(0.0, h - 0.3));
  const std::string bed = dem_material_of_surface(x.device_params.text("bed_surface"), o);
  const double top = h_out + length * std::sin(beta);
  s.description = fmt::format("rock box: {:.2f} m onto its retained bed ({}), then {:.2f} m onto {}", std::max(0.0, h - top),
                              x.device_params.text("bed_surface"), h_out, x.geometry.surface);
  receiving(s, x, o);
  const Vec3 down(std::cos(beta), 0, -std::sin(beta)), n(std::sin(beta), 0, std::cos(beta));
  const Vec3 p(0, 0, top);  // where the stream lands: the bed's upper part
  const Vec3 centre = p + 0.5 * (length - 0.3) * down;
  s.walls += quads_wall("retained_bed", bed, plate(centre, 0.5 * (length + 0.3) * down, (0.5 * o.stream_width + 0.1) * kAcross));
  release_towards(s, p + body * n, Vec3(x.geometry.feed_speed, 0, -fall(std::max(0.0, h - top))), clearance_for(body), body,
                  o.stream_width);
  s.max_speed = std::max(s.max_speed, fall(h) + x.geometry.feed_speed + 1.0);
  s.collect_below = h_out;
  return s;
}

/// Dynamic chute (FlowScrape, section 7.1): the stream falls `entry_drop` onto chains that run at the
/// receiving belt's speed down a curved path (two segments, 35 and 15 deg below the horizontal, so that the
/// falling stream meets their face), and leaves them `exit_drop` above the receiving surface.
Scene dynamic_chute(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const double h_e = x.device_params.number("entry_drop"), h_x = x.device_params.number("exit_drop");
  const std::string chain = dem_material_of_surface(x.device_params.text("chain_surface"), o);
  const double g1 = 35.0 * M_PI / 180.0, g2 = 15.0 * M_PI / 180.0, l1 = 0.5, l2 = 0.4;
  const double v = std::max(plant::chain_speed(x.geometry), 0.1);
  s.description = fmt::format("dynamic chute: {:.2f} m onto {} chains at {:.2f} m/s, off them {:.2f} m onto {}", h_e,
                              x.device_params.text("chain_surface"), v, h_x, x.geometry.surface);
  receiving(s, x, o);
  const Vec3 d1(std::cos(g1), 0, -std::sin(g1)), d2(std::cos(g2), 0, -std::sin(g2));
  const Vec3 bottom(0.3, 0, h_x);          // where the chains release the material
  const Vec3 knee = bottom - l2 * d2;      // between the segments
  const Vec3 top = knee - l1 * d1;
  const double half = 0.5 * o.stream_width + 0.1;
  s.walls += quads_wall("chains_upper", chain, plate(0.5 * (top + knee), 0.5 * l1 * d1, half * kAcross), conveyor(v * d1));
  s.walls += quads_wall("chains_lower", chain, plate(0.5 * (knee + bottom), 0.5 * l2 * d2, half * kAcross), conveyor(v * d2));
  const Vec3 n1(std::sin(g1), 0, std::cos(g1));
  const Vec3 p = top + 0.2 * d1;
  release_towards(s, p + body * n1, Vec3(x.geometry.feed_speed, 0, -fall(h_e)), clearance_for(body), body, o.stream_width);
  s.max_speed = std::max(s.max_speed, fall(h_e + top.z()) + x.geometry.feed_speed + 1.0);
  s.collect_below = h_x;
  return s;
}

/// Cross-flow turbine (chapter 12): ten curved blades around a hollow centre (section 12.4), rotating about
/// the cross-belt axis so that the upper blades move with the stream; the stream falls `entry_drop` onto
/// them and from the turbine the rest of the height onto the receiving surface (the bunker's bed).
Scene cross_flow_turbine(const plant::TransferSpec& x, const DemOptions& o, double body) {
  Scene s;
  const double d = x.device_params.number("diameter"), omega = x.device_params.number("rotational_speed");
  const double h_e = x.device_params.number("entry_drop");
  const double below = std::max(0.1, x.geometry.drop_height - h_e - d);
  const std::string blade = dem_material_of_surface(x.device_params.text("blade_surface"), o);
  s.description = fmt::format("cross-flow turbine of {:.2f} m at {:.1f} rpm: {:.2f} m onto its blades, {:.2f} m below it onto {}",
                              d, omega * 30 / M_PI, h_e, below, x.geometry.surface);
  receiving(s, x, o);
  const Vec3 centre(0, 0, below + 0.5 * d);
  s.walls += fmt::format("  - {{name: turbine, type: blades, material: {}, centre: {}, count: 10, inner_diameter: {:.9g} mm, "
                         "outer_diameter: {:.9g} mm, width: {:.9g} mm, curvature: 30 deg, segments: 3, thickness: 15 mm, "
                         "motion: {{type: rotation, axis_point: {}, axis: [0, 1, 0], speed: {:.9g} rpm}}}}\n",
                         blade, v3(centre), 0.5 * d * 1e3, d * 1e3, (o.stream_width + 0.2) * 1e3, v3(centre), omega * 30 / M_PI);
  const Vec3 p = centre + Vec3(0, 0, 0.5 * d + 0.5 * body);
  release_towards(s, p, Vec3(x.geometry.feed_speed, 0, -fall(h_e)), clearance_for(body), body, o.stream_width);
  s.max_speed = std::max({s.max_speed, fall(x.geometry.drop_height) + x.geometry.feed_speed + 1.0, 0.5 * d * omega + fall(h_e) + 1.0});
  s.collect_below = below;
  return s;
}
}  // namespace

const std::vector<SceneEntry>& scene_builders() {
  static const std::vector<SceneEntry> entries = {
      {"free_drop", free_drop},         {"chute_baffle", chute_baffle},  {"bunker_drop", bunker_drop},  {"stl_geometry", stl_geometry},
      {"rock_box", rock_box},           {"dynamic_chute", dynamic_chute},
      {"cross_flow_turbine", cross_flow_turbine},
  };
  return entries;
}

const SceneEntry* find_scene_builder(const std::string& device) {
  for (const auto& e : scene_builders())
    if (e.device == device) return &e;
  return nullptr;
}

std::string stl_path(const plant::TransferSpec& x) { return core::resolve_path(x.flowsheet, x.device_params.text("file")); }

std::string dem_material_of_surface(const std::string& surface, const DemOptions& o) {
  if (surface == "steel") return "steel";
  if (surface == "conveyor_belt") return "conveyor_belt";
  if (surface == "rubber") return "flowscrape";
  if (surface == "sinter_bed") return o.bulk_material;
  throw std::invalid_argument("the surface '" + surface + "' has no DEM material (known: steel, conveyor_belt, rubber, sinter_bed)");
}

TransferScenario make_transfer_scenario(const plant::TransferSpec& x, const DemOptions& o, int replicate, double dt,
                                        const std::string& calibration, const std::string& pattern_cache) {
  const SceneEntry* builder = find_scene_builder(x.device);
  if (!builder) throw std::invalid_argument("no DEM scenario for the device '" + x.device + "'");
  const pbm::SizeClasses& c = *x.classes;
  TransferScenario t;
  // the fed classes: every coarse class of the inflow; counts follow the inflow by number, with a floor so
  // that every column gets a useful sample
  const double rho = x.material->density();
  std::vector<std::size_t> fed;
  for (std::size_t j = 0; j < c.n_coarse(); ++j)
    if (x.inflow_psd.size() == static_cast<Eigen::Index>(c.size()) && x.inflow_psd(static_cast<Eigen::Index>(j)) > 1e-12 &&
        c.upper(j) >= o.smallest_breakable - 1e-12)
      fed.push_back(j);
  if (fed.empty())
    throw std::invalid_argument(fmt::format("the inflow carries no class of {:g} mm or coarser (smallest_breakable): nothing to break",
                                            o.smallest_breakable * 1e3));
  const int per_replicate = std::max(1, (o.particles + o.replicates - 1) / o.replicates);
  const int floor_count = std::max(1, static_cast<int>(std::ceil(per_replicate / (4.0 * static_cast<double>(fed.size())))));
  std::vector<double> w;
  double largest = 0.0;
  for (std::size_t j : fed) {
    const double lo = c.lower(j), hi = c.upper(j);
    const double d = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
    largest = std::max(largest, d);
    const dem::TriMesh m = dem::uv_sphere(d, o.mesh, o.mesh);
    const double mass = rho * dem::mass_properties(m).volume;
    t.feed.push_back(FeedClass{j, fmt::format("{:g}_feed", hi * 1e3), 0, mass});
    w.push_back(x.inflow_psd(static_cast<Eigen::Index>(j)) / mass);
  }
  const double wsum = std::accumulate(w.begin(), w.end(), 0.0);
  double fed_mass = 0.0;
  for (std::size_t k = 0; k < t.feed.size(); ++k) {
    t.feed[k].count = std::max(floor_count, static_cast<int>(std::lround(per_replicate * w[k] / wsum)));
    fed_mass += t.feed[k].count * t.feed[k].body_mass;
  }
  double coarse_share = 0.0;
  for (std::size_t j : fed) coarse_share += x.inflow_psd(static_cast<Eigen::Index>(j));
  t.mass_flow = o.mass_flow > 0.0 ? o.mass_flow : x.mass_flow * coarse_share;
  if (!(t.mass_flow > 0.0)) throw std::invalid_argument("the transfer point carries no flow (mass flow 0)");
  t.scene = builder->build(x, o, largest);
  const double feed_time = fed_mass / t.mass_flow;
  const double duration = feed_time + o.hold_time + 2.0;
  const std::uint32_t seed = o.seed + static_cast<std::uint32_t>(replicate);

  std::string y;
  y += fmt::format("# A transfer-point DEM scenario generated by sintertwin from the flowsheet node '{}' ({}), replicate {}.\n",
                   x.node, x.flowsheet, replicate);
  y += fmt::format("# Feed (by the matrix builder, not a factory): {:.6g} kg/s released in the slab centre {} half extents {}\n",
                   t.mass_flow, v3(t.scene.release), v3(t.scene.release_half));
  y += fmt::format("# with velocity {}; per class:", v3(t.scene.velocity));
  for (const auto& f : t.feed) y += fmt::format(" {} x {} ({:.6g} kg)", f.count, f.tmpl, f.body_mass);
  y += "\n";
  y += fmt::format("name: {}_r{}\ndescription: \"{}\"\n", x.node, replicate, t.scene.description);
  y += fmt::format("duration: {:.9g} s\ntime_step: {:.9g} s\nmax_speed: {:.9g} m/s\nseed: {}\n", duration, dt, t.scene.max_speed, seed);
  y += fmt::format("gravity: [{:.9g} m/s2, {:.9g} m/s2, {:.9g} m/s2]\n", t.scene.gravity.x(), t.scene.gravity.y(), t.scene.gravity.z());
  // a small fragment caught under a large body on a soft bed overlaps deeply before it is pushed out
  y += fmt::format("max_overlap_fraction: 0.9\nthreads: {}\n", o.threads);
  y += fmt::format("parameters: {}\n", o.parameters);
  y += "templates:\n";
  for (const auto& f : t.feed) {
    const double lo = c.lower(f.cls), hi = c.upper(f.cls);
    const double d = lo > 0.0 ? std::sqrt(lo * hi) : 0.5 * hi;
    y += fmt::format("  - {{name: {}, material: {}, shape: {{type: uv_sphere, diameter: {:.9g} mm, n_phi: {}, n_theta: {}}}, "
                     "density: {:.9g} kg/m3}}\n",
                     f.tmpl, o.bulk_material, d * 1e3, o.mesh, o.mesh, rho);
  }
  y += "walls:\n" + t.scene.walls;
  y += "breakage:\n";
  y += fmt::format("  material: {}\n  classes: [", x.material_file);
  for (std::size_t i = 0; i < c.size(); ++i) y += fmt::format("{}{:.9g} mm", i ? ", " : "", c.upper(i) * 1e3);
  y += fmt::format("]\n  fines_cut: {:.9g} mm\n  breakable: [", c.fines_cut() * 1e3);
  for (std::size_t k = 0; k < t.feed.size(); ++k) y += fmt::format("{}{{template: {}}}", k ? ", " : "", t.feed[k].tmpl);
  y += "]\n";
  y += o.levels > 0 ? fmt::format("  levels: {}\n", o.levels) : fmt::format("  breakable_down_to: {:.9g} mm\n", o.smallest_breakable * 1e3);
  y += fmt::format("  max_seeds: {}\n  min_volume_fraction: {:.9g}\n  delay: {}\n  seed: {}\n  temperature: {:.9g} degC\n",
                   o.max_seeds, o.min_volume_fraction, o.delay, seed, x.temperature - 273.15);
  if (!calibration.empty()) y += "  calibration: " + calibration + "\n";
  if (!pattern_cache.empty()) y += "  cache: " + pattern_cache + "\n";
  y += "output: {interval: 0.05 s, vtk: true}\n";
  t.yaml = y;
  return t;
}

}  // namespace st::coupling
