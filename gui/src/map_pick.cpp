#include "thermomap/gui/map_pick.h"

#include <algorithm>

#include "thermomap/mapping/texture_atlas.h"

namespace thermomap::gui {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Camera basis: right, up (orthogonalised), forward.
void basis(const CameraSnapshot& c, Eigen::Vector3d& r, Eigen::Vector3d& u, Eigen::Vector3d& f) {
  f = c.direction();
  r = f.cross(c.up).normalized();
  u = r.cross(f);
}
double tanHalfV(const CameraSnapshot& c) { return std::tan(0.5 * c.view_angle_deg * kPi / 180.0); }
}  // namespace

void CameraSnapshot::rayThrough(double x, double y, Eigen::Vector3d& origin, Eigen::Vector3d& dir) const {
  Eigen::Vector3d r, u, f;
  basis(*this, r, u, f);
  const double t = tanHalfV(*this), aspect = double(width) / double(std::max(1, height));
  const double nx = 2.0 * (x + 0.5) / double(width) - 1.0, ny = 1.0 - 2.0 * (y + 0.5) / double(height);
  origin = eye;
  dir = (f + r * (nx * t * aspect) + u * (ny * t)).normalized();
}

std::optional<Eigen::Vector2d> CameraSnapshot::project(const Eigen::Vector3d& p) const {
  Eigen::Vector3d r, u, f;
  basis(*this, r, u, f);
  const Eigen::Vector3d o = p - eye;
  const double z = o.dot(f);
  if (z <= 1e-9) return std::nullopt;
  const double t = tanHalfV(*this), aspect = double(width) / double(std::max(1, height));
  const double nx = o.dot(r) / (z * t * aspect), ny = o.dot(u) / (z * t);
  return Eigen::Vector2d(0.5 * (nx + 1.0) * width - 0.5, 0.5 * (1.0 - ny) * height - 0.5);
}

double CameraSnapshot::radiansPerPixel() const {
  return 2.0 * std::atan(tanHalfV(*this)) / double(std::max(1, height));
}

SectionBox SectionBox::aligned(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  SectionBox b;
  b.centre = 0.5 * (lo + hi);
  b.half = (0.5 * (hi - lo)).cwiseAbs();
  return b;
}

std::optional<SectionBox> SectionBox::acrossPath(const std::vector<Eigen::Vector3d>& path, double s_m,
                                                 double thickness_m) {
  if (path.size() < 2) return std::nullopt;
  double acc = 0;
  std::size_t i = 0;
  for (; i + 2 < path.size(); ++i) {
    const double len = (path[i + 1] - path[i]).norm();
    if (acc + len >= s_m) break;
    acc += len;
  }
  const Eigen::Vector3d seg = path[i + 1] - path[i];
  if (seg.norm() < 1e-9) return std::nullopt;
  const Eigen::Vector3d t = seg.normalized();
  const double along = std::clamp(s_m - acc, 0.0, seg.norm());
  SectionBox b;
  b.centre = path[i] + t * along;
  Eigen::Vector3d a = std::abs(t.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d v = t.cross(a).normalized(), w = t.cross(v);
  b.axes.col(0) = t;
  b.axes.col(1) = v;
  b.axes.col(2) = w;
  b.half = Eigen::Vector3d(0.5 * thickness_m, 1000.0, 1000.0);
  return b;
}

PickResult pickPoints(const float* xyz, const float* temp_k, const std::uint16_t* views, std::size_t n,
                      const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double tol_rad,
                      const SectionBox* section) {
  PickResult best;
  const Eigen::Vector3f o = origin.cast<float>(), d = dir.normalized().cast<float>();
  const float tol2 = float(std::tan(tol_rad) * std::tan(tol_rad));
  struct Candidate {
    float t, perp2;
    std::size_t i;
  };
  std::vector<Candidate> cand;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3f p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    const Eigen::Vector3f v = p - o;
    const float t = v.dot(d);
    if (t <= 0.f) continue;
    const float perp2 = v.squaredNorm() - t * t;
    if (perp2 > tol2 * t * t) continue;
    if (section && !section->contains(p.cast<double>())) continue;
    cand.push_back({t, perp2, i});
  }
  if (cand.empty()) return best;
  // The front layer (the surface the ray meets first, not what is behind it), then the point nearest to the
  // ray: the front-most point alone would be the one whose range noise is most towards the eye.
  float front = std::numeric_limits<float>::infinity();
  for (const Candidate& c : cand) front = std::min(front, c.t);
  const float layer = front + std::max(0.10f, 0.02f * front);
  std::size_t best_i = n;
  float best_perp = std::numeric_limits<float>::infinity();
  for (const Candidate& c : cand)
    if (c.t <= layer && c.perp2 < best_perp) best_perp = c.perp2, best_i = c.i;
  best.hit = true;
  best.index = best_i;
  best.xyz = Eigen::Vector3d(xyz[3 * best_i], xyz[3 * best_i + 1], xyz[3 * best_i + 2]);
  best.temp_k = temp_k ? double(temp_k[best_i]) : std::numeric_limits<double>::quiet_NaN();
  best.views = views ? int(views[best_i]) : 0;
  return best;
}

