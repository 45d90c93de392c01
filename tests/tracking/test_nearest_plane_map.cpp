// The nearest-neighbour local map (nearest_plane_map.h) against a brute-force reference: the same downsampled
// points, the same nearest point with a normal, the same normals (PCA of the nearest neighbours), though the map
// computes a normal only when a query first reaches its point and answers a query with one block lookup.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <atomic>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <tuple>

#include "thermomap/tracking/cell_table.h"
#include "thermomap/tracking/nearest_plane_map.h"

using namespace thermomap;

namespace {

// A floor, two walls and a box, with 1 cm noise, plus scattered points (some isolated: no normal).
CameraPoints scene(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  std::normal_distribution<float> n(0, 0.01f);
  CameraPoints pts;
  for (int k = 0; k < 6000; ++k) pts.emplace_back(-4 + 8 * u(rng), -3 + 6 * u(rng), n(rng));        // floor z = 0
  for (int k = 0; k < 3000; ++k) pts.emplace_back(-4 + 8 * u(rng), 3 + n(rng), 2.5f * u(rng));      // wall y = 3
  for (int k = 0; k < 3000; ++k) pts.emplace_back(4 + n(rng), -3 + 6 * u(rng), 2.5f * u(rng));      // wall x = 4
  for (int k = 0; k < 800; ++k) pts.emplace_back(1 + 0.8f * u(rng), 1 + n(rng), 0.8f * u(rng));     // a box face
  for (int k = 0; k < 40; ++k) pts.emplace_back(-10 + 20 * u(rng), -10 + 20 * u(rng), 3 + 5 * u(rng));  // strays
  return pts;
}

struct Reference {
  std::vector<Eigen::Vector3f> down;
  std::vector<bool> has;
  std::vector<Eigen::Vector3d> normal;
};

Reference reference(const CameraPoints& pts, const NearestMapParams& P) {
  Reference R;
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3f, int>> voxels;
  std::vector<std::tuple<long, long, long>> first_seen;
  for (const auto& p : pts) {
    const auto key = std::make_tuple(long(std::floor(p.x() / P.voxel_m)), long(std::floor(p.y() / P.voxel_m)),
                                     long(std::floor(p.z() / P.voxel_m)));
    auto [it, fresh] = voxels.emplace(key, std::make_pair(Eigen::Vector3f::Zero().eval(), 0));
    if (fresh) first_seen.push_back(key);
    it->second.first += p;
    ++it->second.second;
  }
  for (const auto& k : first_seen) R.down.push_back(voxels[k].first / float(voxels[k].second));
  for (const auto& p : R.down) {
    std::vector<std::pair<float, std::size_t>> cand;
    for (std::size_t j = 0; j < R.down.size(); ++j) {
      const float d2 = (R.down[j] - p).squaredNorm();
      if (d2 <= P.normal_radius_m * P.normal_radius_m) cand.emplace_back(d2, j);
    }
    std::sort(cand.begin(), cand.end());
    if (cand.size() > std::size_t(P.normal_max_nn)) cand.resize(std::size_t(P.normal_max_nn));
    R.has.push_back(cand.size() >= 3);
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& c : cand) m += R.down[c.second].cast<double>();
    m /= double(std::max<std::size_t>(cand.size(), 1));
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& c : cand) {
      const Eigen::Vector3d d = R.down[c.second].cast<double>() - m;
      C += d * d.transpose();
    }
    R.normal.push_back(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvectors().col(0));
  }
  return R;
}

}  // namespace

TEST(NearestPlaneMap, MatchesABruteForceNearestNeighbourMap) {
  const NearestMapParams P;
  const CameraPoints pts = scene(3);
  const Reference R = reference(pts, P);
  const NearestPlaneMap map(pts, P);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  int matched = 0, unmatched = 0;
  for (int q = 0; q < 3000; ++q) {
    const Eigen::Vector3f base = pts[std::size_t(rng() % pts.size())];
    const Eigen::Vector3d p = base.cast<double>() + 0.25 * Eigen::Vector3d(u(rng), u(rng), u(rng));
    // Brute force: the nearest downsampled point with a normal, within radius_m.
    double best = P.radius_m * P.radius_m;
    int bi = -1;
    for (std::size_t j = 0; j < R.down.size(); ++j) {
      const double d2 = (R.down[j].cast<double>() - p).squaredNorm();
      if (R.has[j] && d2 < best) {
        best = d2;
        bi = int(j);
      }
    }
    Eigen::Vector3d c, n;
    const bool ok = map.match(p, Eigen::Vector3d::Zero(), 0.9, c, n);
    ASSERT_EQ(ok, bi >= 0) << "query " << q;
    if (!ok) {
      ++unmatched;
      continue;
    }
    ++matched;
    EXPECT_LT((c - R.down[std::size_t(bi)].cast<double>()).norm(), 1e-5) << "query " << q;
    EXPECT_GT(std::abs(n.dot(R.normal[std::size_t(bi)])), 1 - 1e-6) << "query " << q;
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
  }
  EXPECT_GT(matched, 2000);
  EXPECT_GT(unmatched, 10);  // queries off the surfaces and near the strays find nothing
  // Every normal at once (what the map would have built before): the same count as the reference's.
  EXPECT_EQ(map.planes(), std::size_t(std::count(R.has.begin(), R.has.end(), true)));
}

TEST(NearestPlaneMap, OrientationTestRejectsACrossingNormal) {
  const NearestMapParams P;
  const NearestPlaneMap map(scene(4), P);
  Eigen::Vector3d c, n;
  // A floor point whose own normal is horizontal is not matched to the floor.
  EXPECT_TRUE(map.match(Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(0, 0, 1), 0.9, c, n));
  EXPECT_GT(std::abs(n.z()), 0.95);
  EXPECT_FALSE(map.match(Eigen::Vector3d(0, 0, 0.02), Eigen::Vector3d(1, 0, 0), 0.9, c, n));
}

