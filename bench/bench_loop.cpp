// Loop-closing costs: ORB on a 640x512 thermal frame, BoW transform, database query over N keyframes,
// vocabulary load, and a pose-graph solve over a chain of keyframes with one loop.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "thermomap/loop/keyframe_database.h"
#include "thermomap/loop/pose_graph.h"
#include "thermomap/loop/thermal_orb.h"
#include "thermomap/loop/vocabulary.h"

using namespace thermomap;

namespace {

ThermalFrame texturedFrame(int w = 640, int h = 512) {
  ThermalFrame f;
  f.width = w;
  f.height = h;
  f.counts.resize(std::size_t(w) * h);
  // TLinear 0.04 K/count: 7300 counts = 18.9 C, texture of a few kelvin.
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      f.counts[std::size_t(y) * w + x] = std::uint16_t(
          7300 + 60 * std::sin(0.05 * x + 0.3 * std::sin(0.02 * y)) * std::cos(0.07 * y) + 40 * std::sin(0.31 * x * y / 500.0) +
          ((x / 40 + y / 40) % 2) * 50);
  return f;
}

std::vector<std::vector<BinaryDescriptor>> randomImages(int n, int per, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<BinaryDescriptor> centres(2000);
  for (auto& c : centres)
    for (auto& w : c.bits) w = rng();
  std::uniform_int_distribution<std::size_t> pick(0, centres.size() - 1);
  std::uniform_int_distribution<int> bit(0, 255);
  std::vector<std::vector<BinaryDescriptor>> out(static_cast<std::size_t>(n));
  for (auto& im : out)
    for (int k = 0; k < per; ++k) {
      BinaryDescriptor d = centres[pick(rng)];
      for (int f = 0; f < 15; ++f) {
        const int b = bit(rng);
        d.setBit(b, !d.bit(b));
      }
      im.push_back(d);
    }
  return out;
}

const Vocabulary& vocabulary() {
  static const Vocabulary v = [] {
    const std::string path = defaultVocabularyPath();
    if (std::filesystem::exists(path)) return Vocabulary::load(path);
    VocabularyParams p;
    return Vocabulary::train(randomImages(100, 500, 1), p);
  }();
  return v;
}

void BM_ThermalOrb(benchmark::State& st) {
  const ThermalFrame f = texturedFrame();
  Radiometry r;
  for (auto _ : st) benchmark::DoNotOptimize(extractThermalOrb(f, r));
}
BENCHMARK(BM_ThermalOrb)->Unit(benchmark::kMillisecond);

void BM_BowTransform(benchmark::State& st) {
  const auto im = randomImages(1, 500, 2)[0];
  for (auto _ : st) benchmark::DoNotOptimize(vocabulary().transform(im));
}
BENCHMARK(BM_BowTransform)->Unit(benchmark::kMicrosecond);

void BM_DatabaseQuery(benchmark::State& st) {
  const auto images = randomImages(int(st.range(0)) + 1, 500, 3);
  KeyframeDatabase db;
  std::vector<BowVector> vs;
  for (const auto& im : images) vs.push_back(vocabulary().transform(im));
  for (std::size_t i = 0; i + 1 < vs.size(); ++i) db.add(int(i), std::int64_t(i) * 1000000000, vs[i]);
  LoopQueryParams P;
  for (auto _ : st) benchmark::DoNotOptimize(db.query(int(vs.size()) + 100, 0, vs.back(), vs[0], P));
}
BENCHMARK(BM_DatabaseQuery)->Arg(100)->Arg(1000)->Unit(benchmark::kMicrosecond);

void BM_VocabularyLoad(benchmark::State& st) {
  const std::string path = defaultVocabularyPath();
  if (!std::filesystem::exists(path)) {
    st.SkipWithError("default vocabulary missing");
    return;
  }
  for (auto _ : st) benchmark::DoNotOptimize(Vocabulary::load(path));
}
BENCHMARK(BM_VocabularyLoad)->Unit(benchmark::kMillisecond);

void BM_PoseGraphLoop(benchmark::State& st) {
  const int n = int(st.range(0));
  for (auto _ : st) {
    st.PauseTiming();
    PoseGraph g;
    SE3 T;
    for (int i = 0; i < n; ++i) {
      g.setNode(i, T * SE3(SO3::exp(Vec3(0, 0, 0.001 * i)), Vec3(0.01 * i, 0, 0)));
      if (i > 0) g.addEdge({i - 1, i, SE3(SO3::fromRPY(0, 0, 2 * M_PI / n), Vec3(1, 0, 0)), Mat6::Identity() * 1e4, false});
      T = T * SE3(SO3::fromRPY(0, 0, 2 * M_PI / n), Vec3(1, 0, 0));
    }
    g.addEdge({0, n - 1, SE3(SO3::fromRPY(0, 0, 2 * M_PI / n), Vec3(1, 0, 0)).inverse(), Mat6::Identity() * 1e4, true});
    st.ResumeTiming();
    benchmark::DoNotOptimize(g.optimize());
  }
}
BENCHMARK(BM_PoseGraphLoop)->Arg(200)->Arg(1000)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
