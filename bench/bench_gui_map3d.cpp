// The inspection targets of the map view (issue 16), under Xvfb software OpenGL (Mesa llvmpipe) when there is
// no display:
// - BM_MapOrbit: one orbit step (the camera turns 3 degrees about the focal point, then a render, as a drag
//   does) on a 1 M-point map while the camera moves (the level-of-detail subsample), with eye-dome lighting on
//   (it is off while the camera moves), and on a 1 M-triangle textured mesh; fps = 1000 / ms_per_frame. Target
//   >= 10 fps. BM_MapStillFrame: the still frame without / with eye-dome lighting (the full 400 k points drawn).
// - BM_MapPick: one pick (what a click does: the ray through the pixel, the cloud's 1 M points or the mesh's
//   1 M triangles, the distance to the path) in ms. Target <= 50 ms.
#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QSettings>
#include <QTemporaryDir>
#include <QTimer>
#include <cmath>
#include <functional>
#include <memory>

#include <benchmark/benchmark.h>

#include "gui_bench_main.h"
#include "thermomap/gui/app_setup.h"
#include "thermomap/gui/map_view.h"
#include "thermomap/mapping/texture_atlas.h"

using namespace thermomap;
using namespace thermomap::gui;

namespace {

void waitFor(const std::function<bool()>& done, int timeout_ms) {
  QElapsedTimer t;
  t.start();
  while (!done() && t.elapsed() < timeout_ms) {
    QEventLoop loop;
    QTimer::singleShot(10, &loop, &QEventLoop::quit);
    loop.exec();
  }
}

// A 1 M-point map shaped like a street: two facades 12 m apart, 100 m long, 8 m high, and the road, with a
// temperature field; the rig path down the middle. Map frame: x right, y down, z forward.
std::shared_ptr<ThermoCloud> streetCloud(std::size_t n) {
  auto c = std::make_shared<ThermoCloud>();
  c->reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double u = double(i % 1000) / 1000.0, v = double(i / 1000 % 1000) / 1000.0;
    const int part = int(i % 3);
    Eigen::Vector3f p;
    if (part == 2) p = Eigen::Vector3f(float(-6 + 12 * u), 1.6f, float(100 * v));      // road
    else p = Eigen::Vector3f(part == 0 ? -6.f : 6.f, float(1.6 - 8 * u), float(100 * v));  // facades
    c->push_back(p, float(285.0 + 8.0 * u + 2.0 * std::sin(v * 40.0)), std::uint16_t(1 + i % 4));
  }
  return c;
}

// A regular grid mesh of ~n triangles on the two facades, with a 2048 x 1024 atlas.
std::shared_ptr<TexturedMesh> streetMesh(std::size_t n) {
  auto m = std::make_shared<TexturedMesh>();
  const int cols = int(std::sqrt(double(n) / 4.0)), rows = cols;  // 2 facades x 2 triangles per cell
  m->width = 2048, m->height = 1024;
  m->atlas_k.resize(std::size_t(m->width) * std::size_t(m->height));
  for (std::size_t i = 0; i < m->atlas_k.size(); ++i) m->atlas_k[i] = float(285.0 + double(i % 2048) * 0.004);
  for (int f = 0; f < 2; ++f) {
    const auto base = std::uint32_t(m->vertices.size());
    for (int r = 0; r <= rows; ++r)
      for (int c = 0; c <= cols; ++c) {
        const float u = float(c) / float(cols), v = float(r) / float(rows);
        m->vertices.emplace_back(f == 0 ? -6.f : 6.f, 1.6f - 8.f * v, 100.f * u);
        m->normals.emplace_back(f == 0 ? 1.f : -1.f, 0.f, 0.f);
        m->uv.emplace_back(0.5f * (float(f) + u), v);
        m->source_vertex.push_back(std::uint32_t(m->source_vertex.size()));
      }
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        const int a = int(base) + r * (cols + 1) + c, b = a + 1, d = a + cols + 1, e = d + 1;
        m->triangles.emplace_back(a, b, e);
        m->triangles.emplace_back(a, e, d);
        m->face_view.push_back(0);
        m->face_view.push_back(0);
      }
  }
  return m;
}

std::vector<Eigen::Vector3d> streetPath() {
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i <= 1000; ++i) p.emplace_back(0.0, 0.0, 0.1 * i);
  return p;
}

