// Scene storage, temperature fields and Embree ray queries.
#include <embree3/rtcore.h>

#include <cmath>
#include <stdexcept>
#include <algorithm>

#include "thermomap/sim/scene.h"

namespace thermomap::sim {

namespace {

constexpr double kCell = 2.0;  // spatial hash cell of the anomaly look-up (metres)


// Cheap integer lattice hash (a few multiplies): value noise is the hottest shading cost.
inline std::uint32_t hash3(int x, int y, int z, std::uint32_t seed) {
  std::uint32_t h = std::uint32_t(x) * 0x8DA6B343u ^ std::uint32_t(y) * 0xD8163841u ^ std::uint32_t(z) * 0xCB1AB31Fu ^ seed;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 13;
  return h;
}

inline float lattice(int x, int y, int z, std::uint32_t seed) { return float(hash3(x, y, z, seed) >> 8) * (1.0f / 16777215.0f); }

// Smooth value noise in [-1, 1].
double valueNoise(const Vec3& p, std::uint32_t seed) {
  const double fx = std::floor(p.x()), fy = std::floor(p.y()), fz = std::floor(p.z());
  const int ix = int(fx), iy = int(fy), iz = int(fz);
  auto sm = [](float t) { return t * t * (3.f - 2.f * t); };
  const float tx = sm(float(p.x() - fx)), ty = sm(float(p.y() - fy)), tz = sm(float(p.z() - fz));
  auto lerp = [](float a, float b, float t) { return a + (b - a) * t; };
  const float c000 = lattice(ix, iy, iz, seed), c100 = lattice(ix + 1, iy, iz, seed);
  const float c010 = lattice(ix, iy + 1, iz, seed), c110 = lattice(ix + 1, iy + 1, iz, seed);
  const float c001 = lattice(ix, iy, iz + 1, seed), c101 = lattice(ix + 1, iy, iz + 1, seed);
  const float c011 = lattice(ix, iy + 1, iz + 1, seed), c111 = lattice(ix + 1, iy + 1, iz + 1, seed);
  const float y0 = lerp(lerp(c000, c100, tx), lerp(c010, c110, tx), ty);
  const float y1 = lerp(lerp(c001, c101, tx), lerp(c011, c111, tx), ty);
  return 2.0 * double(lerp(y0, y1, tz)) - 1.0;
}

// Blobs and lines with a flat uniform grid over their bounds for constant-time look-up per shaded point.
struct AnomalySet {
  std::vector<TemperatureBlob> blobs;
  std::vector<HotLine> lines;
  std::vector<PlantedAnomaly> planted;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  int nx = 0, ny = 0, nz = 0;
  std::vector<std::uint32_t> start;  // per cell, into items (size cells + 1)
  std::vector<std::int32_t> items;   // >= 0 blob index, < 0: line index -1 - i

