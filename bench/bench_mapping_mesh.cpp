// Mesh method comparison on building-corridor (fast, 4 s, ground-truth poses, as test_mapping_sim): greedy
// projection (k = 60 and 30 nearest neighbours) against Poisson, on the same fused map. Counters: median
// vertex distance to the true surface (rays along the vertex normal against the scene), invented surface
// (vertices more than 5 cm from any true surface), coverage (well-supported map points with a mesh vertex
// within 2 voxels; holes lower it), vertices, triangles. Time: buildMesh only (the fused map is shared with
// the cloud and computed before).
#include <benchmark/benchmark.h>

#include <chrono>
#include <unordered_map>

#include "../tests/mapping/sim_map_fixture.h"
#include "thermomap/mapping/mesher.h"

using namespace thermomap;

namespace {

struct Corridor {
  simmap::SimMap sim;
  std::unique_ptr<MapBuilder> builder;
};

const Corridor& corridor() {
  static Corridor* c = [] {
    auto* k = new Corridor;
    sim::SimOptions o;
    o.scene = "building-corridor";
    o.fast = true;
    o.seed = 7;
    k->sim = simmap::simulateKeyframes(o, 4.0, 0.4);
    k->builder = std::make_unique<MapBuilder>(k->sim.setup.calibration());
    for (const auto& kf : k->sim.keyframes) k->builder->addKeyframe(kf);
    k->builder->fused();
    return k;
  }();
  return *c;
}

// Fraction of well-supported map points with a mesh vertex within `reach`.
double coverage(const MapBuilder::Geometry& g, const ThermoMesh& mesh, float reach) {
  const float inv = 1.f / reach;
  auto key = [inv](const Eigen::Vector3f& p, int dx, int dy, int dz) {
    const auto q = [inv](float v, int o) { return std::int64_t(std::floor(v * inv)) + o; };
    return (q(p.x(), dx) * 73856093) ^ (q(p.y(), dy) * 19349663) ^ (q(p.z(), dz) * 83492791);
  };
  std::unordered_multimap<std::int64_t, std::uint32_t> grid;
  for (std::size_t i = 0; i < mesh.vertexCount(); ++i) grid.emplace(key(mesh.vertices[i], 0, 0, 0), std::uint32_t(i));
  std::size_t n = 0, covered = 0;
  for (std::size_t i = 0; i < g.xyz.size(); ++i) {
    if (g.support[i] < 2) continue;
    ++n;
    bool hit = false;
    for (int dx = -1; dx <= 1 && !hit; ++dx)
      for (int dy = -1; dy <= 1 && !hit; ++dy)
        for (int dz = -1; dz <= 1 && !hit; ++dz) {
          auto r = grid.equal_range(key(g.xyz[i], dx, dy, dz));
          for (auto it = r.first; it != r.second && !hit; ++it)
            hit = (mesh.vertices[it->second] - g.xyz[i]).norm() <= reach;
        }
    covered += hit;
  }
  return n ? double(covered) / double(n) : 0.0;
}

void meshBench(benchmark::State& state, MeshMethod method, int k) {
  const Corridor& c = corridor();
  MeshParams mp;
  mp.method = method;
  mp.max_neighbours = k;
  ThermoMesh mesh;
  MeshReport rep;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    mesh = buildMesh(*c.builder, mp, {}, &rep);
    state.SetIterationTime(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> d = simmap::vertexSurfaceDistances(c.sim, mesh, c.sim.keyframe_times.front());
  std::vector<double> sorted = d;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  state.counters["median_dist_mm"] = 1000.0 * sorted[sorted.size() / 2];
  state.counters["invented_pct"] =
      100.0 * double(std::count_if(d.begin(), d.end(), [](double x) { return x > 0.05; })) / double(d.size());
  state.counters["coverage_pct"] = 100.0 * coverage(*c.builder->sharedGeometry(), mesh, 0.10f);
  state.counters["vertices"] = double(mesh.vertexCount());
  state.counters["triangles"] = double(mesh.triangleCount());
  std::size_t seen = 0;
  for (float t : mesh.temp_k) seen += std::isfinite(t);
  state.counters["with_temp_pct"] = 100.0 * double(seen) / double(std::max<std::size_t>(1, mesh.vertexCount()));
}

}  // namespace

static void BM_MeshCorridorGreedy(benchmark::State& state) {
  meshBench(state, MeshMethod::GreedyProjection, int(state.range(0)));
}
BENCHMARK(BM_MeshCorridorGreedy)->Arg(60)->Arg(30)->Iterations(3)->UseManualTime()->Unit(benchmark::kMillisecond);

static void BM_MeshCorridorPoisson(benchmark::State& state) { meshBench(state, MeshMethod::Poisson, 60); }
BENCHMARK(BM_MeshCorridorPoisson)->Iterations(3)->UseManualTime()->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
