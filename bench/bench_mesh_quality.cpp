// Mesh quality of every method (tsdf, greedy, poisson), each textured with the thermal atlas, on the small
// simulated scenes of tests/mapping/mesh_scenes.h (room, tunnel segment, facade with a 10 cm painted stripe;
// fast camera, ground-truth poses), against the simulator's ray-cast truth (tests/mapping/mesh_metrics.h):
//   covered      fraction of the surface the camera saw within 5 m that the mesh covers within 5 cm
//   wall_piece   worst largest-connected-piece fraction over the walls (room: wall; tunnel: concrete, face;
//                facade: render)
//   median_mm    median mesh-to-surface distance (area-sampled), invented: fraction farther than 10 cm
//   texel_err_k  median |atlas - simulated apparent temperature| at covered samples
//   stripe       facade: atlas contrast of the stripe / true contrast
// Time: mesh + atlas (CPU of this process). `bench_mesh_quality --benchmark_counters_tabular=true`.
#include <benchmark/benchmark.h>

#include <memory>

#include "../tests/mapping/mesh_scenes.h"
#include "thermomap/mapping/mesher.h"

using namespace thermomap;

namespace {

struct Scene {
  simmap::SimMap sim;
  std::unique_ptr<MapBuilder> builder;
  std::vector<std::string> walls;
};

const Scene& scene(int which) {
  static std::unique_ptr<Scene> cache[3];
  if (!cache[which]) {
    auto s = std::make_unique<Scene>();
    if (which == 0) s->sim = meshscenes::simulateYaml("room", meshscenes::kRoom, 8.0), s->walls = {"wall"};
    if (which == 1) s->sim = meshscenes::simulateYaml("tunnel", meshscenes::kTunnel, 7.0), s->walls = {"concrete", "face"};
    if (which == 2) s->sim = meshscenes::simulateYaml("facade", meshscenes::kFacade, 3.4), s->walls = {"render"};
    s->builder = std::make_unique<MapBuilder>(s->sim.setup.calibration());
    for (const auto& kf : s->sim.keyframes) s->builder->addKeyframe(kf);
    s->builder->fused();  // shared by every method, not timed
    cache[which] = std::move(s);
  }
  return *cache[which];
}

void meshQuality(benchmark::State& state, int which, MeshMethod method) {
  const Scene& s = scene(which);
  MeshParams mp;
  mp.method = method;
  ThermoMesh mesh;
  TexturedMesh tex;
  for (auto _ : state) {
    mesh = buildMesh(*s.builder, mp);
    tex = buildTextureAtlas(mesh, *s.builder);
  }
  const meshq::Quality q = meshq::measure(s.sim, mesh, &tex);
  double piece = 1;
  for (const auto& w : s.walls) piece = std::min(piece, q.groups.count(w) ? q.groups.at(w).largest_piece : 0.0);
  state.counters["covered"] = q.covered;
  state.counters["wall_piece"] = piece;
  state.counters["median_mm"] = 1000 * q.median_vertex_m;
  state.counters["invented"] = q.invented;
  state.counters["texel_err_k"] = q.texel_median_err_k;
  state.counters["triangles"] = double(q.triangles);
  if (which == 2) {
    const meshscenes::StripeContrast c = meshscenes::facadeStripeContrast(s.sim, mesh, tex);
    state.counters["stripe"] = c.atlas_k / c.true_k;
  }
}

void BM_Room(benchmark::State& st) { meshQuality(st, 0, MeshMethod(st.range(0))); }
void BM_Tunnel(benchmark::State& st) { meshQuality(st, 1, MeshMethod(st.range(0))); }
void BM_Facade(benchmark::State& st) { meshQuality(st, 2, MeshMethod(st.range(0))); }

// range(0): MeshMethod (0 greedy, 1 poisson, 2 tsdf)
#define TM_METHODS ->Arg(int(MeshMethod::Tsdf))->Arg(int(MeshMethod::GreedyProjection))->Arg(int(MeshMethod::Poisson))
BENCHMARK(BM_Room) TM_METHODS->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Tunnel) TM_METHODS->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK(BM_Facade) TM_METHODS->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
