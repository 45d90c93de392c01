// VLP-16 simulator: device firing order and timing, per-firing poses, strongest return, real packet bytes.
#include "thermomap/sim/lidar_sim.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>

#include "internal.h"
#include "thermomap/io/velodyne.h"

namespace thermomap::sim {

using detail::Rng;

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr std::int64_t kHourUs = 3600LL * 1000000LL;

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = std::uint8_t(v & 0xFF);
  p[1] = std::uint8_t(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = std::uint8_t((v >> (8 * i)) & 0xFF);
}
}  // namespace

const std::array<double, 16>& Vlp16Sim::elevationsDeg() {
  static const std::array<double, 16> e = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
  return e;
}
const std::array<double, 16>& Vlp16Sim::verticalOffsetsM() {
  static const std::array<double, 16> v = {0.0112, -0.0007, 0.0097, -0.0022, 0.0081, -0.0037, 0.0066, -0.0051,
                                           0.0051, -0.0066, 0.0037, -0.0081, 0.0022, -0.0097, 0.0007, -0.0112};
  return v;
}
int Vlp16Sim::ringOfLaser(int laser) { return laser % 2 == 0 ? laser / 2 : 8 + laser / 2; }

struct Vlp16Sim::Impl {
  Scene scene;
  LidarConfig cfg;
  std::uint64_t seed;
  std::int64_t next_packet = 0;   // index of the next data packet to emit
  std::int64_t next_position = 0; // index of the next position packet
  double cos_el[16], sin_el[16];

  double packetTime(std::int64_t p) const { return p * kSequencesPerPacket * kSequencePeriodUs * 1e-6; }
  double azimuthAt(double t) const {
    double a = std::fmod(cfg.start_azimuth_deg + 360.0 * cfg.rate_hz * t, 360.0);
    if (a < 0) a += 360.0;
    return a;
  }
  std::uint32_t topOfHourUs(double t) const {
    const std::int64_t us = (cfg.clock_origin_ns + std::llround(t * 1e9)) / 1000;
    return std::uint32_t(((us % kHourUs) + kHourUs) % kHourUs);
  }

