// Best keyframe per anomaly, its snapshot with the region outlined, and the whole detection run.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include "thermomap/inspect/anomaly.h"
#include "thermomap/mapping/colormap.h"
#include "thermomap/mapping/map_builder.h"

namespace thermomap::inspect {

namespace {

double seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Up to n cells of the region, spread over it.
std::vector<Vec3> someCells(const Anomaly& a, std::size_t n) {
  std::vector<Vec3> out;
  const std::size_t step = std::max<std::size_t>(1, a.cells.size() / n);
  for (std::size_t i = 0; i < a.cells.size(); i += step) out.push_back(a.cells[i]);
  return out;
}

}  // namespace

void chooseBestViews(const MapBuilder& builder, std::vector<Anomaly>& anomalies, const InspectParams& p) {
  const auto views = builder.keyframeViews();
  const PinholeRadTan& cam = builder.camera();
  const double cos_max = std::cos(80.0 * M_PI / 180.0);
  for (Anomaly& a : anomalies) {
    struct Cand {
      double score;
      std::size_t k;
      double dist, inc;
      Eigen::Vector2d uv;
      double depth;
    };
    std::vector<Cand> cands;
    double nearest = 1e30;
    const std::vector<Vec3> probe = someCells(a, 24);
    for (std::size_t k = 0; k < views.size(); ++k) {
      const SE3& T = *views[k].T_world_cam;
      const Vec3 c = T.translation();
      const double dist = (a.centroid - c).norm();
      if (dist < nearest) {
        nearest = dist;
        a.nearest_keyframe_index = int(k);
      }
      if (dist > p.view_range_m || dist < 0.2) continue;
      const double cosi = std::abs(a.normal.dot(c - a.centroid)) / dist;
      if (cosi < cos_max) continue;
      const SE3 Tcw = T.inverse();
      const Vec3 pc = Tcw * a.centroid;
      const auto uv = cam.project(pc, 0.2);
      if (!uv || uv->x() < 8 || uv->y() < 8 || uv->x() > cam.width - 9 || uv->y() > cam.height - 9) continue;
      int inside = 0;
      for (const Vec3& q : probe) {
        const auto u2 = cam.project(Tcw * q, 0.2);
        inside += u2 && u2->x() >= 0 && u2->y() >= 0 && u2->x() < cam.width && u2->y() < cam.height;
      }
      const double frac = double(inside) / std::max<std::size_t>(1, probe.size());
      const double score = cosi / (1.0 + std::pow(dist / 6.0, 2)) * frac * frac;
      cands.push_back({score, k, dist, std::acos(std::min(1.0, cosi)) * 180.0 / M_PI, *uv, pc.z()});
    }
    std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) { return x.score > y.score; });
    a.keyframe_id = -1;
    for (std::size_t c = 0; c < std::min<std::size_t>(cands.size(), 6); ++c) {
      const Cand& cd = cands[c];
      // Hidden when the keyframe's own sweep has points in front of the region at its pixel.
      int in_front = 0;
      const double margin = std::max(0.15, 0.03 * cd.depth);
      for (const auto& q : *views[cd.k].points_cam) {
        if (q.z() <= 0.2 || q.z() >= cd.depth - margin) continue;
        const auto uv = cam.project(q.cast<double>(), 0.2);
        if (uv && (*uv - cd.uv).squaredNorm() < 16.0) ++in_front;
      }
      if (in_front > 3) continue;
      a.keyframe_id = views[cd.k].id;
      a.keyframe_stamp_ns = views[cd.k].frame ? views[cd.k].frame->stamp_ns : 0;
      a.view_range_m = cd.dist;
      a.view_incidence_deg = cd.inc;
      break;
    }
  }
}

