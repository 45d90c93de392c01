// PNG top view of an evaluation (encoded by io/png.h).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "thermomap/engine/trajectory_eval.h"
#include "thermomap/io/png.h"
#include "thermomap/io/types.h"

namespace thermomap {

namespace {
struct Canvas {
  int w, h;
  std::vector<unsigned char> rgb;
  Canvas(int w_, int h_) : w(w_), h(h_), rgb(std::size_t(w_) * h_ * 3, 255) {}
  void dot(int x, int y, const unsigned char c[3], int r) {
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int X = x + dx, Y = y + dy;
        if (X < 0 || Y < 0 || X >= w || Y >= h || dx * dx + dy * dy > r * r) continue;
        unsigned char* p = &rgb[(std::size_t(Y) * w + X) * 3];
        p[0] = c[0];
        p[1] = c[1];
        p[2] = c[2];
      }
  }
  void line(double x0, double y0, double x1, double y1, const unsigned char c[3], int r) {
    const int n = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int i = 0; i <= n; ++i) {
      const double s = double(i) / n;
      dot(int(std::lround(x0 + s * (x1 - x0))), int(std::lround(y0 + s * (y1 - y0))), c, r);
    }
  }
};

void ramp(double t, unsigned char c[3]) {  // blue -> green -> yellow -> red
  t = std::clamp(t, 0.0, 1.0);
  const double r = std::clamp(2.0 * t, 0.0, 1.0), g = t < 0.5 ? 2.0 * t : 2.0 - 2.0 * t + 0.3,
               b = std::clamp(1.0 - 2.0 * t, 0.0, 1.0);
  c[0] = (unsigned char)(255 * r);
  c[1] = (unsigned char)(255 * std::clamp(g, 0.0, 1.0));
  c[2] = (unsigned char)(255 * b);
}
}  // namespace

void writeTrajectoryPlotPng(const std::string& path, const EvalResult& r, int width, int height) {
  Canvas cv(width, height);
  // The two axes of largest extent of the reference (for a camera frame: x and z; for a world frame: x, y).
  Vec3 lo = Vec3::Constant(1e30), hi = Vec3::Constant(-1e30);
  for (const auto& p : r.ref_positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const auto& p : r.est_positions_aligned) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec3 ext = hi - lo;
  int a0 = 0, a1 = 1;
  {
    int small = 0;
    for (int k = 1; k < 3; ++k)
      if (ext[k] < ext[small]) small = k;
    a0 = small == 0 ? 1 : 0;
    a1 = small == 2 ? 1 : 2;
  }
  const double span = std::max({ext[a0], ext[a1], 1e-6});
  const double margin = 30, scale = (std::min(width, height) - 2 * margin) / span;
  auto X = [&](const Vec3& p) { return margin + (p[a0] - lo[a0]) * scale; };
  auto Y = [&](const Vec3& p) { return height - margin - (p[a1] - lo[a1]) * scale; };
  const unsigned char grey[3] = {150, 150, 150};
  for (std::size_t k = 1; k < r.ref_positions.size(); ++k)
    cv.line(X(r.ref_positions[k - 1]), Y(r.ref_positions[k - 1]), X(r.ref_positions[k]), Y(r.ref_positions[k]), grey, 1);
  const double emax = std::max(r.ape.max, 1e-9);
  for (std::size_t k = 1; k < r.est_positions_aligned.size(); ++k) {
    unsigned char c[3];
    ramp(r.ape_errors[k] / emax, c);
    cv.line(X(r.est_positions_aligned[k - 1]), Y(r.est_positions_aligned[k - 1]), X(r.est_positions_aligned[k]),
            Y(r.est_positions_aligned[k]), c, 2);
  }
  // Colour bar.
  for (int i = 0; i < 200; ++i) {
    unsigned char c[3];
    ramp(i / 199.0, c);
    for (int j = 0; j < 10; ++j) cv.dot(width - 20 - j, height - 30 - i, c, 0);
  }
  writePngFile(path, encodePngRgb8(cv.rgb.data(), width, height));
}

}  // namespace thermomap
