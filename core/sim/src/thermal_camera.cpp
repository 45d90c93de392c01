// Thermal camera renderer: Embree stream queries over row bands on worker threads, supersampling in space and
// (for the microbolometer lag) in time, then blur, vignetting, fixed pattern, temporal noise, NUC and quantisation.
#include "thermomap/sim/thermal_camera.h"

#include <atomic>
#include <cmath>
#include <thread>

#include "internal.h"

namespace thermomap::sim {

using detail::Rng;

PinholeRadTan ThermalCameraConfig::defaultIntrinsics() {
  PinholeRadTan c;
  c.width = 640;
  c.height = 512;
  // FLIR A65 with the 13 mm lens: 45 x 37 deg, 17 um pitch -> f = 13 / 0.017 = 765 px.
  c.fx = c.fy = 765.0;
  c.cx = 319.5 + 1.8;
  c.cy = 255.5 - 1.2;
  c.k1 = -0.12;
  c.k2 = 0.08;
  c.p1 = 0.0004;
  c.p2 = -0.0003;
  c.k3 = 0.0;
  return c;
}

void ThermalCameraConfig::disableArtefacts() {
  samples_per_pixel = 1;
  temporal_noise = fixed_pattern = blur = lag = vignetting = nuc = false;
}

namespace {
// Runs fn(band) for bands [0, n) on `threads` threads (work stealing by an atomic counter).
template <typename Fn>
void parallelBands(int n, int threads, Fn&& fn) {
  std::atomic<int> next{0};
  auto work = [&]() {
    for (int b = next++; b < n; b = next++) fn(b);
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::min(threads, n); ++i) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
}
constexpr int kBand = 8;  // rows per work item
}  // namespace

struct ThermalCameraSim::Impl {
  Scene scene;
  ThermalCameraConfig cfg;
  std::uint64_t seed;
  int threads;
  int W, H, S;
  std::vector<Eigen::Vector3f> dirs;  // per sample (S) per pixel, camera frame, unit
  std::vector<double> sample_dt;      // exposure delay of each sample (lag)
  std::vector<float> fpn_offset, fpn_gain, vignette;
  std::vector<std::uint16_t> last_counts;
  std::vector<float> last_kelvin;
  bool have_last = false;