struct Fixture {
  MapView v;
  explicit Fixture(bool mesh) {
    v.resize(900, 700);
    v.show();
    waitFor([&] { return v.isVisible(); }, 10000);
    waitFor([] { return false; }, 300);
    auto cloud = streetCloud(1000000);
    v.setCloud(cloud);
    v.setPickCloud(cloud);
    v.setTrajectory(streetPath());
    if (mesh) v.setTexturedMesh(streetMesh(1000000));
    v.setCameraPreset(MapView::CameraPreset::FitAll);
    v.renderImmediately();  // first upload of the arrays, the shaders
  }
  // The camera turned by `deg` about the focal point (the up axis), as an orbit drag does.
  void orbit(double deg) {
    const CameraSnapshot c = v.camera();
    const double a = deg * 3.14159265358979 / 180.0;
    const Eigen::Vector3d up = c.up.normalized();
    const Eigen::Vector3d e = Eigen::AngleAxisd(a, up) * (c.eye - c.focal) + c.focal;
    v.setCameraPose(e, c.focal, up);
  }
};

void BM_MapOrbit(benchmark::State& state) {
  const bool edl = state.range(0) == 1, mesh = state.range(0) == 2;
  Fixture f(mesh);
  f.v.setEyeDomeLighting(edl);
  f.v.simulateInteraction(true);  // the camera moves: the level-of-detail subsample
  f.v.renderImmediately();
  double total = 0, worst = 0;
  for (auto _ : state) {
    f.orbit(3.0);
    const double ms = f.v.renderImmediately();
    total += ms;
    worst = std::max(worst, ms);
    state.SetIterationTime(ms * 1e-3);
  }
  f.v.simulateInteraction(false);
  const double mean = total / double(state.iterations());
  state.counters["ms_per_frame"] = mean;
  state.counters["fps"] = 1000.0 / mean;
  state.counters["max_ms"] = worst;
  state.counters["points_drawn"] = double(mesh ? 0 : f.v.lodPointCount());
  state.counters["triangles"] = double(f.v.meshTriangleCount());
  state.counters["software_gl"] = f.v.softwareOpenGL() ? 1 : 0;
}
BENCHMARK(BM_MapOrbit)->Arg(0)->Arg(1)->Arg(2)->Iterations(30)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_MapStillFrame(benchmark::State& state) {
  Fixture f(false);
  f.v.setEyeDomeLighting(state.range(0) == 1);
  f.v.renderImmediately();
  double total = 0;
  for (auto _ : state) {
    f.orbit(3.0);
    const double ms = f.v.renderImmediately();
    total += ms;
    state.SetIterationTime(ms * 1e-3);
  }
  state.counters["ms_per_frame"] = total / double(state.iterations());
  state.counters["points_drawn"] = double(f.v.displayedPointCount());
}
BENCHMARK(BM_MapStillFrame)->Arg(0)->Arg(1)->Iterations(10)->UseManualTime()->Unit(benchmark::kMillisecond);

void BM_MapPick(benchmark::State& state) {
  const bool mesh = state.range(0) == 1;
  Fixture f(mesh);
  f.v.setCameraPose(Eigen::Vector3d(0, 0, -5), Eigen::Vector3d(3, 0, 20), Eigen::Vector3d(0, -1, 0));
  f.v.renderImmediately();
  const int w = f.v.width(), h = f.v.height();
  int k = 0, hits = 0;
  double total = 0, worst = 0;
  for (auto _ : state) {
    const QPoint p(w / 4 + (k * 37) % (w / 2), h / 4 + (k * 53) % (h / 2));
    QElapsedTimer t;
    t.start();
    const PickResult r = f.v.pickAt(p);
    const double ms = double(t.nsecsElapsed()) * 1e-6;
    hits += r.hit;
    total += ms;
    worst = std::max(worst, ms);
    state.SetIterationTime(ms * 1e-3);
    ++k;
  }
  state.counters["ms_per_pick"] = total / double(state.iterations());
  state.counters["max_ms"] = worst;
  state.counters["hit_fraction"] = double(hits) / double(state.iterations());
  state.counters["elements"] = mesh ? double(f.v.meshTriangleCount()) : 1e6;
}
BENCHMARK(BM_MapPick)->Arg(0)->Arg(1)->Iterations(20)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) { return thermomap::bench::runGuiBenchmarks(argc, argv, "bench_gui_map3d"); }