  void dataPacket(std::int64_t p, const std::function<SE3(double)>& pose, std::vector<LidarPacket>& out,
                  std::vector<SimLidarReturn>* truth) {
    LidarPacket pk;
    pk.bytes.assign(kVelodyneDataPacketSize, 0);
    pk.port = 2368;
    const double t_packet = packetTime(p);
    std::uint8_t* b = pk.bytes.data();
    Vec3 org[16], dir[16];
    RayHit hits[16];
    const double sweep_t0 = std::floor(t_packet * cfg.rate_hz) / cfg.rate_hz;  // without motion distortion
    for (int blk = 0; blk < 12; ++blk) {
      std::uint8_t* bb = b + blk * 100;
      bb[0] = 0xFF;
      bb[1] = 0xEE;
      const double t_blk = t_packet + 2 * blk * kSequencePeriodUs * 1e-6;
      put16(bb + 2, std::uint16_t(std::lround(azimuthAt(t_blk) * 100.0) % 36000));
      for (int seq = 0; seq < 2; ++seq) {
        const double t_seq = t_blk + seq * kSequencePeriodUs * 1e-6;
        const SE3 T = pose(cfg.motion_distortion ? t_seq : sweep_t0);
        const Mat3 R = T.rotation();
        double az[16];
        for (int l = 0; l < 16; ++l) {
          const double tl = t_seq + l * kLaserPeriodUs * 1e-6;
          az[l] = azimuthAt(tl);
          const double a = az[l] * kDeg;
          // Velodyne convention: azimuth clockwise from +x seen from above; x forward, y left, z up.
          const Vec3 d(cos_el[l] * std::cos(a), -cos_el[l] * std::sin(a), sin_el[l]);
          // Each beam leaves from its own height on the sensor axis (VLP-16 manual, vertical correction).
          org[l] = T * Vec3(0, 0, verticalOffsetsM()[l]);
          dir[l] = R * d;
        }
        scene.intersect(16, org, dir, t_seq, hits, 0.0, cfg.max_range_m + 5.0);
        // Noise stream per firing sequence: independent of how fire() intervals are cut.
        Rng rng(detail::mixSeed(seed, 0x5EED0000ull + std::uint64_t(p * 24 + blk * 2 + seq)));
        for (int l = 0; l < 16; ++l) {
          std::uint8_t* ch = bb + 4 + (seq * 16 + l) * 3;
          const double n1 = rng.normal(), u1 = rng.uniform();
          const RayHit& h = hits[l];
          if (!h.hit) continue;
          const double cosi = std::abs(h.normal_world.dot(dir[l]));
          if (cfg.grazing_dropout) {
            if (cosi < cfg.grazing_cos_min) continue;
            if (cosi < 3 * cfg.grazing_cos_min && u1 > (cosi - cfg.grazing_cos_min) / (2 * cfg.grazing_cos_min)) continue;
          }
          double range = h.distance_m + (cfg.range_noise ? cfg.range_noise_m * n1 : 0.0);
          bool spurious = false;
          if (!scene.obscurants().empty()) {
            // Steam or smoke on the beam: lost, or a near return from inside the cloud (own stream, so scenes
            // without obscurants keep their bytes).
            Rng orng(detail::mixSeed(seed, 0x0B5C0000ull + std::uint64_t((p * 24 + blk * 2 + seq) * 16 + l)));
            bool lost = false;
            for (const auto& ob : scene.obscurants()) {
              double entry = 0;
              const double path = ob.pathInside(org[l], dir[l], h.distance_m, &entry);
              if (path <= 0) continue;
              const double w = ob.weight(path), u_lost = orng.uniform(), u_near = orng.uniform(), u_at = orng.uniform();
              if (u_lost < ob.return_loss * w) {
                lost = true;
                break;
              }
              // Spurious: from the first 3 m of cloud on the beam (beyond the minimum range).
              const double near0 = std::max(entry, cfg.min_range_m + 0.01), near1 = entry + std::min(path, 3.0);
              if (!spurious && u_near < ob.spurious * w && near1 > near0) {
                spurious = true;
                range = near0 + u_at * (near1 - near0);
              }
            }
            if (lost) continue;
          }
          if (range < cfg.min_range_m || range > cfg.max_range_m) continue;
          const long q = std::lround(range / 0.002);
          if (q <= 0 || q > 65535) continue;
          const auto& mats = scene.materials();
          const double refl0 = h.material >= 0 && h.material < int(mats.size()) ? mats[h.material].reflectivity : 10.0;
          const std::uint8_t refl =
              spurious ? std::uint8_t(3) : std::uint8_t(std::clamp(std::lround(refl0 * (0.6 + 0.4 * cosi)), 1L, 255L));
          put16(ch, std::uint16_t(q));
          ch[2] = refl;
          if (truth) {
            SimLidarReturn r;
            r.time_s = t_seq + l * kLaserPeriodUs * 1e-6;
            r.laser = l;
            r.ring = ringOfLaser(l);
            r.azimuth_deg = az[l];
            r.elevation_deg = elevationsDeg()[l];
            r.range_m = range;
            r.true_range_m = h.distance_m;
            const double a = az[l] * kDeg;
            r.point_lidar = range * Vec3(cos_el[l] * std::cos(a), -cos_el[l] * std::sin(a), sin_el[l]) +
                            Vec3(0, 0, verticalOffsetsM()[l]);
            r.point_world = spurious ? Vec3(org[l] + range * dir[l]) : h.point_world;
            r.material = spurious ? -1 : h.material;
            r.object = h.object;
            r.reflectivity = refl;
            truth->push_back(r);
          }
        }
      }
    }
    put32(b + 1200, topOfHourUs(t_packet));
    b[1204] = 0x37;  // strongest return
    b[1205] = 0x22;  // VLP-16
    // Captured when the last firing of the packet is done.
    pk.stamp_ns = cfg.clock_origin_ns + std::llround((t_packet + kSequencesPerPacket * kSequencePeriodUs * 1e-6) * 1e9);
    out.push_back(std::move(pk));
  }