Snapshot renderSnapshot(const MapBuilder& builder, const Anomaly& a, const InspectParams& p, int min_width) {
  Snapshot s;
  if (a.keyframe_id < 0) return s;
  const auto views = builder.keyframeViews();
  const MapBuilder::KeyframeView* kv = nullptr;
  for (const auto& v : views)
    if (v.id == a.keyframe_id) kv = &v;
  if (!kv || !kv->frame || kv->frame->empty()) return s;
  const ThermalFrame& f = *kv->frame;
  const PinholeRadTan& cam = builder.camera();
  const SE3 Tcw = kv->T_world_cam->inverse();
  // Region corners in the image.
  std::vector<std::array<Eigen::Vector2d, 4>> quads;
  double u0 = 1e30, v0 = 1e30, u1 = -1e30, v1 = -1e30;
  const Vec3 du = a.axis_u * (0.5 * a.cell_m), dv = a.axis_v * (0.5 * a.cell_m);
  for (const Vec3& c : a.cells) {
    std::array<Eigen::Vector2d, 4> q;
    bool ok = true;
    const Vec3 corners[4] = {c - du - dv, c + du - dv, c + du + dv, c - du + dv};
    for (int i = 0; i < 4 && ok; ++i) {
      const auto uv = cam.project(Tcw * corners[i], 0.2);
      if (!uv) ok = false;
      else q[i] = *uv;
    }
    if (!ok) continue;
    for (const auto& x : q) {
      u0 = std::min(u0, x.x());
      v0 = std::min(v0, x.y());
      u1 = std::max(u1, x.x());
      v1 = std::max(v1, x.y());
    }
    quads.push_back(q);
  }
  if (quads.empty()) return s;
  // Crop: the region with as much again round it, at least 48 px each way.
  const double mw = std::max(24.0, 0.75 * (u1 - u0)), mh = std::max(24.0, 0.75 * (v1 - v0));
  const int cx0 = std::clamp(int(std::floor(u0 - mw)), 0, f.width - 1), cy0 = std::clamp(int(std::floor(v0 - mh)), 0, f.height - 1);
  const int cx1 = std::clamp(int(std::ceil(u1 + mw)), cx0 + 1, f.width), cy1 = std::clamp(int(std::ceil(v1 + mh)), cy0 + 1, f.height);
  const int cw = cx1 - cx0, ch = cy1 - cy0;
  std::vector<float> k(std::size_t(cw) * ch);
  for (int y = 0; y < ch; ++y) {
    builder.radiometry().countsToKelvin(&f.counts[std::size_t(cy0 + y) * f.width + cx0], &k[std::size_t(y) * cw], std::size_t(cw));
  }
  if (p.object.active())
    for (float& t : k) t = float(p.object.objectKelvin(t));
  const ColorScale scale = ColorScale::fromQuantiles(Colormap::Iron, k.data(), k.size(), 0.01, 0.99);
  const int z = std::clamp((min_width + cw - 1) / cw, 1, 8);
  s.width = cw * z;
  s.height = ch * z;
  s.lo_k = scale.lo_k;
  s.hi_k = scale.hi_k;
  s.keyframe_id = a.keyframe_id;
  s.rgb.resize(std::size_t(s.width) * s.height * 3);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Rgb8 c = scale.map(k[std::size_t(y / z) * cw + x / z]);
      std::uint8_t* o = &s.rgb[(std::size_t(y) * s.width + x) * 3];
      o[0] = c.r;
      o[1] = c.g;
      o[2] = c.b;
    }
  // Region mask at the snapshot's resolution (each cell a convex quad), then its boundary drawn.
  std::vector<std::uint8_t> mask(std::size_t(s.width) * s.height, 0);
  for (const auto& q : quads) {
    std::array<Eigen::Vector2d, 4> Q;
    double qx0 = 1e30, qy0 = 1e30, qx1 = -1e30, qy1 = -1e30;
    for (int i = 0; i < 4; ++i) {
      Q[i] = (q[i] - Eigen::Vector2d(cx0 - 0.5, cy0 - 0.5)) * z;
      qx0 = std::min(qx0, Q[i].x());
      qy0 = std::min(qy0, Q[i].y());
      qx1 = std::max(qx1, Q[i].x());
      qy1 = std::max(qy1, Q[i].y());
    }
    const double area2 = (Q[1] - Q[0]).x() * (Q[2] - Q[0]).y() - (Q[1] - Q[0]).y() * (Q[2] - Q[0]).x();
    const double sg = area2 >= 0 ? 1 : -1;
    for (int y = std::max(0, int(qy0)); y <= std::min(s.height - 1, int(qy1) + 1); ++y)
      for (int x = std::max(0, int(qx0)); x <= std::min(s.width - 1, int(qx1) + 1); ++x) {
        const Eigen::Vector2d P(x + 0.5, y + 0.5);
        bool in = true;
        for (int i = 0; i < 4 && in; ++i) {
          const Eigen::Vector2d e = Q[(i + 1) % 4] - Q[i], w = P - Q[i];
          in = sg * (e.x() * w.y() - e.y() * w.x()) >= 0;
        }
        if (in) mask[std::size_t(y) * s.width + x] = 1;
      }
  }
  auto m = [&](int x, int y) { return x >= 0 && y >= 0 && x < s.width && y < s.height && mask[std::size_t(y) * s.width + x]; };
  std::vector<std::uint8_t> edge(mask.size(), 0);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (m(x, y) && (!m(x - 1, y) || !m(x + 1, y) || !m(x, y - 1) || !m(x, y + 1))) edge[std::size_t(y) * s.width + x] = 1;
  // White boundary (thicker when upscaled) with a dark rim outside it, readable on any colour.
  const int thick = std::max(0, z / 2 - 1);
  std::vector<std::uint8_t> white(mask.size(), 0);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x)
      if (edge[std::size_t(y) * s.width + x])
        for (int dy = -thick; dy <= thick; ++dy)
          for (int dx = -thick; dx <= thick; ++dx)
            if (x + dx >= 0 && y + dy >= 0 && x + dx < s.width && y + dy < s.height)
              white[std::size_t(y + dy) * s.width + x + dx] = 1;
  auto w = [&](int x, int y) { return x >= 0 && y >= 0 && x < s.width && y < s.height && white[std::size_t(y) * s.width + x]; };
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      std::uint8_t* o = &s.rgb[(std::size_t(y) * s.width + x) * 3];
      if (w(x, y)) o[0] = o[1] = o[2] = 255;
      else if (!m(x, y) && (w(x - 1, y) || w(x + 1, y) || w(x, y - 1) || w(x, y + 1))) o[0] = o[1] = o[2] = 0;
    }
  return s;
}