  void index() {
    start.clear();
    items.clear();
    nx = ny = nz = 0;
    if (blobs.empty() && lines.empty() && planted.empty()) return;
    Vec3 mn = Vec3::Constant(1e30), mx = Vec3::Constant(-1e30);
    std::vector<std::pair<Vec3, Vec3>> boxes;
    for (const auto& b : blobs) {
      const double r = 3.0 * b.radius_m;
      boxes.emplace_back(b.center - Vec3::Constant(r), b.center + Vec3::Constant(r));
    }
    for (const auto& l : lines) {
      const double r = 3.0 * l.radius_m;
      boxes.emplace_back(l.a.cwiseMin(l.b) - Vec3::Constant(r), l.a.cwiseMax(l.b) + Vec3::Constant(r));
    }
    for (const auto& a : planted) {
      const double r = 0.5 * std::hypot(a.size_u_m, a.size_v_m) + a.thickness_m;
      boxes.emplace_back(a.center - Vec3::Constant(r), a.center + Vec3::Constant(r));
    }
    for (const auto& bx : boxes) {
      mn = mn.cwiseMin(bx.first);
      mx = mx.cwiseMax(bx.second);
    }
    lo = mn;
    nx = std::max(1, int(std::ceil((mx.x() - mn.x()) / kCell)));
    ny = std::max(1, int(std::ceil((mx.y() - mn.y()) / kCell)));
    nz = std::max(1, int(std::ceil((mx.z() - mn.z()) / kCell)));
    const std::size_t cells = std::size_t(nx) * ny * nz;
    std::vector<std::vector<std::int32_t>> lists(cells);
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      // >= 0 blob, -1..-L lines, below: planted (-1 - L - k).
      const std::int32_t id = i < blobs.size() ? std::int32_t(i) : -1 - std::int32_t(i - blobs.size());
      int c0[3], c1[3];
      for (int a = 0; a < 3; ++a) {
        const int n = a == 0 ? nx : a == 1 ? ny : nz;
        c0[a] = std::clamp(int(std::floor((boxes[i].first[a] - lo[a]) / kCell)), 0, n - 1);
        c1[a] = std::clamp(int(std::floor((boxes[i].second[a] - lo[a]) / kCell)), 0, n - 1);
      }
      for (int z = c0[2]; z <= c1[2]; ++z)
        for (int y = c0[1]; y <= c1[1]; ++y)
          for (int x = c0[0]; x <= c1[0]; ++x) lists[(std::size_t(z) * ny + y) * nx + x].push_back(id);
    }
    start.resize(cells + 1);
    for (std::size_t c = 0; c < cells; ++c) {
      start[c] = std::uint32_t(items.size());
      items.insert(items.end(), lists[c].begin(), lists[c].end());
    }
    start[cells] = std::uint32_t(items.size());
  }

  double eval(int material, const Vec3& p) const {
    if (start.empty()) return 0.0;
    const int x = int(std::floor((p.x() - lo.x()) / kCell)), y = int(std::floor((p.y() - lo.y()) / kCell)),
              z = int(std::floor((p.z() - lo.z()) / kCell));
    if (x < 0 || y < 0 || z < 0 || x >= nx || y >= ny || z >= nz) return 0.0;
    const std::size_t c = (std::size_t(z) * ny + y) * nx + x;
    double d = 0;
    for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
      const std::int32_t id = items[k];
      if (id >= 0) {
        const auto& b = blobs[id];
        if (b.material >= 0 && b.material != material) continue;
        const double r2 = (p - b.center).squaredNorm();
        const double s2 = b.radius_m * b.radius_m;
        if (r2 < 9 * s2) d += b.delta_k * std::exp(-0.5 * r2 / s2);
      } else if (-1 - id >= std::int32_t(lines.size())) {
        const auto& a = planted[std::size_t(-1 - id) - lines.size()];
        if (a.material >= 0 && a.material != material) continue;
        if (a.contains(p)) d += a.delta_k;
      } else {
        const auto& l = lines[-1 - id];
        if (l.material >= 0 && l.material != material) continue;
        const Vec3 ab = l.b - l.a;
        const double s = std::clamp((p - l.a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
        const double r2 = (p - (l.a + s * ab)).squaredNorm();
        const double s2 = l.radius_m * l.radius_m;
        if (r2 < 9 * s2) d += l.delta_k * std::exp(-0.5 * r2 / s2);
      }
    }
    return d;
  }
};

struct Geometry {
  Mesh mesh;
  RTCScene rtc = nullptr;
  KeyframeMotion motion;
  AnomalySet anomalies;
  // Bounding sphere of the mesh in its own frame: rays that miss it skip the object's BVH (moving objects).
  Vec3 bound_centre = Vec3::Zero();
  double bound_radius = 0;
  void bound() {
    if (mesh.vertices.empty()) return;
    Eigen::Vector3f lo = mesh.vertices.front(), hi = lo;
    for (const auto& v : mesh.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    bound_centre = (0.5f * (lo + hi)).cast<double>();
    bound_radius = 0;
    for (const auto& v : mesh.vertices) bound_radius = std::max(bound_radius, (v.cast<double>() - bound_centre).norm());
    bound_radius = bound_radius * 1.001 + 1e-4;
  }
};

void errorHandler(void*, RTCError code, const char* str) {
  (void)code;
  (void)str;
}

}  // namespace

struct Scene::Impl {
  std::string name = "scene";
  std::vector<Material> materials;
  Geometry statics;
  std::vector<Geometry> dynamics;
  std::vector<SceneFeature> features;
  std::vector<LiningJoints> joints;
  std::vector<Obscurant> obscurants;
  double jointsK(int material, const Vec3& p, int object) const {
    if (object >= 0) return 0.0;
    double d = 0;
    for (const auto& j : joints)
      if (j.material == material) d += j.eval(p);
    return d;
  }
  std::vector<AnomalySite> sites;
  double sky_zenith_k = 243.15, sky_horizon_k = 268.15, ambient_k = 283.15;
  RTCDevice device = nullptr;
  bool committed = false;