  void positionPacket(double t, const std::function<SE3(double)>& pose, std::vector<LidarPacket>& out) {
    LidarPacket pk;
    pk.bytes.assign(kVelodynePositionPacketSize, 0);
    pk.port = 8308;
    std::uint8_t* b = pk.bytes.data();
    put32(b + 198, topOfHourUs(t));
    b[202] = 2;  // PPS locked
    const std::int64_t ns = cfg.clock_origin_ns + std::llround(t * 1e9);
    const std::time_t secs = std::time_t(ns / 1000000000LL);
    std::tm tm{};
    gmtime_r(&secs, &tm);
    // Position from the world x/y (east/north metres) around a fixed reference.
    const Vec3 p = pose(t).translation();
    const double lat = 48.0 + p.y() / 111320.0, lon = 11.0 + p.x() / (111320.0 * std::cos(48.0 * kDeg));
    // ddmm.mmmm with the minutes rounded first, so 47.99999 deg is 4800.0000 and never 4760.0000.
    const long long lat_u = std::llround(lat * 600000.0), lon_u = std::llround(lon * 600000.0);
    char body[128];
    std::snprintf(body, sizeof(body), "GPRMC,%02d%02d%02d,A,%02lld%02lld.%04lld,N,%03lld%02lld.%04lld,E,000.0,000.0,%02d%02d%02d,,,A",
                  tm.tm_hour, tm.tm_min, tm.tm_sec, lat_u / 600000, (lat_u % 600000) / 10000, lat_u % 10000,
                  lon_u / 600000, (lon_u % 600000) / 10000, lon_u % 10000, tm.tm_mday, tm.tm_mon + 1, tm.tm_year % 100);
    std::uint8_t cs = 0;
    for (const char* c = body; *c; ++c) cs ^= std::uint8_t(*c);
    char sentence[160];
    std::snprintf(sentence, sizeof(sentence), "$%s*%02X\r\n", body, cs);
    std::memcpy(b + 206, sentence, std::min<std::size_t>(std::strlen(sentence), 300));
    pk.stamp_ns = ns;
    out.push_back(std::move(pk));
  }
};

Vlp16Sim::Vlp16Sim(const Scene& scene, const LidarConfig& config, std::uint64_t seed) : impl_(std::make_unique<Impl>()) {
  impl_->scene = scene;
  impl_->cfg = config;
  impl_->seed = seed;
  for (int l = 0; l < 16; ++l) {
    impl_->cos_el[l] = std::cos(elevationsDeg()[l] * kDeg);
    impl_->sin_el[l] = std::sin(elevationsDeg()[l] * kDeg);
  }
}
Vlp16Sim::~Vlp16Sim() = default;
const LidarConfig& Vlp16Sim::config() const { return impl_->cfg; }

void Vlp16Sim::fire(double t0, double t1, const std::function<SE3(double)>& pose, std::vector<LidarPacket>& packets,
                    std::vector<SimLidarReturn>* truth) {
  auto& I = *impl_;
  const double period = kSequencesPerPacket * kSequencePeriodUs * 1e-6;
  std::int64_t p = std::max<std::int64_t>(I.next_packet, std::int64_t(std::ceil(t0 / period - 1e-9)));
  const std::size_t first = packets.size();
  for (; I.packetTime(p) < t1; ++p) {
    if (I.packetTime(p) < t0) continue;
    I.dataPacket(p, pose, packets, truth);
  }
  I.next_packet = p;
  if (I.cfg.position_packets && I.cfg.position_rate_hz > 0) {
    std::int64_t k = std::max<std::int64_t>(I.next_position, std::int64_t(std::ceil(t0 * I.cfg.position_rate_hz - 1e-9)));
    for (; k / I.cfg.position_rate_hz < t1; ++k) I.positionPacket(k / I.cfg.position_rate_hz, pose, packets);
    I.next_position = k;
  }
  std::stable_sort(packets.begin() + first, packets.end(),
                   [](const LidarPacket& a, const LidarPacket& b) { return a.stamp_ns < b.stamp_ns; });
}

}  // namespace thermomap::sim
