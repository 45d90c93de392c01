// An anomaly's boundary on its surface as 3D segments (see anomaly.h).
#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "thermomap/inspect/anomaly.h"

namespace thermomap::inspect {

std::vector<Vec3> outlineSegments(const Anomaly& a, double lift_m) {
  std::vector<Vec3> out;
  if (a.cells.empty() || !(a.cell_m > 0)) return out;
  const Vec3 u = a.axis_u.normalized(), v = a.axis_v.normalized();
  const Vec3 n = a.normal.norm() > 0 ? a.normal.normalized() : u.cross(v).normalized();
  const Vec3 o = a.cells.front();  // cells lie on a lattice through their own centres
  auto key = [](std::int64_t i, std::int64_t j) { return (i << 32) ^ (j & 0xffffffff); };
  std::unordered_set<std::int64_t> in;
  std::vector<std::pair<std::int64_t, std::int64_t>> ij;
  ij.reserve(a.cells.size());
  for (const Vec3& c : a.cells) {
    const Vec3 d = c - o;
    const auto i = std::int64_t(std::lround(d.dot(u) / a.cell_m)), j = std::int64_t(std::lround(d.dot(v) / a.cell_m));
    if (in.insert(key(i, j)).second) ij.emplace_back(i, j);
  }
  const double h = 0.5 * a.cell_m;
  const Vec3 base = o + n * lift_m;
  auto at = [&](double x, double y) { return Vec3(base + u * x + v * y); };
  for (const auto& [i, j] : ij) {
    const double x = double(i) * a.cell_m, y = double(j) * a.cell_m;
    if (!in.count(key(i + 1, j))) out.insert(out.end(), {at(x + h, y - h), at(x + h, y + h)});
    if (!in.count(key(i - 1, j))) out.insert(out.end(), {at(x - h, y - h), at(x - h, y + h)});
    if (!in.count(key(i, j + 1))) out.insert(out.end(), {at(x - h, y + h), at(x + h, y + h)});
    if (!in.count(key(i, j - 1))) out.insert(out.end(), {at(x - h, y - h), at(x + h, y - h)});
  }
  return out;
}

}  // namespace thermomap::inspect