  Impl() {
    device = rtcNewDevice("threads=1");
    if (!device) throw std::runtime_error("Embree: cannot create a device");
    rtcSetDeviceErrorFunction(device, errorHandler, nullptr);
  }
  ~Impl() {
    if (statics.rtc) rtcReleaseScene(statics.rtc);
    for (auto& d : dynamics)
      if (d.rtc) rtcReleaseScene(d.rtc);
    rtcReleaseDevice(device);
  }
  Geometry& geo(int object) { return object < 0 ? statics : dynamics.at(object); }
  const Geometry& geo(int object) const { return object < 0 ? statics : dynamics.at(object); }

  RTCScene build(const Mesh& m) {
    RTCScene s = rtcNewScene(device);
    rtcSetSceneBuildQuality(s, RTC_BUILD_QUALITY_HIGH);
    if (!m.triangles.empty()) {
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
      for (std::size_t i = 0; i < m.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
      auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                 3 * sizeof(unsigned), m.triangles.size()));
      for (std::size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + k] = unsigned(m.triangles[i][k]);
      rtcCommitGeometry(g);
      rtcAttachGeometryByID(s, g, 0);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(s);
    return s;
  }

  // Intersects one Embree scene; fills hit when nearer than rh.ray.tfar.
  static bool trace(RTCScene s, RTCRayHit& rh) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcIntersect1(s, &ctx, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  }
};

Scene::Scene() : impl_(std::make_shared<Impl>()) {}
Scene::~Scene() = default;
Scene::Scene(const Scene&) = default;
Scene& Scene::operator=(const Scene&) = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

int Scene::addMaterial(const Material& m) {
  impl_->materials.push_back(m);
  return int(impl_->materials.size()) - 1;
}
int Scene::materialId(const std::string& name) const {
  for (std::size_t i = 0; i < impl_->materials.size(); ++i)
    if (impl_->materials[i].name == name) return int(i);
  return -1;
}
void Scene::addStatic(const Mesh& mesh) { impl_->statics.mesh.append(mesh); }
int Scene::addDynamic(const Mesh& mesh, const KeyframeMotion& motion) {
  Geometry g;
  g.mesh = mesh;
  g.motion = motion;
  impl_->dynamics.push_back(std::move(g));
  return int(impl_->dynamics.size()) - 1;
}
void Scene::addBlob(const TemperatureBlob& b, int object) { impl_->geo(object).anomalies.blobs.push_back(b); }
void Scene::addLine(const HotLine& l, int object) { impl_->geo(object).anomalies.lines.push_back(l); }
void Scene::addPlanted(const PlantedAnomaly& a) { impl_->statics.anomalies.planted.push_back(a); }
void Scene::reindexAnomalies() { impl_->statics.anomalies.index(); }
void Scene::addFeature(const SceneFeature& f) { impl_->features.push_back(f); }
void Scene::addLiningJoints(const LiningJoints& j) { impl_->joints.push_back(j); }
void Scene::addObscurant(const Obscurant& o) { impl_->obscurants.push_back(o); }
const std::vector<Obscurant>& Scene::obscurants() const { return impl_->obscurants; }

double Obscurant::pathInside(const Vec3& o, const Vec3& u, double dist, double* entry_s) const {
  double t0 = 0, t1 = dist;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(u[a]) < 1e-12) {
      if (o[a] < lo[a] || o[a] > hi[a]) return 0.0;
      continue;
    }
    double ta = (lo[a] - o[a]) / u[a], tb = (hi[a] - o[a]) / u[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t1 <= t0) return 0.0;
  }
  if (entry_s) *entry_s = t0;
  return t1 - t0;
}

