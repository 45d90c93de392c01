#include "thermomap/mapping/texture_atlas.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <unordered_map>

#include "thermomap/io/types.h"

namespace thermomap {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

template <typename Fn>
void parallelFor(std::size_t n, int requested, Fn&& fn) {
  int workers = requested > 0 ? requested : int(std::thread::hardware_concurrency());
  workers = std::clamp(workers, 1, 16);
  if (n < 256) workers = 1;
  std::atomic<std::size_t> next{0};
  const std::size_t chunk = 64;
  auto run = [&] {
    for (std::size_t b; (b = next.fetch_add(chunk)) < n;)
      for (std::size_t i = b; i < std::min(n, b + chunk); ++i) fn(i);
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(run);
  run();
  for (auto& t : pool) t.join();
}

// The mesh in Embree, for "is anything between the camera and this face".
class Occluder {
 public:
  explicit Occluder(const ThermoMesh& m) {
    device_ = rtcNewDevice("threads=1");
    if (!device_) throw std::runtime_error("Embree: cannot create a device");
    scene_ = rtcNewScene(device_);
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
    rtcCommitScene(scene_);
  }
  ~Occluder() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  Occluder(const Occluder&) = delete;
  Occluder& operator=(const Occluder&) = delete;
  // True when something lies on the segment from o to p (its last `margin` metres excluded).
  bool blocked(const Eigen::Vector3f& o, const Eigen::Vector3f& p, float margin) const {
    const Eigen::Vector3f d = p - o;
    const float len = d.norm();
    if (len <= margin + 0.05f) return false;
    RTCRay ray{};
    ray.org_x = o.x(), ray.org_y = o.y(), ray.org_z = o.z();
    ray.dir_x = d.x() / len, ray.dir_y = d.y() / len, ray.dir_z = d.z() / len;
    ray.tnear = 0.05f;
    ray.tfar = len - margin;
    ray.mask = 0xffffffffu;
    ray.flags = 0;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    rtcOccluded1(scene_, &ctx, &ray);
    return ray.tfar < 0;
  }

 private:
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

struct View {
  std::int64_t id;
  Eigen::Matrix3f R_cw;  // world -> camera
  Eigen::Vector3f t_cw, origin;
  const ThermalFrame* frame;
  float sharp_w;
};

struct Ctx {
  const ThermoMesh& mesh;
  const PinholeRadTan& cam;
  const Radiometry& radiometry;
  const ObjectParameters& object;
  const AtlasParams& p;
  std::vector<View> views;
  std::vector<Eigen::Vector3f> face_n, face_c;

  bool project(const View& v, const Eigen::Vector3f& pw, Eigen::Vector2d& uv, float& depth) const {
    const Eigen::Vector3f pc = v.R_cw * pw + v.t_cw;
    depth = pc.z();
    if (pc.z() < 0.1f) return false;
    const auto q = cam.project(pc.cast<double>());
    if (!q) return false;
    uv = *q;
    return true;
  }
  // Apparent temperature -> object temperature at an image position (bilinear counts), NaN outside.
  float sample(const View& v, const Eigen::Vector2d& uv) const {
    const ThermalFrame& f = *v.frame;
    if (!(uv.x() >= 0 && uv.y() >= 0 && uv.x() <= f.width - 1.001 && uv.y() <= f.height - 1.001)) return kNaN;
    const int x0 = int(uv.x()), y0 = int(uv.y());
    const float ax = float(uv.x() - x0), ay = float(uv.y() - y0);
    const std::uint16_t* c = f.counts.data() + std::size_t(y0) * std::size_t(f.width) + std::size_t(x0);
    const float counts = (1 - ay) * ((1 - ax) * c[0] + ax * c[1]) + ay * ((1 - ax) * c[f.width] + ax * c[f.width + 1]);
    const double apparent = radiometry.countsToKelvin(double(counts));
    return float(object.active() ? object.objectKelvin(apparent) : apparent);
  }
  // Score of view k for face f (0 = not usable), without the occlusion test.
  float score(std::size_t f, const View& v) const {
    const Eigen::Vector3f& c = face_c[f];
    const Eigen::Vector3f to = v.origin - c;
    const float d = to.norm();
    if (d > p.max_range_m || d < 0.2f) return 0.f;
    const float cosi = face_n[f].dot(to) / d;
    if (cosi < std::cos(float(p.max_incidence_deg * M_PI / 180.0))) return 0.f;
    const auto& t = mesh.triangles[f];
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector2d uv;
      float z;
      if (!project(v, mesh.vertices[std::size_t(t[k])], uv, z) || !cam.inImage(uv, p.image_border_px)) return 0.f;
    }
    return cosi / (1.f + (d / float(p.distance_scale_m)) * (d / float(p.distance_scale_m))) * v.sharp_w;
  }
};

struct Chart {
  int view = -1;                    // index into Ctx::views; -1 = the "no temperature" chart
  std::vector<std::uint32_t> faces;
  double scale = 1;                 // atlas texels per image pixel
  Eigen::Vector2d uv_min{0, 0};
  int w = 0, h = 0, x = 0, y = 0;   // rectangle in the atlas
  float offset_k = 0;               // seam levelling
};

constexpr int kPad = 2;

// Shelf packing by decreasing height; returns the atlas height (width fixed).
int pack(std::vector<Chart>& charts, int width) {
  std::vector<std::size_t> order(charts.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return charts[a].h > charts[b].h; });
  int x = 0, y = 0, shelf = 0;
  for (std::size_t i : order) {
    Chart& c = charts[i];
    if (x + c.w > width) {
      y += shelf;
      x = 0;
      shelf = 0;
    }
    c.x = x;
    c.y = y;
    x += c.w;
    shelf = std::max(shelf, c.h);
  }
  return y + shelf;
}

}  // namespace

