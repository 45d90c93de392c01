#pragma once
// Quality of a mesh (and its texture atlas) against the simulator's ray-cast truth, shared by
// tests/mapping/test_tsdf_mesh.cpp and bench/bench_mesh_quality.cpp:
//  - completeness: rays through a pixel grid of every keyframe's camera; each true hit within max_range_m is a
//    sample of the surface the camera saw, weighted by the area it stands for (d^2 / cos). A sample is covered
//    when the mesh's first hit along the same ray is within cover_m of it (normal distance, |dt| cos); the
//    largest connected piece per surface group (a material of the scene) is the covered area of the piece
//    holding most of that group, over the group's area;
//  - accuracy: distance of each vertex to the true surface (rays along +-normal), median and the fraction
//    farther than invented_m;
//  - texture: at covered samples, the atlas temperature (bilinear, at the mesh hit's texture coordinate) against
//    the simulated apparent temperature of the true hit.
#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>
#include <vector>

#include "sim_map_fixture.h"
#include "thermomap/mapping/texture_atlas.h"

namespace thermomap::meshq {

class MeshRaycaster {
 public:
  explicit MeshRaycaster(const ThermoMesh& m) {
    device_ = rtcNewDevice("threads=1");
    scene_ = rtcNewScene(device_);
    if (!m.triangles.empty()) {
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), m.vertices.size()));
      for (std::size_t i = 0; i < m.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + std::size_t(k)] = m.vertices[i][k];
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), m.triangles.size()));
      for (std::size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + std::size_t(k)] = unsigned(m.triangles[i][k]);
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene_, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene_);
  }
  ~MeshRaycaster() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  MeshRaycaster(const MeshRaycaster&) = delete;
  MeshRaycaster& operator=(const MeshRaycaster&) = delete;
  struct Hit {
    bool hit = false;
    float t = 0, u = 0, v = 0;
    unsigned face = 0;
  };
  Hit cast(const Vec3& o, const Vec3& d, float tmax) const {
    RTCRayHit rh{};
    rh.ray.org_x = float(o.x()), rh.ray.org_y = float(o.y()), rh.ray.org_z = float(o.z());
    rh.ray.dir_x = float(d.x()), rh.ray.dir_y = float(d.y()), rh.ray.dir_z = float(d.z());
    rh.ray.tnear = 0.01f;
    rh.ray.tfar = tmax;
    rh.ray.mask = 0xffffffffu;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(scene_, &ctx, &rh);
    Hit h;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return h;
    h.hit = true;
    h.t = rh.ray.tfar;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    h.face = rh.hit.primID;
    return h;
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// Atlas temperature at a mesh hit (bilinear over finite texels; NaN when none).
inline float atlasAt(const TexturedMesh& tm, const MeshRaycaster::Hit& h) {
  const Eigen::Vector3i& t = tm.triangles[h.face];
  const Eigen::Vector2f uv = (1 - h.u - h.v) * tm.uv[std::size_t(t[0])] + h.u * tm.uv[std::size_t(t[1])] +
                             h.v * tm.uv[std::size_t(t[2])];
  const float x = uv.x() * float(tm.width) - 0.5f, y = (1 - uv.y()) * float(tm.height) - 0.5f;
  const int x0 = int(std::floor(x)), y0 = int(std::floor(y));
  const float ax = x - float(x0), ay = y - float(y0);
  double s = 0, w = 0;
  for (int dy = 0; dy <= 1; ++dy)
    for (int dx = 0; dx <= 1; ++dx) {
      const int xx = std::clamp(x0 + dx, 0, tm.width - 1), yy = std::clamp(y0 + dy, 0, tm.height - 1);
      const float v = tm.atlas_k[std::size_t(yy) * std::size_t(tm.width) + std::size_t(xx)];
      const float ww = (dx ? ax : 1 - ax) * (dy ? ay : 1 - ay);
      if (std::isfinite(v) && ww > 0) s += double(ww) * v, w += ww;
    }
  return w > 1e-6 ? float(s / w) : std::numeric_limits<float>::quiet_NaN();
}

// Distance to the true surface of points spread over the mesh (area-weighted: one per ~4 cm^2 and at least
// each face's centroid): the nearest hit of rays along the face normal (from either side) and the six axis
// directions, an upper bound of the closest distance; 1 m when nothing is within 1 m. Vertex positions
// alone would over-weight the borders and corners a decimated mesh keeps its vertices at.
inline std::vector<double> surfaceDistances(const simmap::SimMap& m, const ThermoMesh& mesh, double t) {
  std::vector<double> d;
  std::uint32_t rng = 12345;
  auto uni = [&rng] {
    rng = rng * 1664525u + 1013904223u;
    return double(rng >> 8) / double(1u << 24);
  };
  for (const auto& f : mesh.triangles) {
    const Vec3 a = mesh.vertices[std::size_t(f[0])].cast<double>(), b = mesh.vertices[std::size_t(f[1])].cast<double>(),
               c = mesh.vertices[std::size_t(f[2])].cast<double>();
    const Vec3 nn = (b - a).cross(c - a);
    const double area = 0.5 * nn.norm();
    if (area <= 0) continue;
    const Vec3 n = nn.normalized();
    double expected = area / 4e-4;
    int k = int(expected) + (uni() < expected - std::floor(expected) ? 1 : 0);
    k = std::max(k, 1);
    for (int i = 0; i < k; ++i) {
      double r1 = uni(), r2 = uni();
      if (i == 0 && k == 1) r1 = r2 = 1.0 / 3.0;
      if (r1 + r2 > 1) r1 = 1 - r1, r2 = 1 - r2;
      const Vec3 p = a + r1 * (b - a) + r2 * (c - a);
      double best = 1.0;
      // From 0.5 m off the face on either side back through it (a ray starting on the surface can miss it).
      for (int sgn : {1, -1}) {
        const sim::RayHit h = m.setup.scene.intersect(p + sgn * 0.5 * n, -sgn * n, t, 0.0, 1.5);
        if (h.hit) best = std::min(best, std::abs(h.distance_m - 0.5));
      }
      // Near the end of a surface the normal ray misses it; any hit bounds the closest distance from above.
      for (int axis = 0; axis < 3 && best > 0.01; ++axis)
        for (int sgn : {1, -1}) {
          const sim::RayHit h = m.setup.scene.intersect(p, sgn * Vec3::Unit(axis), t, 1e-4, best);
          if (h.hit) best = std::min(best, h.distance_m);
        }
      // A point a few cm beyond the edge of a zero-thickness surface (a quad's border, the corner where a
      // wall meets the ground) is missed by all of the above: the normal rays pass beside the edge and the
      // axis rays run parallel to it. Rays along the normal from points beside p (up to 10 cm off, 16
      // directions) find it; the distance to each hit point is again an upper bound of the closest one.
      if (best > 0.02) {
        const Vec3 t1 = n.unitOrthogonal(), t2 = n.cross(t1);
        for (double r : {0.02, 0.05, 0.1})
          for (int a = 0; a < 16; ++a) {
            const Vec3 q = p + r * (std::cos(a * M_PI / 8) * t1 + std::sin(a * M_PI / 8) * t2);
            for (int sgn : {1, -1}) {
              const sim::RayHit h = m.setup.scene.intersect(q + sgn * 0.5 * n, -sgn * n, t, 0.0, 1.5);
              if (h.hit) best = std::min(best, (h.point_world - p).norm());
            }
          }
      }
      d.push_back(best);
    }
  }
  return d;
}

struct Options {
  double max_range_m = 5.0;
  double cover_m = 0.05;
  double invented_m = 0.10;
  int pixel_step = 8;
};

struct Quality {
  std::size_t samples = 0, covered_samples = 0, vertices = 0, triangles = 0;
  double seen_area = 0;          // sum of sample weights (relative units)
  double covered = NAN;          // fraction of the seen surface covered within cover_m
  double largest_piece = NAN;    // worst group: covered area of its largest piece / group area
  double median_vertex_m = NAN, invented = NAN;
  double texel_median_err_k = NAN;  // against the apparent temperature (texture given)
  std::size_t texel_samples = 0;
  struct Group {
    double area_fraction = 0, covered = 0, largest_piece = 0;  // of the seen area; of the group's area
  };
  std::map<std::string, Group> groups;  // by material name
};

inline Quality measure(const simmap::SimMap& m, const ThermoMesh& mesh, const TexturedMesh* tex, const Options& opt = {}) {
  Quality q;
  q.vertices = mesh.vertexCount();
  q.triangles = mesh.triangleCount();
  const MeshRaycaster rc(mesh);
  std::vector<int> comp(mesh.triangles.size(), 0);
  {  // connected pieces of the mesh (faces sharing a vertex)
    std::vector<int> parent(mesh.vertices.size());
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int a) {
      while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
      return a;
    };
    for (const auto& f : mesh.triangles)
      for (int k = 1; k < 3; ++k) {
        const int a = find(f[0]), b = find(f[k]);
        if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
      }
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) comp[i] = find(mesh.triangles[i][0]);
  }
  const PinholeRadTan cam = m.setup.calibration().camera;
  std::map<int, double> group_area;
  std::map<int, std::map<int, double>> group_piece;
  double covered = 0;
  std::vector<double> terr;
  for (std::size_t k = 0; k < m.keyframes.size(); ++k) {
    const SE3& T = m.keyframes[k].T_world_cam;
    const double t = m.keyframe_times[k];
    const Vec3 o = T.translation();
    const Mat3 R = T.rotation();
    for (int y = opt.pixel_step / 2; y < cam.height; y += opt.pixel_step)
      for (int x = opt.pixel_step / 2; x < cam.width; x += opt.pixel_step) {
        const Vec3 d = (R * cam.unproject(Eigen::Vector2d(x, y))).normalized();
        const sim::RayHit h = m.setup.scene.intersect(o, d, t, 0.0, opt.max_range_m);
        if (!h.hit || h.distance_m > opt.max_range_m) continue;
        const double cosi = std::max(0.1, std::abs(h.normal_world.normalized().dot(d)));
        const double w = h.distance_m * h.distance_m / cosi;
        ++q.samples;
        q.seen_area += w;
        group_area[h.material] += w;
        const MeshRaycaster::Hit mh = rc.cast(o, d, float(h.distance_m + 1.0));
        if (!mh.hit || std::abs(double(mh.t) - h.distance_m) * cosi > opt.cover_m) continue;
        covered += w;
        ++q.covered_samples;
        group_piece[h.material][comp[mh.face]] += w;
        if (tex) {
          const float a = atlasAt(*tex, mh);
          if (std::isfinite(a))
            terr.push_back(std::abs(a - m.setup.scene.apparentTemperatureK(h.material, h.point_local, t, h.object)));
        }
      }
  }
  if (q.seen_area > 0) q.covered = covered / q.seen_area;
  q.largest_piece = 1.0;
  for (const auto& [g, area] : group_area) {
    double top = 0, cov = 0;
    for (const auto& [c, a] : group_piece[g]) top = std::max(top, a), cov += a;
    const auto& mats = m.setup.scene.materials();
    Quality::Group& qg = q.groups[g >= 0 && g < int(mats.size()) ? mats[std::size_t(g)].name : "?"];
    qg.area_fraction = area / q.seen_area;
    qg.covered = cov / area;
    qg.largest_piece = top / area;
    if (area < 0.05 * q.seen_area) continue;  // small parts (a lamp, a rib) are not a surface of their own
    q.largest_piece = std::min(q.largest_piece, top / area);
  }
  std::vector<double> d = surfaceDistances(m, mesh, m.keyframe_times.back());
  if (!d.empty()) {
    q.invented = double(std::count_if(d.begin(), d.end(), [&](double v) { return v > opt.invented_m; })) / double(d.size());
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
    q.median_vertex_m = d[d.size() / 2];
  }
  if (!terr.empty()) {
    q.texel_samples = terr.size();
    std::nth_element(terr.begin(), terr.begin() + std::ptrdiff_t(terr.size() / 2), terr.end());
    q.texel_median_err_k = terr[terr.size() / 2];
  }
  return q;
}

}  // namespace thermomap::meshq