double LiningJoints::eval(const Vec3& p) const {
  if (p.x() < x0 || p.x() > x1 || ring_m <= 0) return 0.0;
  const double u = (p.x() - x0) / ring_m;
  const double ring = std::floor(u);
  double d = 0;
  const double dx = (u - std::floor(u + 0.5)) * ring_m;  // to the nearest ring joint
  const double s2 = sigma_m * sigma_m;
  if (ring_delta_k != 0 && dx * dx < 9 * s2) d += ring_delta_k * std::exp(-0.5 * dx * dx / s2);
  if (segments > 0 && segment_delta_k != 0) {
    const double yy = p.y() - centre_y, zz = p.z() - centre_z;
    const double r = std::hypot(yy, zz);
    double a = a_start - std::atan2(zz, yy);  // angle swept from a_start
    a -= 2 * M_PI * std::floor(a / (2 * M_PI));
    const double stagger = 0.5 * (std::int64_t(ring) & 1);
    const double k = a / sweep * segments - stagger;
    const double da = (k - std::round(k)) * sweep / segments * r;  // arc length to the nearest segment joint
    if (da * da < 9 * s2) d += segment_delta_k * std::exp(-0.5 * da * da / s2);
  }
  return d;
}
void Scene::addAnomalySite(const AnomalySite& a) { impl_->sites.push_back(a); }
const std::vector<AnomalySite>& Scene::anomalySites() const { return impl_->sites; }
const std::vector<PlantedAnomaly>& Scene::planted() const { return impl_->statics.anomalies.planted; }
std::vector<SceneFeature> Scene::features() const {
  std::vector<SceneFeature> out = impl_->features;
  for (const auto& b : impl_->statics.anomalies.blobs) {
    const Vec3 r = Vec3::Constant(3 * b.radius_m);
    out.push_back({b.delta_k > 0 ? "warm_blob" : "cold_blob", b.center - r, b.center + r});
  }
  for (const auto& l : impl_->statics.anomalies.lines) {
    const Vec3 r = Vec3::Constant(3 * l.radius_m);
    out.push_back({l.delta_k > 0 ? "warm_line" : "cold_line", l.a.cwiseMin(l.b) - r, l.a.cwiseMax(l.b) + r});
  }
  return out;
}

double PlantedAnomaly::areaM2() const {
  if (shape == "disc") return M_PI * 0.25 * size_u_m * size_u_m;
  if (shape == "frame") {
    const double iu = std::max(0.0, size_u_m - 2 * frame_width_m), iv = std::max(0.0, size_v_m - 2 * frame_width_m);
    return size_u_m * size_v_m - iu * iv;
  }
  return size_u_m * size_v_m;
}

bool PlantedAnomaly::contains(const Vec3& p) const {
  const Vec3 q = p - center;
  if (std::abs(q.dot(normal)) > thickness_m) return false;
  const double u = q.dot(axis_u), v = q.dot(axisV());
  if (shape == "disc") return u * u + v * v <= 0.25 * size_u_m * size_u_m;
  const double hu = 0.5 * size_u_m, hv = 0.5 * size_v_m;
  if (std::abs(u) > hu || std::abs(v) > hv) return false;
  if (shape == "frame") return std::abs(u) > hu - frame_width_m || std::abs(v) > hv - frame_width_m;
  return true;
}