TexturedMesh buildTextureAtlas(const ThermoMesh& mesh, const MapBuilder& builder, const AtlasParams& p,
                               const ProgressFn& progress, AtlasReport* report) {
  auto tick = [&](double f) {
    if (progress) progress(f);
  };
  if (!(p.texel_m > 0 && p.texel_m <= 1.0))
    throw InputError("texture atlas: parameter mesh.texel_m = " + std::to_string(p.texel_m) + ": expected (0, 1] m");
  if (!(p.texel_range_m > 0)) throw InputError("texture atlas: parameter mesh.texel_range_m must be > 0");
  Ctx ctx{mesh, builder.camera(), builder.radiometry(), builder.params().object, p, {}, {}, {}};
  const auto kfs = builder.keyframeViews();
  std::vector<float> sharp;
  for (const auto& k : kfs)
    if (!k.frame->empty()) sharp.push_back(k.sharpness);
  if (sharp.empty())
    throw InputError("texture atlas: none of the " + std::to_string(kfs.size()) +
                     " keyframes has a thermal image; a textured mesh needs them (a .ply mesh has vertex colours "
                     "from the map points)");
  std::nth_element(sharp.begin(), sharp.begin() + std::ptrdiff_t(sharp.size() / 2), sharp.end());
  const float sharp_med = std::max(1e-6f, sharp[sharp.size() / 2]);
  for (const auto& k : kfs) {
    if (k.frame->empty()) continue;
    View v;
    v.id = k.id;
    const SE3 T_cw = k.T_world_cam->inverse();
    v.R_cw = T_cw.rotation().cast<float>();
    v.t_cw = T_cw.translation().cast<float>();
    v.origin = k.T_world_cam->translation().cast<float>();
    v.frame = k.frame;
    v.sharp_w = std::clamp(k.sharpness / sharp_med, 0.25f, 1.0f);
    ctx.views.push_back(v);
  }
  const std::size_t F = mesh.triangles.size();
  AtlasReport rep;
  rep.faces = F;
  ctx.face_n.resize(F);
  ctx.face_c.resize(F);
  std::vector<float> area(F);
  for (std::size_t f = 0; f < F; ++f) {
    const auto& t = mesh.triangles[f];
    const Eigen::Vector3f a = mesh.vertices[std::size_t(t[0])], b = mesh.vertices[std::size_t(t[1])],
                          c = mesh.vertices[std::size_t(t[2])];
    const Eigen::Vector3f n = (b - a).cross(c - a);
    area[f] = 0.5f * n.norm();
    ctx.face_n[f] = area[f] > 0 ? Eigen::Vector3f(n.normalized()) : Eigen::Vector3f::Zero();
    ctx.face_c[f] = (a + b + c) / 3.f;
    rep.total_area_m2 += area[f];
  }

  // 1. Best unoccluded view per face.
  const auto t_vis = std::chrono::steady_clock::now();
  const Occluder occluder(mesh);
  std::vector<int> label(F, -1);
  std::vector<float> best(F, 0.f);
  std::atomic<std::size_t> done{0};
  const float margin = 0.03f;
  // Views by position in cells of the texturing range: a face only scores the views of the 27 cells around it
  // (the others are out of range), in ascending order as before. Keeps the visibility linear in the map.
  const double view_cell = std::max(1.0, p.max_range_m);
  auto cellKey = [&](const Eigen::Vector3f& x, int dx, int dy, int dz) {
    const auto q = [&](float v, int d) { return std::uint64_t(std::int64_t(std::floor(double(v) / view_cell)) + d + (1 << 20)) & 0x1fffff; };
    return q(x.x(), dx) << 42 | q(x.y(), dy) << 21 | q(x.z(), dz);
  };
  std::unordered_map<std::uint64_t, std::vector<int>> views_in;
  for (std::size_t k = 0; k < ctx.views.size(); ++k) views_in[cellKey(ctx.views[k].origin, 0, 0, 0)].push_back(int(k));
  parallelFor(F, p.threads, [&](std::size_t f) {
    std::vector<std::pair<float, int>> cand;
    std::vector<int> near;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          auto it = views_in.find(cellKey(ctx.face_c[f], dx, dy, dz));
          if (it != views_in.end()) near.insert(near.end(), it->second.begin(), it->second.end());
        }
    std::sort(near.begin(), near.end());
    for (const int k : near) {
      const float s = ctx.score(f, ctx.views[std::size_t(k)]);
      if (s > 0) cand.emplace_back(s, k);
    }
    std::sort(cand.begin(), cand.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
    for (std::size_t i = 0; i < cand.size() && i < 6; ++i)
      if (!occluder.blocked(ctx.views[std::size_t(cand[i].second)].origin, ctx.face_c[f], margin)) {
        label[f] = cand[i].second;
        best[f] = cand[i].first;
        break;
      }
    if ((done.fetch_add(1) & 0xfff) == 0) tick(0.4 * double(done.load()) / double(F));
  });
  // One smoothing pass: a face takes the view most of its neighbours use when it sees the face nearly as well.
  std::vector<std::uint32_t> vstart(mesh.vertices.size() + 1, 0), vfaces(3 * F);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) ++vstart[std::size_t(t[k]) + 1];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) vstart[i + 1] += vstart[i];
  {
    std::vector<std::uint32_t> fill(vstart.begin(), vstart.end() - 1);
    for (std::size_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k) vfaces[fill[std::size_t(mesh.triangles[f][k])]++] = std::uint32_t(f);
  }
  std::vector<int> smoothed = label;
  parallelFor(F, p.threads, [&](std::size_t f) {
    if (label[f] < 0) return;
    std::unordered_map<int, int> votes;
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = std::size_t(mesh.triangles[f][k]);
      for (std::uint32_t i = vstart[v]; i < vstart[v + 1]; ++i)
        if (vfaces[i] != f && label[vfaces[i]] >= 0) ++votes[label[vfaces[i]]];
    }
    int top = label[f], top_n = 0;
    for (const auto& [l, n] : votes)
      if (n > top_n) top = l, top_n = n;
    if (top == label[f]) return;
    const float s = ctx.score(f, ctx.views[std::size_t(top)]);
    if (s >= 0.7f * best[f] && !occluder.blocked(ctx.views[std::size_t(top)].origin, ctx.face_c[f], margin))
      smoothed[f] = top;
  });
  label.swap(smoothed);
  rep.visibility_s = secondsSince(t_vis);
  tick(0.45);

  // 2. Charts: faces with the same view that share a vertex.
  const auto t_layout = std::chrono::steady_clock::now();
  std::vector<int> parent(F);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[std::size_t(a)] != a) a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  };
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v)
    for (std::uint32_t i = vstart[v]; i < vstart[v + 1]; ++i)
      for (std::uint32_t j = i + 1; j < vstart[v + 1]; ++j) {
        const std::uint32_t a = vfaces[i], b = vfaces[j];
        if (label[a] < 0 || label[a] != label[b]) continue;
        const int ra = find(int(a)), rb = find(int(b));
        if (ra != rb) parent[std::size_t(std::max(ra, rb))] = std::min(ra, rb);
      }
  std::vector<Chart> charts(1);  // chart 0: no temperature
  std::vector<int> face_chart(F, 0), root_chart(F, -1);
  std::vector<char> used_view(ctx.views.size(), 0);
  for (std::size_t f = 0; f < F; ++f) {
    if (label[f] < 0) {
      charts[0].faces.push_back(std::uint32_t(f));
      continue;
    }
    const int r = find(int(f));
    if (root_chart[std::size_t(r)] < 0) {
      root_chart[std::size_t(r)] = int(charts.size());
      charts.emplace_back();
      charts.back().view = label[f];
    }
    face_chart[f] = root_chart[std::size_t(r)];
    charts[std::size_t(face_chart[f])].faces.push_back(std::uint32_t(f));
    ++rep.textured_faces;
    rep.textured_area_m2 += area[f];
    used_view[std::size_t(label[f])] = 1;
  }
  rep.views_used = std::size_t(std::count(used_view.begin(), used_view.end(), 1));
  rep.charts = charts.size() - 1;

  // Chart rectangles: the projection into the view, scaled to the texel size; grown until the atlas fits.
  double texel_factor = 1.0;
  int width = 0, height = 0;
  for (int attempt = 0; attempt < 12; ++attempt) {
    double texels = 0;
    int widest = 4;
    for (std::size_t c = 1; c < charts.size(); ++c) {
      Chart& ch = charts[c];
      const View& v = ctx.views[std::size_t(ch.view)];
      Eigen::Vector2d lo(1e30, 1e30), hi(-1e30, -1e30);
      double depth = 0;
      for (std::uint32_t f : ch.faces)
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector2d uv;
          float z = 1;
          ctx.project(v, mesh.vertices[std::size_t(mesh.triangles[f][k])], uv, z);
          lo = lo.cwiseMin(uv);
          hi = hi.cwiseMax(uv);
          depth += z;
        }
      depth /= double(3 * ch.faces.size());
      const double texel = p.texel_m * texel_factor * std::max(1.0, depth / p.texel_range_m);
      ch.scale = (depth / ctx.cam.fx) / texel;
      ch.uv_min = lo;
      ch.w = int(std::ceil((hi.x() - lo.x()) * ch.scale)) + 2 * kPad + 1;
      ch.h = int(std::ceil((hi.y() - lo.y()) * ch.scale)) + 2 * kPad + 1;
      texels += double(ch.w) * ch.h;
      widest = std::max(widest, ch.w);
    }
    charts[0].w = charts[0].h = 4;
    width = std::clamp(int(std::ceil(std::sqrt(texels) * 1.05)), widest, p.max_atlas_px);
    height = pack(charts, width);
    if (height <= p.max_atlas_px && widest <= p.max_atlas_px) break;
    texel_factor *= std::sqrt(double(height) / p.max_atlas_px) * 1.1;
  }
  rep.texel_m = p.texel_m * texel_factor;
  rep.layout_s = secondsSince(t_layout);
  tick(0.5);

  // 3. Split vertices per chart; uv in the atlas.
  TexturedMesh out;
  out.width = width;
  out.height = height;
  out.atlas_k.assign(std::size_t(width) * std::size_t(height), kNaN);
  out.triangles.resize(F);
  out.face_view.assign(F, -1);
  std::vector<Eigen::Vector2d> atlas_xy;  // per output vertex, texel units
  for (std::size_t c = 0; c < charts.size(); ++c) {
    std::unordered_map<int, int> copy;
    const Chart& ch = charts[c];
    for (std::uint32_t f : ch.faces) {
      for (int k = 0; k < 3; ++k) {
        const int v = mesh.triangles[f][k];
        auto [it, fresh] = copy.emplace(v, int(out.vertices.size()));
        if (fresh) {
          out.vertices.push_back(mesh.vertices[std::size_t(v)]);
          if (!mesh.normals.empty()) out.normals.push_back(mesh.normals[std::size_t(v)]);
          out.source_vertex.push_back(std::uint32_t(v));
          Eigen::Vector2d xy(ch.x + 2.0, ch.y + 2.0);  // centre of the "no temperature" block
          if (ch.view >= 0) {
            Eigen::Vector2d uv;
            float z;
            ctx.project(ctx.views[std::size_t(ch.view)], mesh.vertices[std::size_t(v)], uv, z);
            xy = Eigen::Vector2d(ch.x + kPad + 0.5, ch.y + kPad + 0.5) + (uv - ch.uv_min) * ch.scale;
          }
          atlas_xy.push_back(xy);
        }
        out.triangles[f][k] = it->second;
      }
      if (ch.view >= 0) out.face_view[f] = std::int32_t(ctx.views[std::size_t(ch.view)].id);
    }
  }
  out.uv.resize(out.vertices.size());
  for (std::size_t i = 0; i < atlas_xy.size(); ++i)
    out.uv[i] = Eigen::Vector2f(float(atlas_xy[i].x() / width), float(1.0 - atlas_xy[i].y() / height));

  // 4. Seam levelling: one offset per chart from the vertices charts share.
  const auto t_sample = std::chrono::steady_clock::now();
  if (p.level_seams && charts.size() > 2) {
    struct Pair {
      int a, b;
      float d;  // T_a - T_b at a shared vertex
    };
    std::vector<Pair> pairs;
    std::vector<std::vector<std::pair<int, float>>> at_vertex(mesh.vertices.size());
    // Sample every chart's view at each of its (split) vertices.
    std::vector<int> vchart(out.vertices.size(), 0);
    for (std::size_t f = 0; f < F; ++f)
      for (int k = 0; k < 3; ++k) vchart[std::size_t(out.triangles[f][k])] = face_chart[f];
    for (std::size_t i = 0; i < out.vertices.size(); ++i) {
      const Chart& ch = charts[std::size_t(vchart[i])];
      if (ch.view < 0) continue;
      Eigen::Vector2d uv;
      float z;
      if (!ctx.project(ctx.views[std::size_t(ch.view)], out.vertices[i], uv, z)) continue;
      const float t = ctx.sample(ctx.views[std::size_t(ch.view)], uv);
      if (std::isfinite(t)) at_vertex[out.source_vertex[i]].emplace_back(vchart[i], t);
    }
    for (const auto& list : at_vertex)
      for (std::size_t i = 0; i < list.size(); ++i)
        for (std::size_t j = i + 1; j < list.size(); ++j)
          if (list[i].first != list[j].first) pairs.push_back({list[i].first, list[j].first, list[i].second - list[j].second});
    if (!pairs.empty()) {
      double before = 0;
      for (const auto& q : pairs) before += double(q.d) * q.d;
      rep.seam_rms_before_k = std::sqrt(before / double(pairs.size()));
      std::vector<std::vector<std::pair<int, float>>> nb(charts.size());
      for (const auto& q : pairs) {
        nb[std::size_t(q.a)].emplace_back(q.b, q.d);   // wants g_a - g_b = -d
        nb[std::size_t(q.b)].emplace_back(q.a, -q.d);
      }
      const float lambda = 0.1f;
      for (int it = 0; it < 100; ++it)
        for (std::size_t c = 1; c < charts.size(); ++c) {
          if (nb[c].empty()) continue;
          float s = 0;
          for (const auto& [o, d] : nb[c]) s += charts[std::size_t(o)].offset_k - d;
          charts[c].offset_k = s / (float(nb[c].size()) + lambda);
        }
      double after = 0;
      for (const auto& q : pairs) {
        const double r = q.d + charts[std::size_t(q.a)].offset_k - charts[std::size_t(q.b)].offset_k;
        after += r * r;
      }
      rep.seam_rms_after_k = std::sqrt(after / double(pairs.size()));
    }
  }

  // 5. Texels: each at its own 3D point in its face, projected into the chart's view.
  std::vector<std::uint8_t> set(out.atlas_k.size(), 0);
  done = 0;
  parallelFor(charts.size() - 1, p.threads, [&](std::size_t ci) {
    const Chart& ch = charts[ci + 1];
    const View& view = ctx.views[std::size_t(ch.view)];
    for (std::uint32_t f : ch.faces) {
      const auto& t = out.triangles[f];
      const Eigen::Vector2d A = atlas_xy[std::size_t(t[0])], B = atlas_xy[std::size_t(t[1])], C = atlas_xy[std::size_t(t[2])];
      const double den = (B.y() - C.y()) * (A.x() - C.x()) + (C.x() - B.x()) * (A.y() - C.y());
      if (std::abs(den) < 1e-12) continue;
      const int x0 = std::max(ch.x, int(std::floor(std::min({A.x(), B.x(), C.x()})))),
                x1 = std::min(ch.x + ch.w - 1, int(std::ceil(std::max({A.x(), B.x(), C.x()})))),
                y0 = std::max(ch.y, int(std::floor(std::min({A.y(), B.y(), C.y()})))),
                y1 = std::min(ch.y + ch.h - 1, int(std::ceil(std::max({A.y(), B.y(), C.y()}))));
      const Eigen::Vector3f &P0 = out.vertices[std::size_t(t[0])], &P1 = out.vertices[std::size_t(t[1])],
                            &P2 = out.vertices[std::size_t(t[2])];
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const double px = x + 0.5, py = y + 0.5;
          const double l0 = ((B.y() - C.y()) * (px - C.x()) + (C.x() - B.x()) * (py - C.y())) / den;
          const double l1 = ((C.y() - A.y()) * (px - C.x()) + (A.x() - C.x()) * (py - C.y())) / den;
          const double l2 = 1 - l0 - l1;
          if (l0 < -1e-6 || l1 < -1e-6 || l2 < -1e-6) continue;
          const Eigen::Vector3f P = float(l0) * P0 + float(l1) * P1 + float(l2) * P2;
          Eigen::Vector2d uv;
          float z;
          if (!ctx.project(view, P, uv, z)) continue;
          const float temp = ctx.sample(view, uv);
          if (!std::isfinite(temp)) continue;
          const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
          out.atlas_k[i] = temp + ch.offset_k;
          set[i] = 1;
        }
    }
    // Dilation inside the chart's rectangle so bilinear filtering at face borders reads chart texels.
    for (int pass = 0; pass < kPad; ++pass) {
      std::vector<std::pair<std::size_t, float>> grow;
      for (int y = ch.y; y < ch.y + ch.h; ++y)
        for (int x = ch.x; x < ch.x + ch.w; ++x) {
          const std::size_t i = std::size_t(y) * std::size_t(width) + std::size_t(x);
          if (set[i]) continue;
          float s = 0;
          int n = 0;
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              const int xx = x + dx, yy = y + dy;
              if (xx < ch.x || yy < ch.y || xx >= ch.x + ch.w || yy >= ch.y + ch.h) continue;
              const std::size_t j = std::size_t(yy) * std::size_t(width) + std::size_t(xx);
              if (set[j]) s += out.atlas_k[j], ++n;
            }
          if (n) grow.emplace_back(i, s / float(n));
        }
      for (const auto& [i, v] : grow) {
        out.atlas_k[i] = v;
        set[i] = 1;
      }
    }
    const std::size_t d = done.fetch_add(1) + 1;
    if ((d & 0xff) == 0) tick(0.5 + 0.5 * double(d) / double(charts.size()));
  });
  rep.fill = double(std::count(set.begin(), set.end(), 1)) / double(std::max<std::size_t>(1, set.size()));
  rep.sample_s = secondsSince(t_sample);
  if (report) *report = rep;
  tick(1.0);
  return out;
}

std::vector<float> vertexTemperatures(const TexturedMesh& tm, std::size_t vertex_count) {
  std::vector<double> sum(vertex_count, 0);
  std::vector<int> n(vertex_count, 0);
  for (std::size_t i = 0; i < tm.vertices.size(); ++i) {
    const int x = std::clamp(int(tm.uv[i].x() * float(tm.width)), 0, tm.width - 1);
    const int y = std::clamp(int((1.f - tm.uv[i].y()) * float(tm.height)), 0, tm.height - 1);
    const float t = tm.atlas_k[std::size_t(y) * std::size_t(tm.width) + std::size_t(x)];
    if (!std::isfinite(t) || tm.source_vertex[i] >= vertex_count) continue;
    sum[tm.source_vertex[i]] += t;
    ++n[tm.source_vertex[i]];
  }
  std::vector<float> out(vertex_count, kNaN);
  for (std::size_t v = 0; v < vertex_count; ++v)
    if (n[v]) out[v] = float(sum[v] / n[v]);
  return out;
}

}  // namespace thermomap