TEST(CellTable, InsertsFindsAndGrowsPastItsSize) {
  CellTable t;
  t.reset(4);
  for (std::int64_t k = 0; k < 1000; ++k) {
    auto [v, fresh] = t.emplace(k * 7919, std::uint32_t(k));
    EXPECT_TRUE(fresh);
    EXPECT_EQ(*v, std::uint32_t(k));
  }
  EXPECT_EQ(t.size(), 1000u);
  EXPECT_FALSE(t.emplace(7919 * 5, 77).second);  // present: the stored value is kept
  for (std::int64_t k = 0; k < 1000; ++k) {
    const std::uint32_t* v = t.find(k * 7919);
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(*v, std::uint32_t(k));
  }
  EXPECT_EQ(t.find(3), nullptr);
}

// The local-map worker computes ahead the normals a frame's queries will reach while the tracker matches them
// (NearestPlaneMap::computeNormalsAhead, local_map_worker.cpp): whichever thread computes a normal, and whether
// it was computed ahead or at its first query, the matches must be those of a map that computed every normal
// lazily on the matching thread, bit for bit.
TEST(NearestPlaneMap, NormalsComputedAheadOnAnotherThreadGiveTheSameMatches) {
  const NearestMapParams P;
  const CameraPoints pts = scene(5);
  const NearestPlaneMap lazy(pts, P);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Eigen::Vector3d> queries;
  for (int q = 0; q < 3000; ++q)
    queries.push_back(pts[std::size_t(rng() % pts.size())].cast<double>() +
                      0.25 * Eigen::Vector3d(u(rng), u(rng), u(rng)));
  // Ahead at the queries themselves, and at the queries moved by 5 cm (a predicted pose a little off): then some
  // normals the matches need are not computed ahead and some computed ahead are never needed.
  std::vector<Eigen::Vector3f> exact, moved;
  for (const auto& q : queries) {
    exact.push_back(q.cast<float>());
    moved.push_back((q + Eigen::Vector3d(0.05, -0.03, 0.02)).cast<float>());
  }
  // 0: ahead on another thread while matching; 1: the same, stopped early (the next frame's request);
  // 2: ahead at the moved points; 3: ahead finished before the first match.
  for (int mode = 0; mode < 4; ++mode) {
    SCOPED_TRACE(mode);
    const NearestPlaneMap ahead(pts, P);
    std::atomic<bool> stop(false);
    std::size_t computed = 0;
    auto pass = [&] { computed = ahead.computeNormalsAhead(mode == 2 ? moved : exact, &stop); };
    std::thread worker;
    if (mode == 3) pass();
    else worker = std::thread(pass);
    int matched = 0;
    for (std::size_t q = 0; q < queries.size(); ++q) {
      if (mode == 1 && q == 100) stop = true;  // the rest left to the queries
      Eigen::Vector3d c0, n0, c1, n1;
      const bool ok0 = lazy.match(queries[q], Eigen::Vector3d::Zero(), 0.9, c0, n0);
      const bool ok1 = ahead.match(queries[q], Eigen::Vector3d::Zero(), 0.9, c1, n1);
      ASSERT_EQ(ok0, ok1) << "query " << q;
      if (!ok0) continue;
      ++matched;
      EXPECT_EQ(c0, c1) << "query " << q;
      EXPECT_EQ(n0, n1) << "query " << q;
    }
    if (worker.joinable()) worker.join();
    EXPECT_GT(matched, 2000);
    if (mode == 3) {
      EXPECT_GT(computed, 500u);  // it did compute them (so the matches above used its normals)
    }
    EXPECT_EQ(ahead.planes(), lazy.planes());
  }
}

TEST(CellTable, FloorToIntIsStdFloor) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(-3000, 3000);
  std::vector<float> xs = {0.f, -0.f, 1.f, -1.f, 0.5f, -0.5f, -1e-30f, 1e-30f, 16777216.f, -16777217.f, 3e9f, -3e9f,
                           1e30f, -1e30f, std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
  for (int k = 0; k < 100000; ++k) xs.push_back(u(rng));
  for (int k = -2000; k <= 2000; ++k) xs.push_back(float(k) * 0.25f);  // exact cell edges
  for (const float x : xs) EXPECT_EQ(floorToInt(x), std::int64_t(std::floor(x))) << x;
}

// Voxel keys as the maps pack them (a brick of neighbouring voxels, negative coordinates included), which the
// table places near each other: every key found again, none invented.
TEST(CellTable, FindsNeighbouringVoxelKeys) {
  auto key3 = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return ((x & 0x1FFFFF) << 42) | ((y & 0x1FFFFF) << 21) | (z & 0x1FFFFF);
  };
  CellTable t;
  t.reset(100);
  std::uint32_t v = 0;
  for (int x = -20; x < 20; ++x)
    for (int y = -20; y < 20; ++y)
      for (int z = -3; z < 3; ++z) EXPECT_TRUE(t.emplace(key3(x, y, z), v++).second);
  EXPECT_EQ(t.size(), std::size_t(v));
  v = 0;
  for (int x = -20; x < 20; ++x)
    for (int y = -20; y < 20; ++y)
      for (int z = -3; z < 3; ++z) {
        const std::uint32_t* f = t.find(key3(x, y, z));
        ASSERT_NE(f, nullptr);
        EXPECT_EQ(*f, v++);
      }
  EXPECT_EQ(t.find(key3(0, 0, 3)), nullptr);
  EXPECT_EQ(t.find(key3(20, 0, 0)), nullptr);
}