void Scene::setSky(double zenith, double horizon) {
  impl_->sky_zenith_k = zenith;
  impl_->sky_horizon_k = horizon;
}
void Scene::setAmbient(double t) { impl_->ambient_k = t; }
void Scene::setName(const std::string& n) { impl_->name = n; }

void Scene::commit() {
  auto& I = *impl_;
  for (auto* g : {&I.statics}) {
    if (g->rtc) rtcReleaseScene(g->rtc);
    g->rtc = I.build(g->mesh);
    g->anomalies.index();
  }
  for (auto& d : I.dynamics) {
    if (d.rtc) rtcReleaseScene(d.rtc);
    d.rtc = I.build(d.mesh);
    d.anomalies.index();
    d.bound();
  }
  I.committed = true;
}

const std::string& Scene::name() const { return impl_->name; }
const std::vector<Material>& Scene::materials() const { return impl_->materials; }
std::size_t Scene::triangleCount() const {
  std::size_t n = impl_->statics.mesh.triangleCount();
  for (const auto& d : impl_->dynamics) n += d.mesh.triangleCount();
  return n;
}
std::size_t Scene::dynamicObjectCount() const { return impl_->dynamics.size(); }
SE3 Scene::objectPose(int object, double t) const { return object < 0 ? SE3() : impl_->dynamics.at(object).motion.at(t); }

double Scene::textureK(int material, const Vec3& p) const {
  const Material& m = impl_->materials[material];
  if (m.texture_k == 0) return 0.0;
  const Vec3 q = p / m.texture_scale_m;
  return m.texture_k * (0.7 * valueNoise(q, 17u + material) + 0.3 * valueNoise(2.7 * q, 91u + material));
}

namespace {
inline double untexturedK(const Material& m, const Vec3& p, double t) {
  return m.temp_k + m.drift_k_per_min * (t / 60.0) + m.gradient_k_per_m.dot(p - m.gradient_origin);
}
}  // namespace

double Scene::temperatureK(int material, const Vec3& p, double t, int object) const {
  const auto& I = *impl_;
  if (material < 0 || material >= int(I.materials.size())) return skyTemperatureK(Vec3::UnitZ());
  return untexturedK(I.materials[material], p, t) + textureK(material, p) + I.geo(object).anomalies.eval(material, p) +
         I.jointsK(material, p, object);
}

double Scene::apparentTemperatureK(int material, const Vec3& p, double t, int object) const {
  const double T = temperatureK(material, p, t, object);
  if (material < 0 || material >= int(impl_->materials.size())) return T;
  const double e = impl_->materials[material].emissivity;
  return e * T + (1.0 - e) * impl_->ambient_k;
}

double Scene::apparentTemperatureK(int material, const Vec3& p, double t, int object, double texture_k) const {
  const auto& I = *impl_;
  const Material& m = I.materials[material];
  const double T = untexturedK(m, p, t) + texture_k + I.geo(object).anomalies.eval(material, p) + I.jointsK(material, p, object);
  return m.emissivity * T + (1.0 - m.emissivity) * I.ambient_k;
}

double Scene::skyTemperatureK(const Vec3& dir) const {
  const double up = std::max(0.0, dir.normalized().z());
  return impl_->sky_horizon_k + (impl_->sky_zenith_k - impl_->sky_horizon_k) * std::sqrt(up);
}
double Scene::ambientTemperatureK() const { return impl_->ambient_k; }