  Impl(const Scene& s, const ThermalCameraConfig& c, std::uint64_t sd, int th)
      : scene(s), cfg(c), seed(sd), threads(std::max(1, th)) {
    W = cfg.intrinsics.width;
    H = cfg.intrinsics.height;
    S = std::max(1, cfg.samples_per_pixel);
    // Rotated-grid pattern (4 samples) or the pixel centre (1).
    std::vector<Eigen::Vector2d> offs;
    if (S == 1) {
      offs = {{0, 0}};
    } else {
      S = 4;
      offs = {{-0.125, -0.375}, {0.375, -0.125}, {0.125, 0.375}, {-0.375, 0.125}};
    }
    dirs.resize(std::size_t(S) * W * H);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        for (int k = 0; k < S; ++k) {
          const Vec3 r = cfg.intrinsics.unproject(Eigen::Vector2d(u + offs[k].x(), v + offs[k].y()));
          dirs[(std::size_t(k) * H + v) * W + u] = r.normalized().cast<float>();
        }
    // Exponential impulse response of the bolometer: the samples sit at its quantiles (a deterministic
    // stratified time integration); the permutation decorrelates the spatial and temporal offsets.
    static const int perm[4] = {2, 0, 3, 1};
    sample_dt.resize(S);
    for (int k = 0; k < S; ++k) {
      const double q = S == 1 ? 0.5 : (perm[k] + 0.5) / S;
      sample_dt[k] = cfg.lag ? -cfg.lag_tau_s * std::log(1.0 - q) : 0.0;
    }
    Rng rng(detail::mixSeed(seed, 101));
    fpn_offset.resize(std::size_t(W) * H);
    fpn_gain.resize(std::size_t(W) * H);
    std::vector<float> col(W);
    for (auto& c2 : col) c2 = float(cfg.column_stripe_k * rng.normal());
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        fpn_offset[std::size_t(v) * W + u] = float(cfg.fpn_offset_k * rng.normal()) + col[u];
        fpn_gain[std::size_t(v) * W + u] = float(1.0 + cfg.fpn_gain_sigma * rng.normal());
      }
    vignette.resize(std::size_t(W) * H);
    const double rc = std::hypot(W / 2.0, H / 2.0);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const double r = std::hypot(u - (W - 1) / 2.0, v - (H - 1) / 2.0) / rc;
        vignette[std::size_t(v) * W + u] = float(-cfg.vignetting_k * r * r);
      }
  }

  // Steam or smoke between the camera and the surface: mixed with the obscurant's temperature (scene.h).
  double obscured(double T, const Vec3& o, const Vec3& u, double dist) const {
    for (const auto& ob : scene.obscurants()) {
      const double path = ob.pathInside(o, u, dist);
      if (path <= 0) continue;
      const double a = ob.contrast_loss * ob.weight(path);
      T = (1 - a) * T + a * ob.temp_k;
    }
    return T;
  }

  // Mean apparent temperature over the samples of each pixel.
  void shade(const std::function<SE3(double)>& pose, double t, std::vector<float>& out) {
    out.assign(std::size_t(W) * H, 0.f);
    std::vector<SE3> poses(S);
    for (int k = 0; k < S; ++k) poses[k] = pose(t - sample_dt[k]);
    const int nbands = (H + kBand - 1) / kBand;
    parallelBands(nbands, threads, [&](int b) {
      thread_local std::vector<Vec3> org, dir;
      thread_local std::vector<RayHit> hits;
      const int v0 = b * kBand, v1 = std::min(H, v0 + kBand);
      const std::size_t n = std::size_t(v1 - v0) * W;
      org.resize(n * S);
      dir.resize(n * S);
      hits.resize(n * S);
      for (int k = 0; k < S; ++k) {
        const SE3& T = poses[k];
        const Mat3 R = T.rotation();
        const Vec3 o = T.translation();
        Vec3* ok = org.data() + k * n;
        Vec3* dk = dir.data() + k * n;
        for (std::size_t i = 0; i < n; ++i) {
          ok[i] = o;
          dk[i] = R * dirs[(std::size_t(k) * H + v0) * W + i].cast<double>();
        }
        scene.intersect(n, ok, dk, t - sample_dt[k], hits.data() + k * n);
      }
      float* dst = out.data() + std::size_t(v0) * W;
      // The procedural texture (two octaves of value noise, the largest shading cost) is evaluated once per
      // pixel and material: the samples of one pixel lie a fraction of a pixel apart, far below the texture's
      // scale, unless they hit different surfaces (then each gets its own).
      const auto& mats = scene.materials();
      for (std::size_t i = 0; i < n; ++i) {
        double acc = 0;
        int tex_mat = -2, tex_obj = -2;
        Vec3 tex_p = Vec3::Zero();
        double tex = 0;
        for (int k = 0; k < S; ++k) {
          const RayHit& h = hits[k * n + i];
          if (!h.hit) {
            acc += obscured(scene.skyTemperatureK(dir[k * n + i]), org[k * n + i], dir[k * n + i], 1e4);
            continue;
          }
          const double near = 0.02 * mats[h.material].texture_scale_m;
          if (h.material != tex_mat || h.object != tex_obj || (h.point_local - tex_p).squaredNorm() > near * near) {
            tex = scene.textureK(h.material, h.point_local);
            tex_mat = h.material;
            tex_obj = h.object;
            tex_p = h.point_local;
          }
          acc += obscured(scene.apparentTemperatureK(h.material, h.point_local, t - sample_dt[k], h.object, tex),
                          org[k * n + i], dir[k * n + i], h.distance_m);
        }
        dst[i] = float(acc / S);
      }
    });
  }

  void blur(std::vector<float>& img) const {
    const double s = cfg.blur_sigma_px;
    const int r = std::max(1, int(std::ceil(2.5 * s)));
    std::vector<float> k(2 * r + 1);
    double sum = 0;
    for (int i = -r; i <= r; ++i) sum += (k[i + r] = float(std::exp(-0.5 * i * i / (s * s))));
    for (auto& x : k) x = float(x / sum);
    std::vector<float> tmp(img.size());
    const int nbands = (H + kBand - 1) / kBand;
    parallelBands(nbands, threads, [&](int b) {
      for (int v = b * kBand; v < std::min(H, (b + 1) * kBand); ++v)
        for (int u = 0; u < W; ++u) {
          float acc = 0;
          for (int i = -r; i <= r; ++i) acc += k[i + r] * img[std::size_t(v) * W + std::clamp(u + i, 0, W - 1)];
          tmp[std::size_t(v) * W + u] = acc;
        }
    });
    parallelBands(nbands, threads, [&](int b) {
      for (int v = b * kBand; v < std::min(H, (b + 1) * kBand); ++v)
        for (int u = 0; u < W; ++u) {
          float acc = 0;
          for (int i = -r; i <= r; ++i) acc += k[i + r] * tmp[std::size_t(std::clamp(v + i, 0, H - 1)) * W + u];
          img[std::size_t(v) * W + u] = acc;
        }
    });
  }

  // NUC events: index of the event whose freeze covers t (or -1), its start, and the accumulated offset at t.
  // Periodic (first at nuc_first_s, then every nuc_period_s) or at the listed nuc_times_s.
  double nucStart(int k) const {
    return cfg.nuc_times_s.empty() ? cfg.nuc_first_s + k * cfg.nuc_period_s : cfg.nuc_times_s[std::size_t(k)];
  }
  int nucFreezeIndex(double t) const {
    if (!cfg.nuc) return -1;
    if (!cfg.nuc_times_s.empty()) {
      for (std::size_t i = cfg.nuc_times_s.size(); i-- > 0;)
        if (t >= cfg.nuc_times_s[i] && t < cfg.nuc_times_s[i] + cfg.nuc_freeze_s) return int(i);
      return -1;
    }
    if (cfg.nuc_period_s <= 0) return -1;
    if (t < cfg.nuc_first_s) return -1;
    const int k = int(std::floor((t - cfg.nuc_first_s) / cfg.nuc_period_s));
    const double start = cfg.nuc_first_s + k * cfg.nuc_period_s;
    return t < start + cfg.nuc_freeze_s ? k : -1;
  }
  double nucOffset(double t) const {
    if (!cfg.nuc) return 0.0;
    int done = 0;  // events whose freeze has ended by t
    if (!cfg.nuc_times_s.empty()) {
      for (double s0 : cfg.nuc_times_s) done += t >= s0 + cfg.nuc_freeze_s;
    } else {
      if (cfg.nuc_period_s <= 0 || t < cfg.nuc_first_s + cfg.nuc_freeze_s) return 0.0;
      done = int(std::floor((t - cfg.nuc_first_s - cfg.nuc_freeze_s) / cfg.nuc_period_s)) + 1;
    }
    double off = 0;
    for (int i = 0; i < done; ++i) {
      Rng r(detail::mixSeed(seed, 7000 + i));
      off += cfg.nuc_offset_jump_k * r.normal();
    }
    return off;
  }

  std::vector<float> kelvin(const std::function<SE3(double)>& pose, double t) {
    std::vector<float> img;
    shade(pose, t, img);
    if (cfg.blur && cfg.blur_sigma_px > 0) blur(img);
    const double nuc_off = nucOffset(t);
    // Noise streams per frame time and row band: the same bytes whatever the thread count.
    const std::uint64_t frame_key = 1000003ull + std::uint64_t(std::llround(t * 1e6));
    const int nbands = (H + kBand - 1) / kBand;
    parallelBands(nbands, threads, [&](int b) {
      Rng rng(detail::mixSeed(seed, frame_key * 4099ull + std::uint64_t(b)));
      const std::size_t i0 = std::size_t(b) * kBand * W, i1 = std::min(img.size(), std::size_t(b + 1) * kBand * W);
      for (std::size_t i = i0; i < i1; ++i) {
        double T = img[i];
        if (cfg.vignetting) T += vignette[i];
        if (cfg.fixed_pattern) T = 293.15 + fpn_gain[i] * (T - 293.15) + fpn_offset[i];
        T += nuc_off;
        if (cfg.temporal_noise) T += cfg.netd_k * rng.normal();
        img[i] = float(T);
      }
    });
    return img;
  }

  ThermalFrame quantise(const std::vector<float>& k, double t, std::uint64_t index) const {
    ThermalFrame f;
    f.width = W;
    f.height = H;
    f.index = index;
    f.stamp_ns = std::llround(t * 1e9);
    f.counts.resize(k.size());
    const double maxc = std::ldexp(1.0, cfg.bits) - 1;
    for (std::size_t i = 0; i < k.size(); ++i)
      f.counts[i] = std::uint16_t(std::clamp(std::round(cfg.radiometry.kelvinToCounts(k[i])), 0.0, maxc));
    return f;
  }
};