std::vector<Anomaly> detectAnomalies(const MapBuilder& builder, const InspectParams& p, InspectReport* report,
                                     const InspectProgress& progress, std::vector<SurfaceGrid>* grids_out) {
  const auto t0 = std::chrono::steady_clock::now();
  InspectReport local;
  InspectReport& rep = report ? *report : local;
  std::vector<SurfaceGrid> grids = buildSurfaceGrids(builder, p, &rep, progress);
  const auto t1 = std::chrono::steady_clock::now();
  std::vector<Anomaly> all = detectOnGrids(grids, p);
  rep.detect_s = seconds(t1);
  const auto t2 = std::chrono::steady_clock::now();
  chooseBestViews(builder, all, p);
  // Numbered in the order the path meets them.
  std::stable_sort(all.begin(), all.end(), [](const Anomaly& a, const Anomaly& b) {
    if (a.nearest_keyframe_index != b.nearest_keyframe_index) return a.nearest_keyframe_index < b.nearest_keyframe_index;
    return a.centroid.x() < b.centroid.x();
  });
  for (std::size_t i = 0; i < all.size(); ++i) all[i].id = int(i) + 1;
  rep.views_s = seconds(t2);
  rep.total_s = seconds(t0);
  if (progress) progress(1.0);
  if (grids_out) *grids_out = std::move(grids);
  return all;
}

}  // namespace thermomap::inspect