namespace {
inline void setRay(RTCRayHit& rh, const Vec3& o, const Vec3& d, double tmin, double tmax) {
  rh.ray.org_x = float(o.x());
  rh.ray.org_y = float(o.y());
  rh.ray.org_z = float(o.z());
  rh.ray.dir_x = float(d.x());
  rh.ray.dir_y = float(d.y());
  rh.ray.dir_z = float(d.z());
  rh.ray.tnear = float(tmin);
  rh.ray.tfar = float(tmax);
  rh.ray.time = 0.f;
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
}
}  // namespace

RayHit Scene::intersect(const Vec3& origin, const Vec3& dir_in, double time_s, double tmin, double tmax) const {
  RayHit out;
  intersect(1, &origin, &dir_in, time_s, &out, tmin, tmax);
  return out;
}

void Scene::intersect(std::size_t n, const Vec3* origins, const Vec3* dirs, double time_s, RayHit* hits, double tmin,
                      double tmax) const {
  const auto& I = *impl_;
  if (!I.committed) throw std::logic_error("Scene::intersect before commit()");
  thread_local std::vector<RTCRayHit> rays;
  thread_local std::vector<Vec3> unit;
  rays.resize(n);
  unit.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    unit[i] = dirs[i].normalized();
    setRay(rays[i], origins[i], unit[i], tmin, tmax);
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  rtcIntersect1M(I.statics.rtc, &ctx, rays.data(), unsigned(n), sizeof(RTCRayHit));
  for (std::size_t i = 0; i < n; ++i) {
    RayHit& h = hits[i];
    h = RayHit();
    const RTCRayHit& rh = rays[i];
    if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) {
      h.hit = true;
      h.distance_m = rh.ray.tfar;
      h.point_world = origins[i] + h.distance_m * unit[i];
      h.point_local = h.point_world;
      h.material = I.statics.mesh.materials[rh.hit.primID];
      h.object = -1;
      h.normal_world = Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z).normalized();
    }
  }
  // Moving objects: the ray goes into each object's frame at this time (rigid: distances unchanged). Only the
  // rays that pass through the object's bounding sphere nearer than their static hit are traced (a board
  // covers a small part of the image; tracing every ray through it doubled the wrapper's cost).
  thread_local std::vector<std::uint32_t> cand;
  for (std::size_t k = 0; k < I.dynamics.size(); ++k) {
    const Geometry& g = I.dynamics[k];
    const SE3 T = g.motion.at(time_s);
    const Mat3 Rw = T.rotation();
    const Mat3 Rinv = Rw.transpose();
    const Vec3 tinv = -(Rinv * T.translation());
    const Vec3 c = T * g.bound_centre;
    const double r = g.bound_radius, r2 = r * r;
    cand.clear();
    for (std::size_t i = 0; i < n; ++i) {
      const double far = hits[i].hit ? hits[i].distance_m : tmax;
      const Vec3 oc = c - origins[i];
      const double s = oc.dot(unit[i]);
      if (oc.squaredNorm() - s * s > r2 || s + r < tmin || s - r > far) continue;
      setRay(rays[cand.size()], Rinv * origins[i] + tinv, Rinv * unit[i], tmin, far);
      cand.push_back(std::uint32_t(i));
    }
    if (cand.empty()) continue;
    rtcIntersect1M(g.rtc, &ctx, rays.data(), unsigned(cand.size()), sizeof(RTCRayHit));
    for (std::size_t j = 0; j < cand.size(); ++j) {
      const RTCRayHit& rh = rays[j];
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
      const std::size_t i = cand[j];
      RayHit& h = hits[i];
      h.hit = true;
      h.distance_m = rh.ray.tfar;
      h.point_world = origins[i] + h.distance_m * unit[i];
      h.point_local = Rinv * h.point_world + tinv;
      h.material = g.mesh.materials[rh.hit.primID];
      h.object = int(k);
      h.normal_world = (Rw * Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z)).normalized();
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (hits[i].hit && hits[i].normal_world.dot(unit[i]) > 0) hits[i].normal_world = -hits[i].normal_world;
}

}  // namespace thermomap::sim