ThermalCameraSim::ThermalCameraSim(const Scene& scene, const ThermalCameraConfig& config, std::uint64_t seed, int threads)
    : impl_(std::make_unique<Impl>(scene, config, seed, threads)) {}
ThermalCameraSim::~ThermalCameraSim() = default;

const ThermalCameraConfig& ThermalCameraSim::config() const { return impl_->cfg; }
bool ThermalCameraSim::frozenAt(double t) const { return impl_->nucFreezeIndex(t) >= 0; }

std::vector<float> ThermalCameraSim::renderKelvin(const std::function<SE3(double)>& pose, double t) {
  return impl_->kelvin(pose, t);
}

ThermalFrame ThermalCameraSim::render(const std::function<SE3(double)>& pose, double t, std::uint64_t index) {
  auto& I = *impl_;
  const int nuc = I.nucFreezeIndex(t);
  if (nuc >= 0) {
    // Shutter closed: the camera repeats the last image it had before the NUC.
    if (!I.have_last) {
      const double before = I.nucStart(nuc) - 1e-3;
      I.last_kelvin = I.kelvin(pose, std::max(0.0, before));
      I.last_counts = I.quantise(I.last_kelvin, before, index).counts;
      I.have_last = true;
    }
    ThermalFrame f;
    f.width = I.W;
    f.height = I.H;
    f.index = index;
    f.stamp_ns = std::llround(t * 1e9);
    f.counts = I.last_counts;
    return f;
  }
  I.last_kelvin = I.kelvin(pose, t);
  ThermalFrame f = I.quantise(I.last_kelvin, t, index);
  I.last_counts = f.counts;
  I.have_last = true;
  return f;
}

