// Per-frame costs of core/geometry on a 640x512 thermal frame: the pyramid (4 levels, with gradients)
// that tracking builds for every frame, gradients alone, and raw counts -> kelvin.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "thermomap/geometry/image.h"
#include "thermomap/geometry/radiometry.h"

using namespace thermomap;

namespace {

constexpr int kW = 640, kH = 512;

// Outdoor raw frame statistics (FLIR Duo Pro R: ~334 counts of span around 2681).
std::vector<uint16_t> rawFrame() {
  std::vector<uint16_t> counts(std::size_t(kW) * kH);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> d(2520, 2854);
  for (auto& c : counts) c = uint16_t(d(rng));
  return counts;
}

Radiometry duoProR() {
  Radiometry r;
  r.mode = Radiometry::Mode::Planck;
  r.planck = PlanckConstants{364058, 1428, 1, -228, 1};
  r.emissivity = 0.94;
  r.reflected_temp_k = 20.0 + kZeroCelsiusK;
  return r;
}

void BM_PyramidBuild4WithGradients(benchmark::State& state) {
  const auto counts = rawFrame();
  const ImageF base = ImageF::fromCounts(counts.data(), kW, kH);
  for (auto _ : state) {
    Pyramid p = Pyramid::build(base, 4, true);
    benchmark::DoNotOptimize(p.levels.back().data.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_PyramidBuild4WithGradients)->Unit(benchmark::kMicrosecond);

void BM_PyramidRebuild4WithGradients(benchmark::State& state) {
  const auto counts = rawFrame();
  const ImageF base = ImageF::fromCounts(counts.data(), kW, kH);
  Pyramid p;
  for (auto _ : state) {
    p.rebuild(base, 4, true);
    benchmark::DoNotOptimize(p.levels.back().data.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_PyramidRebuild4WithGradients)->Unit(benchmark::kMicrosecond);

void BM_PyramidBuild4NoGradients(benchmark::State& state) {
  const auto counts = rawFrame();
  const ImageF base = ImageF::fromCounts(counts.data(), kW, kH);
  for (auto _ : state) {
    Pyramid p = Pyramid::build(base, 4, false);
    benchmark::DoNotOptimize(p.levels.back().data.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_PyramidBuild4NoGradients)->Unit(benchmark::kMicrosecond);

void BM_Downsample2x2(benchmark::State& state) {
  const auto counts = rawFrame();
  const ImageF base = ImageF::fromCounts(counts.data(), kW, kH);
  for (auto _ : state) {
    ImageF half = downsample2x2(base);
    benchmark::DoNotOptimize(half.data.data());
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_Downsample2x2)->Unit(benchmark::kMicrosecond);

void BM_Gradients(benchmark::State& state) {
  const auto counts = rawFrame();
  const ImageF base = ImageF::fromCounts(counts.data(), kW, kH);
  ImageF gx, gy;
  for (auto _ : state) {
    gradients(base, gx, gy);
    benchmark::DoNotOptimize(gx.data.data());
    benchmark::DoNotOptimize(gy.data.data());
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_Gradients)->Unit(benchmark::kMicrosecond);

void BM_CountsToKelvinPlanckU16(benchmark::State& state) {
  const auto counts = rawFrame();
  const Radiometry r = duoProR();
  std::vector<float> kelvin(counts.size());
  for (auto _ : state) {
    r.countsToKelvin(counts.data(), kelvin.data(), counts.size());
    benchmark::DoNotOptimize(kelvin.data());
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_CountsToKelvinPlanckU16)->Unit(benchmark::kMicrosecond);

void BM_CountsToKelvinPlanckFloat(benchmark::State& state) {
  const auto counts = rawFrame();
  const std::vector<float> as_float(counts.begin(), counts.end());
  const Radiometry r = duoProR();
  std::vector<float> kelvin(counts.size());
  for (auto _ : state) {
    r.countsToKelvin(as_float.data(), kelvin.data(), as_float.size());
    benchmark::DoNotOptimize(kelvin.data());
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_CountsToKelvinPlanckFloat)->Unit(benchmark::kMicrosecond);

void BM_CountsToKelvinTLinear(benchmark::State& state) {
  const auto counts = rawFrame();
  Radiometry r;
  r.kelvin_per_count = 0.04;
  std::vector<float> kelvin(counts.size());
  for (auto _ : state) {
    r.countsToKelvin(counts.data(), kelvin.data(), counts.size());
    benchmark::DoNotOptimize(kelvin.data());
  }
  state.SetItemsProcessed(state.iterations() * kW * kH);
}
BENCHMARK(BM_CountsToKelvinTLinear)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