double atlasTemperatureK(const TexturedMesh& m, std::size_t face, double b1, double b2) {
  const Eigen::Vector3i& tri = m.triangles[face];
  const Eigen::Vector2f uv = float(1.0 - b1 - b2) * m.uv[std::size_t(tri[0])] + float(b1) * m.uv[std::size_t(tri[1])] +
                             float(b2) * m.uv[std::size_t(tri[2])];
  if (m.width <= 0 || m.height <= 0) return std::numeric_limits<double>::quiet_NaN();
  // Row 0 of the atlas is the top (v = 1). The nearest texel: a bilinear mix would blend in the NaN texels of
  // a chart's border.
  const int x = std::clamp(int(std::floor(double(uv.x()) * m.width)), 0, m.width - 1);
  const int y = std::clamp(int(std::floor((1.0 - double(uv.y())) * m.height)), 0, m.height - 1);
  const float k = m.atlas_k[std::size_t(y) * std::size_t(m.width) + std::size_t(x)];
  return std::isfinite(k) ? double(k) : std::numeric_limits<double>::quiet_NaN();
}

PickResult pickMesh(const TexturedMesh& m, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                    const SectionBox* section) {
  PickResult best;
  const Eigen::Vector3f o = origin.cast<float>(), d = dir.normalized().cast<float>();
  float best_t = std::numeric_limits<float>::infinity(), bu = 0, bv = 0;
  std::size_t best_f = m.triangles.size();
  for (std::size_t f = 0; f < m.triangles.size(); ++f) {  // Moeller-Trumbore
    const Eigen::Vector3i& tri = m.triangles[f];
    const Eigen::Vector3f& a = m.vertices[std::size_t(tri[0])];
    const Eigen::Vector3f e1 = m.vertices[std::size_t(tri[1])] - a, e2 = m.vertices[std::size_t(tri[2])] - a;
    const Eigen::Vector3f pv = d.cross(e2);
    const float det = e1.dot(pv);
    if (std::abs(det) < 1e-12f) continue;
    const float inv = 1.f / det;
    const Eigen::Vector3f tv = o - a;
    const float u = tv.dot(pv) * inv;
    if (u < 0.f || u > 1.f) continue;
    const Eigen::Vector3f qv = tv.cross(e1);
    const float v = d.dot(qv) * inv;
    if (v < 0.f || u + v > 1.f) continue;
    const float t = e2.dot(qv) * inv;
    if (t <= 1e-4f || t >= best_t) continue;
    if (section && !section->contains((o + t * d).cast<double>())) continue;
    best_t = t, bu = u, bv = v, best_f = f;
  }
  if (best_f == m.triangles.size()) return best;
  best.hit = true;
  best.on_mesh = true;
  best.index = best_f;
  best.xyz = origin + dir.normalized() * double(best_t);
  best.temp_k = atlasTemperatureK(m, best_f, bu, bv);
  best.keyframe = best_f < m.face_view.size() ? m.face_view[best_f] : -1;
  return best;
}

double distanceToPath(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) {
  if (path.empty()) return std::numeric_limits<double>::quiet_NaN();
  double best = (path[0] - p).norm();
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d ab = path[i + 1] - path[i];
    const double l2 = ab.squaredNorm();
    const double s = l2 > 0 ? std::clamp((p - path[i]).dot(ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (path[i] + s * ab - p).norm());
  }
  return best;
}

Eigen::AlignedBox3d robustBounds(const float* xyz, std::size_t n, double q) {
  Eigen::AlignedBox3d box;
  if (n == 0) return box;
  const std::size_t stride = std::max<std::size_t>(1, n / 200000);
  std::vector<float> axis[3];
  for (std::size_t i = 0; i < n; i += stride)
    for (int k = 0; k < 3; ++k)
      if (std::isfinite(xyz[3 * i + std::size_t(k)])) axis[k].push_back(xyz[3 * i + std::size_t(k)]);
  Eigen::Vector3d lo, hi;
  for (int k = 0; k < 3; ++k) {
    auto& v = axis[k];
    if (v.empty()) return box;
    auto at = [&v](double f) {
      const auto i = std::size_t(f * double(v.size() - 1));
      std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(i), v.end());
      return double(v[i]);
    };
    lo[k] = at(q);
    hi[k] = at(1.0 - q);
  }
  box.extend(lo);
  box.extend(hi);
  return box;
}

}  // namespace thermomap::gui
