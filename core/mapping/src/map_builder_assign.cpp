// The temperature of each map point from the keyframes that see it (MapBuilder::Impl::assign).
#include "map_builder_impl.h"

namespace thermomap {

PointTemperatures MapBuilder::Impl::assign(const std::vector<Eigen::Vector3f>& q, const std::vector<Eigen::Vector3f>& qn,
                                           const std::vector<float>* q_spacing,
                                           const std::vector<Eigen::Vector3f>* q_inward, const Geometry& occ,
                                           const ProgressFn& progress) const {
  const MapParams& p = params;
  const std::size_t nq = q.size();
  PointTemperatures out;
  out.temp_k.assign(nq, kNaN);
  out.views.assign(nq, 0);
  if (keyframes.empty() || nq == 0) return out;

  // Sharpness relative to the median keyframe: motion-blurred frames count less.
  std::vector<float> sharp_w(keyframes.size(), 1.f);
  if (p.weight_sharpness) {
    std::vector<float> s;
    for (const auto& k : keyframes)
      if (!k.frame.empty()) s.push_back(k.sharpness);
    if (!s.empty()) {
      std::nth_element(s.begin(), s.begin() + s.size() / 2, s.end());
      const float med = std::max(1e-6f, s[s.size() / 2]);
      for (std::size_t k = 0; k < keyframes.size(); ++k) {
        const float r = std::clamp(keyframes[k].sharpness / med, 0.1f, 1.f);
        sharp_w[k] = r * r;
      }
    }
  }

  // Coarse cells for culling per view.
  const float coarse = 4.f;
  CellIndex qcells, ocells;
  qcells.build(q, coarse, p.threads);
  ocells.build(occ.xyz, coarse, p.threads);

  const int D = std::max(1, p.zbuffer_downsample);
  const int zw = (camera.width + D - 1) / D, zh = (camera.height + D - 1) / D;
  const float cos_max = float(std::cos(p.max_incidence_deg * M_PI / 180.0));
  const float view_r = float(p.view_max_range_m);
  const float cell_radius = coarse * 0.87f;
  const float cell_reach = view_r + cell_radius;
  const float fx = float(camera.fx);
  const double rmax2 = std::pow(0.5 * camera.width, 2) + std::pow(0.5 * camera.height, 2);
  const bool distorted = camera.hasDistortion();

  // The field of view: bounds of the normalised coordinates (x/z, y/z) of the image border and the largest
  // angle of a pixel ray from the optical axis. Points outside are not projected at all (cheaper, and a
  // polynomial distortion model can fold points far outside the field of view back into the image).
  float nx_lo = kInf, nx_hi = -kInf, ny_lo = kInf, ny_hi = -kInf, half_fov = 0.f;
  {
    auto border = [&](double u, double v) {
      const Eigen::Vector3d r = camera.unproject(Eigen::Vector2d(u, v));
      nx_lo = std::min(nx_lo, float(r.x()));
      nx_hi = std::max(nx_hi, float(r.x()));
      ny_lo = std::min(ny_lo, float(r.y()));
      ny_hi = std::max(ny_hi, float(r.y()));
      half_fov = std::max(half_fov, float(std::atan(std::hypot(r.x(), r.y()))));
    };
    const double W = camera.width - 1.0, H = camera.height - 1.0;
    for (int k = 0; k <= 32; ++k) {
      const double f = k / 32.0;
      border(f * W, 0);
      border(f * W, H);
      border(0, f * H);
      border(W, f * H);
    }
  }
  // Margins: query points need only be near the image (the exact border test follows); occluders splat up to
  // 12 z-buffer cells, so they may lie a little further outside.
  const float q_margin = 0.02f, o_margin = 0.05f + 12.f * float(D) / fx;
  const float cone = half_fov + o_margin;

  auto project = [&](const Eigen::Vector3f& pc, float& u, float& v) {
    const double x = double(pc.x()) / pc.z(), y = double(pc.y()) / pc.z();
    if (!distorted) {
      u = float(camera.fx * x + camera.cx);
      v = float(camera.fy * y + camera.cy);
      return true;
    }
    const double r2 = x * x + y * y;
    const double radial = 1.0 + r2 * (camera.k1 + r2 * (camera.k2 + r2 * camera.k3));
    const double xd = x * radial + 2.0 * camera.p1 * x * y + camera.p2 * (r2 + 2.0 * x * x);
    const double yd = y * radial + camera.p1 * (r2 + 2.0 * y * y) + 2.0 * camera.p2 * x * y;
    u = float(camera.fx * xd + camera.cx);
    v = float(camera.fy * yd + camera.cy);
    return true;
  };
  auto inView = [&](const Eigen::Vector3f& pc, float margin) {
    const float x = pc.x() / pc.z(), y = pc.y() / pc.z();
    return x >= nx_lo - margin && x <= nx_hi + margin && y >= ny_lo - margin && y <= ny_hi + margin;
  };

  // One view's samples: point index, temperature, weight (negative: the sample sits on a silhouette).
  // Pass 1 and the outlier pass use the same samples, so each view is rendered once.
  struct Sample {
    std::uint32_t i;
    float temp_k;
    float w;
  };
  struct Scratch {
    std::vector<float> zbuf;
    std::vector<std::uint32_t> cand_q, cand_o;
  };
  std::vector<std::vector<Sample>> samples(keyframes.size());

  auto viewSamples = [&](std::size_t ki, Scratch& sc, std::vector<Sample>& outs) {
    const Keyframe& kf = keyframes[ki];
    if (kf.frame.empty()) return;
    const SE3 T_cw = kf.T_world_cam.inverse();
    const Eigen::Matrix3f R = T_cw.rotation().cast<float>();
    const Eigen::Vector3f t = T_cw.translation().cast<float>();
    const Eigen::Vector3f C = kf.T_world_cam.translation().cast<float>();
    const Eigen::Vector3f fwd = kf.T_world_cam.rotation().col(2).cast<float>();
    // Pose a little earlier (from the previous keyframe): a microbolometer's lag smears the scene along the
    // image motion, so a sample whose recent image path crosses a silhouette is a mixed one.
    bool have_past = false;
    Eigen::Matrix3f R_past;
    Eigen::Vector3f t_past;
    if (p.smear_s > 0 && ki > 0) {
      const Keyframe& prev = keyframes[ki - 1];
      const double gap = double(kf.stamp_ns - prev.stamp_ns) * 1e-9;
      if (gap > 1e-3 && gap < 2.0) {
        const double s_past = std::max(0.0, 1.0 - p.smear_s / gap);
        const SE3 T_past_cw = SE3::interpolate(prev.T_world_cam, kf.T_world_cam, s_past).inverse();
        R_past = T_past_cw.rotation().cast<float>();
        t_past = T_past_cw.translation().cast<float>();
        have_past = true;
      }
    }
    // Cells within reach whose bounding sphere meets the viewing cone.
    auto cull = [&](const CellIndex& cells, std::vector<std::uint32_t>& cand) {
      cand.clear();
      for (std::size_t c = 0; c < cells.keys.size(); ++c) {
        const Eigen::Vector3f d = keyCentre(cells.keys[c], cells.size) - C;
        const float dist2 = d.squaredNorm();
        if (dist2 > cell_reach * cell_reach) continue;
        const float dist = std::sqrt(dist2);
        if (dist > cell_radius) {
          const float angle = std::acos(std::clamp(d.dot(fwd) / dist, -1.f, 1.f));
          if (angle > cone + std::asin(cell_radius / dist)) continue;
        }
        cand.insert(cand.end(), cells.items.begin() + cells.start[c], cells.items.begin() + cells.start[c + 1]);
      }
    };
    cull(qcells, sc.cand_q);
    if (sc.cand_q.empty()) return;
    cull(ocells, sc.cand_o);

    // Z-buffer of the occluders, each splatted by its local spacing.
    std::vector<float>& zbuf = sc.zbuf;
    zbuf.assign(std::size_t(zw) * zh, kInf);
    for (std::uint32_t i : sc.cand_o) {
      const Eigen::Vector3f pc = transformed(R, t, occ.xyz[i]);
      if (pc.z() < float(p.min_range_m) * 0.5f || !inView(pc, o_margin)) continue;
      float u, v;
      if (!project(pc, u, v)) continue;
      const float r = std::clamp(occ.spacing_m[i] * fx / (pc.z() * D), 0.5f, 12.f);
      const float zu = u / D, zv = v / D;
      const int x0 = std::max(0, int(std::floor(zu - r + 0.5f))), x1 = std::min(zw - 1, int(std::floor(zu + r - 0.5f)));
      const int y0 = std::max(0, int(std::floor(zv - r + 0.5f))), y1 = std::min(zh - 1, int(std::floor(zv + r - 0.5f)));
      for (int y = y0; y <= y1; ++y) {
        float* row = &zbuf[std::size_t(y) * zw];
        for (int x = x0; x <= x1; ++x) row[x] = std::min(row[x], pc.z());
      }
    }

    const float border = float(p.image_border_px);
    const float W = float(camera.width), H = float(camera.height);
    for (std::uint32_t i : sc.cand_q) {
      const Eigen::Vector3f pc = transformed(R, t, q[i]);
      const float z = pc.z();
      if (z < float(p.min_range_m) || !inView(pc, q_margin)) continue;
      const float dist = pc.norm();
      if (dist > view_r) continue;
      float u, v;
      if (!project(pc, u, v)) continue;
      if (u < border || v < border || u > W - 1 - border || v > H - 1 - border) continue;
      float cosi = 1.f;
      if (!qn.empty()) {
        const Eigen::Vector3f nc = R * qn[i];
        cosi = std::abs(nc.dot(pc)) / dist;
        if (cosi < cos_max) continue;
      }
      const float spacing = q_spacing ? (*q_spacing)[i] : float(p.voxel_m);
      const float tan_i = std::min(3.f, std::sqrt(std::max(0.f, 1.f - cosi * cosi)) / std::max(cosi, 1e-3f));
      const float tol = float(p.occlusion_tolerance_m) + 0.02f * z + spacing * tan_i;
      const int zx = std::min(zw - 1, int(u / D)), zy = std::min(zh - 1, int(v / D));
      const float zmin = zbuf[std::size_t(zy) * zw + zx];
      if (z > zmin + tol) continue;  // hidden behind a nearer surface
      // Mixed pixels at silhouettes: a much nearer or much farther surface right next to the sample.
      const float jump = 2.f * tol + std::max(0.3f, 0.1f * z);
      // A sample at a silhouette is moved a few pixels away from the discontinuity, onto the same surface,
      // so edges stay sharp instead of mixing both sides; if that is impossible it is down-weighted.
      bool silhouette = false;
      float dir_x = 0, dir_y = 0;
      // Probe beyond this point's own splat: splats overhang the true silhouette by up to their radius.
      const int probe = std::clamp(int(spacing * fx / (z * D) + 2.5f), 2, 10);
      for (int k = 0; k < 8; ++k) {
        static const int ox[8] = {-1, 1, 0, 0, -1, 1, -1, 1}, oy[8] = {0, 0, -1, 1, -1, -1, 1, 1};
        const int x = zx + probe * ox[k], y = zy + probe * oy[k];
        if (x < 0 || y < 0 || x >= zw || y >= zh) continue;
        const float zn = zbuf[std::size_t(y) * zw + x];
        // An empty cell is a gap between LiDAR rings as often as sky: only finite depths count.
        if (zn < z - jump || (zn > z + jump && zn < kInf)) {
          silhouette = true;
          dir_x += float(ox[k]);
          dir_y += float(oy[k]);
        }
      }
      if (!silhouette && have_past) {
        const Eigen::Vector3f pp = R_past * q[i] + t_past;
        float up, vp;
        if (pp.z() > 0 && project(pp, up, vp)) {
          const float du = up - u, dv = vp - v;
          const float len = std::sqrt(du * du + dv * dv);
          if (len > 1.f) {
            // Walk the smear path (plus this point's probe margin) in z-buffer cells.
            const float reach = (len + float(probe * D)) / len;
            const int steps = std::min(16, int(len * reach / D) + 1);
            for (int k = 1; k <= steps && !silhouette; ++k) {
              const float f = reach * float(k) / float(steps);
              const int x = int((u + f * du) / D), y = int((v + f * dv) / D);
              if (x < 0 || y < 0 || x >= zw || y >= zh) break;
              const float zn = zbuf[std::size_t(y) * zw + x];
              if (zn < z - jump || zn > z + jump) silhouette = true;  // includes empty (sky) cells
            }
          }
        }
      }
      float edge_weight = 1.f;
      if (!silhouette && q_inward && (*q_inward)[i].squaredNorm() > 0) {
        // Edge of a surface (nothing behind it in the map, e.g. against the sky): sample a few pixels
        // inside the surface, where the pixel does not mix in what lies beyond the edge.
        const Eigen::Vector3f pin = R * (q[i] + 0.05f * (*q_inward)[i]) + t;
        float ui, vi;
        if (pin.z() > 0 && project(pin, ui, vi)) {
          const float du = ui - u, dv = vi - v, len = std::sqrt(du * du + dv * dv);
          // Only at a real edge (nothing, or something much farther, just outside): a boundary in the map
          // next to a surface of another material (a car body below its windows) is not one.
          bool open_outside = false;
          if (len > 1e-3f) {
            const float out_px = float(probe * D);
            const int ox = int((u - out_px * du / len) / D), oy = int((v - out_px * dv / len) / D);
            if (ox >= 0 && oy >= 0 && ox < zw && oy < zh) {
              const float zo = zbuf[std::size_t(oy) * zw + ox];
              open_outside = zo == kInf || zo > z + jump;
            }
          }
          if (open_outside) {
            const float su = u + 3.f * du / len, sv = v + 3.f * dv / len;
            if (su >= border && sv >= border && su <= W - 1 - border && sv <= H - 1 - border) {
              u = su;
              v = sv;
              edge_weight = 0.5f;
            }
          }
        }
      }
      if (silhouette) {
        edge_weight = float(p.silhouette_weight);
        const float len = std::sqrt(dir_x * dir_x + dir_y * dir_y);
        if (len > 0) {
          const float su = u - 3.f * dir_x / len, sv = v - 3.f * dir_y / len;
          if (su >= border && sv >= border && su <= W - 1 - border && sv <= H - 1 - border) {
            const int sx = std::min(zw - 1, int(su / D)), sy = std::min(zh - 1, int(sv / D));
            const float zs = zbuf[std::size_t(sy) * zw + sx];
            if (std::abs(zs - z) <= tol + 0.05f * z) {
              u = su;
              v = sv;
              edge_weight = 0.3f;
            }
          }
        }
      }
      // Bilinear sample of the raw counts, then kelvin.
      const int x0 = int(u), y0 = int(v);
      const float ax = u - x0, ay = v - y0;
      const std::uint16_t* c = kf.frame.counts.data() + std::size_t(y0) * kf.frame.width + x0;
      const float counts = (1 - ay) * ((1 - ax) * c[0] + ax * c[1]) +
                           ay * ((1 - ax) * c[kf.frame.width] + ax * c[kf.frame.width + 1]);
      const double apparent = radiometry.countsToKelvin(double(counts));
      const float temp = float(p.object.active() ? p.object.objectKelvin(apparent) : apparent);
      if (!std::isfinite(temp)) continue;
      double w = cosi / (1.0 + std::pow(dist / p.distance_scale_m, 2)) * sharp_w[ki];
      if (p.weight_vignetting) {
        const double du = u - camera.cx, dv = v - camera.cy;
        w *= 1.0 - 0.6 * std::min(1.0, (du * du + dv * dv) / rmax2);
      }
      w *= edge_weight;
      outs.push_back({i, temp, silhouette ? -float(w) : float(w)});
    }
  };

  // Views in parallel (each worker its own z-buffer); the samples are merged in keyframe order below, so the
  // result does not depend on the number of threads.
  const std::size_t nk = keyframes.size();
  const int workers = workerCount(p.threads, nk);
  std::atomic<std::size_t> next{0}, done{0};
  auto work = [&](bool report) {
    Scratch sc;
    for (std::size_t ki; (ki = next.fetch_add(1)) < nk;) {
      viewSamples(ki, sc, samples[ki]);
      const std::size_t d = done.fetch_add(1) + 1;
      if (report && progress) progress(0.9 * double(d) / double(nk));
    }
  };
  {
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(work, false);
    work(true);
    for (auto& th : pool) th.join();
  }

  // Fusion: weighted mean; then (outlier pass) the same samples again without those far from that mean.
  std::vector<double> sw(nq), swt(nq), sw_clean(nq);
  std::vector<std::uint16_t> views(nq);
  std::vector<float> mean1;
  const int passes = p.outlier_k > 0 ? 2 : 1;
  for (int pass = 0; pass < passes; ++pass) {
    std::fill(sw.begin(), sw.end(), 0.0);
    std::fill(swt.begin(), swt.end(), 0.0);
    std::fill(sw_clean.begin(), sw_clean.end(), 0.0);
    std::fill(views.begin(), views.end(), std::uint16_t(0));
    for (const auto& view : samples)
      for (const Sample& s : view) {
        if (pass == 1) {
          const float m = mean1[s.i];
          if (std::isfinite(m) && std::abs(s.temp_k - m) > float(p.outlier_k)) continue;
        }
        const bool silhouette = std::signbit(s.w);
        const double w = std::abs(double(s.w));
        if (!silhouette) sw_clean[s.i] += w;
        sw[s.i] += w;
        swt[s.i] += w * s.temp_k;
        if (views[s.i] < 65535) ++views[s.i];
      }
    if (pass == 0 && passes == 2) {
      mean1.assign(nq, kNaN);
      for (std::size_t i = 0; i < nq; ++i)
        if (sw[i] > 0) mean1[i] = float(swt[i] / sw[i]);
    }
  }
  for (std::size_t i = 0; i < nq; ++i) {
    // Seen only across silhouettes (thin or distant objects whose every sample mixes in what is behind):
    // no reliable temperature.
    if (p.require_clean_view && sw_clean[i] <= 0) sw[i] = 0;
    if (views[i] < p.min_views) sw[i] = 0;
    if (sw[i] > 0) {
      out.temp_k[i] = float(swt[i] / sw[i]);
      out.views[i] = views[i];
    } else {  // no view, or views that disagree with each other by more than outlier_k: no reliable value
      out.temp_k[i] = kNaN;
      out.views[i] = 0;
    }
  }
  if (progress) progress(1.0);
  return out;
}

}  // namespace thermomap
