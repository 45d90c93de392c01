#include <cmath>

#include "thermomap/sim/scene.h"

namespace thermomap::sim {

void Mesh::addTriangle(const Vec3& a, const Vec3& b, const Vec3& c, int material) {
  const int base = static_cast<int>(vertices.size());
  vertices.push_back(a.cast<float>());
  vertices.push_back(b.cast<float>());
  vertices.push_back(c.cast<float>());
  triangles.emplace_back(base, base + 1, base + 2);
  materials.push_back(material);
}

void Mesh::addQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int material) {
  const int base = static_cast<int>(vertices.size());
  for (const Vec3* v : {&a, &b, &c, &d}) vertices.push_back(v->cast<float>());
  triangles.emplace_back(base, base + 1, base + 2);
  triangles.emplace_back(base, base + 2, base + 3);
  materials.push_back(material);
  materials.push_back(material);
}

void Mesh::addBox(const SE3& T, const Vec3& size, int material) {
  const Vec3 h = size / 2;
  Vec3 c[8];
  for (int i = 0; i < 8; ++i)
    c[i] = T * Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  addQuad(c[0], c[2], c[3], c[1], material);  // -z
  addQuad(c[4], c[5], c[7], c[6], material);  // +z
  addQuad(c[0], c[1], c[5], c[4], material);  // -y
  addQuad(c[2], c[6], c[7], c[3], material);  // +y
  addQuad(c[0], c[4], c[6], c[2], material);  // -x
  addQuad(c[1], c[3], c[7], c[5], material);  // +x
}

void Mesh::addCylinder(const Vec3& a, const Vec3& b, double radius, int material, int segments) {
  Vec3 axis = b - a;
  const double len = axis.norm();
  if (len <= 0) return;
  axis /= len;
  Vec3 u = axis.unitOrthogonal();
  Vec3 v = axis.cross(u);
  for (int i = 0; i < segments; ++i) {
    const double a0 = 2 * M_PI * i / segments, a1 = 2 * M_PI * (i + 1) / segments;
    const Vec3 d0 = radius * (std::cos(a0) * u + std::sin(a0) * v);
    const Vec3 d1 = radius * (std::cos(a1) * u + std::sin(a1) * v);
    addQuad(a + d0, a + d1, b + d1, b + d0, material);
    addTriangle(a, a + d1, a + d0, material);
    addTriangle(b, b + d0, b + d1, material);
  }
}

void Mesh::addSphere(const Vec3& center, double radius, int material, int subdivisions) {
  // Icosphere.
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                    {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                                    {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<Eigen::Vector3i> nf;
    for (const auto& tri : f) {
      int m[3];
      for (int e = 0; e < 3; ++e) {
        v.push_back((v[tri[e]] + v[tri[(e + 1) % 3]]).normalized());
        m[e] = static_cast<int>(v.size()) - 1;
      }
      nf.emplace_back(tri[0], m[0], m[2]);
      nf.emplace_back(tri[1], m[1], m[0]);
      nf.emplace_back(tri[2], m[2], m[1]);
      nf.emplace_back(m[0], m[1], m[2]);
    }
    f.swap(nf);
  }
  for (const auto& tri : f)
    addTriangle(center + radius * v[tri[0]], center + radius * v[tri[1]], center + radius * v[tri[2]], material);
}

void Mesh::append(const Mesh& o) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), o.vertices.begin(), o.vertices.end());
  for (const auto& t : o.triangles) triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
  materials.insert(materials.end(), o.materials.begin(), o.materials.end());
}

SE3 KeyframeMotion::at(double t) const {
  if (poses.empty()) return SE3();
  if (t <= times_s.front()) return poses.front();
  if (t >= times_s.back()) return poses.back();
  std::size_t i = 1;
  while (i < times_s.size() && times_s[i] < t) ++i;
  const double s = (t - times_s[i - 1]) / (times_s[i] - times_s[i - 1]);
  // Smooth start/stop of hand motion between keys.
  const double ss = s * s * (3 - 2 * s);
  return SE3::interpolate(poses[i - 1], poses[i], ss);
}

}  // namespace thermomap::sim
