// The breakage model (issue 4): Voronoi breakage patterns first. Volume and mass conservation,
// convexity, fragment count, tiling and determinism over many seeds and parent shapes.
#include <gtest/gtest.h>

#include <random>

#include "dem/tessellation.hpp"

using namespace st::dem;

namespace {

struct ParentCase {
  std::string name;
  TriMesh mesh;
};

std::vector<ParentCase> parents() {
  return {{"uv_sphere_18", uv_sphere(0.040, 18, 18)},
          {"uv_sphere_8", uv_sphere(0.050, 8, 6)},
          {"ellipsoid", ellipsoid(0.026, 0.032, 0.040, 12, 10)},
          {"box", box(0.04, 0.03, 0.02)}};
}

/// True if p is inside (or on) the convex mesh, within tol.
bool inside(const TriMesh& m, const Vec3& p, double tol) {
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[static_cast<std::size_t>(t[0])], &b = m.vertices[static_cast<std::size_t>(t[1])],
               &c = m.vertices[static_cast<std::size_t>(t[2])];
    if ((b - a).cross(c - a).normalized().dot(p - a) > tol) return false;
  }
  return true;
}

TEST(Tessellation, FragmentsAreConvexAndConserveVolumeOverManySeedsAndShapes) {
  int patterns = 0;
  for (const auto& parent : parents()) {
    const double v0 = mass_properties(parent.mesh).volume;
    for (int s : {2, 3, 5, 8, 20, 40}) {
      for (std::uint32_t seed = 1; seed <= 6; ++seed) {
        const auto frags = tessellate(parent.mesh, {s, seed, 0.0});  // no sliver merge: exactly s
        ASSERT_EQ(frags.size(), static_cast<std::size_t>(s)) << parent.name;
        double sum = 0.0;
        Vec3 moment = Vec3::Zero();
        for (const auto& f : frags) {
          ASSERT_GT(f.volume, 0.0);
          EXPECT_NO_THROW(ConvexPolyhedron::from_mesh(f.mesh)) << parent.name << " s=" << s << " seed=" << seed;  // closed, convex
          sum += f.volume;
          moment += f.volume * f.centroid;
        }
        EXPECT_NEAR(sum / v0, 1.0, 1e-9) << parent.name << " s=" << s << " seed=" << seed;
        // the fragments' centre of mass is the parent's (the parent mesh is not centred: compare)
        EXPECT_LT((moment / sum - mass_properties(parent.mesh).centroid).norm(), 1e-9 * 0.05) << parent.name;
        ++patterns;
      }
    }
  }
  EXPECT_EQ(patterns, 4 * 6 * 6);
}

TEST(Tessellation, FragmentsTileTheParent) {
  // every random point of the parent lies in exactly one fragment (up to points on shared faces)
  const TriMesh parent = uv_sphere(0.040, 18, 18);
  const auto frags = tessellate(parent, {12, 7, 0.0});
  std::mt19937 rng(11);
  const auto points = random_seeds_inside(parent, 4000, rng);
  int once = 0;
  for (const Vec3& p : points) {
    int n = 0;
    for (const auto& f : frags) n += inside(f.mesh, p, 1e-12) ? 1 : 0;
    once += n == 1 ? 1 : 0;
  }
  EXPECT_EQ(once, 4000);
}

TEST(Tessellation, SameSeedSameFragmentsOtherSeedOthers) {
  const TriMesh parent = ellipsoid(0.026, 0.032, 0.040);
  const auto a = tessellate(parent, {6, 3, 0.1}), b = tessellate(parent, {6, 3, 0.1}), c = tessellate(parent, {6, 4, 0.1});
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].mesh.vertices, b[k].mesh.vertices);
    EXPECT_EQ(a[k].volume, b[k].volume);
  }
  EXPECT_NE(a[0].centroid, c[0].centroid);
}

TEST(Tessellation, SliversMergeIntoTheirNeighbours) {
  const TriMesh parent = uv_sphere(0.040, 18, 18);
  const double v0 = mass_properties(parent).volume;
  int merged = 0;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    const auto frags = tessellate(parent, {10, seed, 0.3});
    double sum = 0.0;
    for (const auto& f : frags) sum += f.volume;
    const double mean = sum / static_cast<double>(frags.size());
    for (const auto& f : frags) EXPECT_GE(f.volume, 0.3 * mean);
    EXPECT_NEAR(sum / v0, 1.0, 1e-9);
    EXPECT_LE(frags.size(), 10u);
    merged += frags.size() < 10 ? 1 : 0;
  }
  EXPECT_GT(merged, 0);  // 0.3 of the mean is strict enough that some patterns lose a seed
}

TEST(Tessellation, CellsOfAKnownSplitAreExact) {
  // two seeds mirrored about x = 0 halve a centred box exactly
  const TriMesh parent = box(0.04, 0.02, 0.02);
  const auto cells = voronoi_cells(parent, {Vec3(-0.01, 0.001, 0), Vec3(0.01, 0.001, 0)});
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_NEAR(mass_properties(cells[0]).volume, 0.02 * 0.02 * 0.02, 1e-18);
  EXPECT_NEAR(mass_properties(cells[0]).centroid.x(), -0.01, 1e-15);
  EXPECT_NEAR(mass_properties(cells[1]).centroid.x(), 0.01, 1e-15);
}

TEST(Tessellation, SeedCountFollowsEquation10_1) {
  EXPECT_EQ(seeds_for_fraction(0.047, 0.047 / 2.0), 2);
  EXPECT_EQ(seeds_for_fraction(0.047, 0.0049), 10);  // 47 g into ~5 g fragments
  EXPECT_EQ(seeds_for_fraction(0.01, 0.047), 1);
  EXPECT_THROW(seeds_for_fraction(0.0, 1.0), std::invalid_argument);
}

}  // namespace