ThermalFrame ThermalCameraSim::render(const SE3& T, double t, std::uint64_t index) {
  return render([&](double) { return T; }, t, index);
}

ThermalTruth ThermalCameraSim::renderTruth(const SE3& T, double t) const {
  const auto& I = *impl_;
  ThermalTruth out;
  out.width = I.W;
  out.height = I.H;
  const std::size_t n = std::size_t(I.W) * I.H;
  out.temp_k.resize(n);
  out.depth_m.resize(n);
  out.material.resize(n);
  const Mat3 R = T.rotation();
  std::vector<Vec3> org(I.W, T.translation()), dir(I.W), cam(I.W);
  std::vector<RayHit> hits(I.W);
  for (int v = 0; v < I.H; ++v) {
    for (int u = 0; u < I.W; ++u) {
      cam[u] = I.cfg.intrinsics.unproject(Eigen::Vector2d(u, v));
      dir[u] = R * cam[u];
    }
    I.scene.intersect(std::size_t(I.W), org.data(), dir.data(), t, hits.data());
    for (int u = 0; u < I.W; ++u) {
      const std::size_t i = std::size_t(v) * I.W + u;
      const RayHit& h = hits[u];
      if (h.hit) {
        out.temp_k[i] = float(I.scene.apparentTemperatureK(h.material, h.point_local, t, h.object));
        out.depth_m[i] = float(h.distance_m / cam[u].norm());  // z of the hit (ray has z = 1 per unit)
        out.material[i] = h.material;
      } else {
        out.temp_k[i] = float(I.scene.skyTemperatureK(dir[u]));
        out.depth_m[i] = 0.f;
        out.material[i] = -1;
      }
    }
  }
  return out;
}

}  // namespace thermomap::sim
