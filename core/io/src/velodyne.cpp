// Velodyne data packet decoding and rotation assembly, per the VLP-16, VLP-32C and HDL-32E user manuals.
#include "thermomap/io/velodyne.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "velodyne_internal.h"

namespace thermomap {

namespace {

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
constexpr int kBlocks = 12;
constexpr int kBlockBytes = 100;
constexpr int kChannelsPerBlock = 32;
constexpr std::uint16_t kUpperBlockFlag = 0xEEFF;  // bytes FF EE on the wire

// Elevation (deg) per laser id in firing order, VLP-16 manual table 9-1.
constexpr std::array<float, 16> kVlp16Elevation = {-15, 1, -13, 3, -11, 5, -9, 7, -7, 9, -5, 11, -3, 13, -1, 15};
// Vertical offset (mm) of each VLP-16 beam origin from the sensor centre, same table.
constexpr std::array<float, 16> kVlp16VerticalOffsetMm = {11.2f, -0.7f, 9.7f, -2.2f, 8.1f, -3.7f, 6.6f, -5.1f,
                                                         5.1f,  -6.6f, 3.7f, -8.1f, 2.2f, -9.7f, 0.7f, -11.2f};
// VLP-32C manual: elevation and azimuth offset per laser id (two lasers fire together).
constexpr std::array<float, 32> kVlp32cElevation = {
    -25,    -1,     -1.667f, -15.639f, -11.31f, 0,      -0.667f, -8.843f, -7.254f, 0.333f, -0.333f,
    -6.148f, -5.333f, 1.333f, 0.667f,  -4,      -4.667f, 1.667f, 1,       -3.667f, -3.333f, 3.333f,
    2.333f, -2.667f, -3,     7,        4.667f,  -2.333f, -2,     15,      10.333f, -1.333f};
constexpr std::array<float, 32> kVlp32cAzimuthOffset = {1.4f,  -4.2f, 1.4f, -1.4f, 1.4f, -1.4f, 4.2f,  -1.4f,
                                                        1.4f,  -4.2f, 1.4f, -1.4f, 4.2f, -1.4f, 4.2f,  -1.4f,
                                                        1.4f,  -4.2f, 1.4f, -4.2f, 4.2f, -1.4f, 1.4f,  -1.4f,
                                                        1.4f,  -1.4f, 1.4f, -4.2f, 4.2f, -1.4f, 1.4f,  -1.4f};
// HDL-32E manual: elevation per laser id in firing order.
constexpr std::array<float, 32> kHdl32eElevation = {
    -30.67f, -9.33f, -29.33f, -8.00f, -28.00f, -6.67f, -26.67f, -5.33f, -25.33f, -4.00f, -24.00f,
    -2.67f,  -22.67f, -1.33f, -21.33f, 0.00f,  -20.00f, 1.33f,  -18.67f, 2.67f,  -17.33f, 4.00f,
    -16.00f, 5.33f,  -14.67f, 6.67f,  -13.33f, 8.00f,  -12.00f, 9.33f,  -10.67f, 10.67f};

struct LaserGeometry {
  float cos_elev = 1, sin_elev = 0;
  float azimuth_offset_deg = 0;
  float vertical_offset_m = 0;
  std::uint16_t ring = 0;
};

struct ModelTable {
  VelodyneModel model = VelodyneModel::Unknown;
  int lasers = 0;
  int sequences_per_block = 1;  // VLP-16 packs two 16-laser firing sequences in one block
  double sequence_us = 0;       // firing sequence period (including recharge)
  double distance_m = 0.002;    // distance LSB
  std::array<LaserGeometry, 32> laser{};
  std::array<double, 32> laser_time_us{};  // firing time of each laser within its sequence

  double blockUs() const { return sequences_per_block * sequence_us; }
};

template <std::size_t N>
void fillGeometry(ModelTable& t, const std::array<float, N>& elev, const float* az_offset, const float* vert_mm) {
  std::array<int, N> order{};
  for (std::size_t i = 0; i < N; ++i) order[i] = int(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return elev[a] < elev[b]; });
  for (std::size_t r = 0; r < N; ++r) t.laser[order[r]].ring = std::uint16_t(r);
  for (std::size_t i = 0; i < N; ++i) {
    t.laser[i].cos_elev = float(std::cos(elev[i] * kDegToRad));
    t.laser[i].sin_elev = float(std::sin(elev[i] * kDegToRad));
    t.laser[i].azimuth_offset_deg = az_offset ? az_offset[i] : 0.f;
    t.laser[i].vertical_offset_m = vert_mm ? vert_mm[i] * 1e-3f : 0.f;
  }
}

ModelTable makeTable(VelodyneModel m) {
  ModelTable t;
  t.model = m;
  switch (m) {
    case VelodyneModel::VLP16:
      // 16 lasers 2.304 us apart, then recharge: 55.296 us per sequence, two sequences per block.
      t.lasers = 16;
      t.sequences_per_block = 2;
      t.sequence_us = 55.296;
      t.distance_m = 0.002;
      for (int i = 0; i < 16; ++i) t.laser_time_us[i] = 2.304 * i;
      fillGeometry(t, kVlp16Elevation, nullptr, kVlp16VerticalOffsetMm.data());
      break;
    case VelodyneModel::VLP32C:
      // Lasers fire in pairs, 16 firings 2.304 us apart, 55.296 us per sequence; 4 mm distance LSB.
      t.lasers = 32;
      t.sequences_per_block = 1;
      t.sequence_us = 55.296;
      t.distance_m = 0.004;
      for (int i = 0; i < 32; ++i) t.laser_time_us[i] = 2.304 * (i / 2);
      fillGeometry(t, kVlp32cElevation, kVlp32cAzimuthOffset.data(), nullptr);
      break;
    case VelodyneModel::HDL32E:
      // 32 lasers 1.152 us apart plus 8 idle slots: 46.08 us per sequence.
      t.lasers = 32;
      t.sequences_per_block = 1;
      t.sequence_us = 46.08;
      t.distance_m = 0.002;
      for (int i = 0; i < 32; ++i) t.laser_time_us[i] = 1.152 * i;
      fillGeometry(t, kHdl32eElevation, nullptr, nullptr);
      break;
    case VelodyneModel::Unknown:
      break;
  }
  return t;
}

const ModelTable& table(VelodyneModel m) {
  static const ModelTable vlp16 = makeTable(VelodyneModel::VLP16);
  static const ModelTable vlp32c = makeTable(VelodyneModel::VLP32C);
  static const ModelTable hdl32e = makeTable(VelodyneModel::HDL32E);
  static const ModelTable unknown = makeTable(VelodyneModel::Unknown);
  switch (m) {
    case VelodyneModel::VLP16: return vlp16;
    case VelodyneModel::VLP32C: return vlp32c;
    case VelodyneModel::HDL32E: return hdl32e;
    default: return unknown;
  }
}

inline std::uint16_t le16(const std::uint8_t* p) { return std::uint16_t(p[0] | (p[1] << 8)); }
inline std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

inline float wrap360(double deg) {
  double a = std::fmod(deg, 360.0);
  if (a < 0) a += 360.0;
  if (a >= 360.0) a -= 360.0;
  return float(a);
}

inline double azimuthGap(double from_deg, double to_deg) {
  double g = to_deg - from_deg;
  if (g < 0) g += 360.0;
  return g;
}

std::string hexByte(std::uint8_t b) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", unsigned(b));
  return buf;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Reads the fixed part of a data packet into `info`; false (with info.error) if it is not one.
bool readHeader(const std::uint8_t* payload, std::size_t size, const std::optional<VelodyneModel>& force,
                PacketInfo& info) {
  info = PacketInfo{};
  if (payload == nullptr || size != kVelodyneDataPacketSize) {
    info.error = "data packet payload is " + std::to_string(size) + " bytes, expected " +
                 std::to_string(kVelodyneDataPacketSize);
    return false;
  }
  info.top_of_hour_us = le32(payload + 1200);
  info.factory_return_byte = payload[1204];
  info.factory_product_byte = payload[1205];
  info.factory_model = modelFromFactoryByte(info.factory_product_byte);
  switch (info.factory_return_byte) {
    case 0x38: info.return_mode = ReturnMode::Last; break;
    case 0x39: info.return_mode = ReturnMode::Dual; break;
    default: info.return_mode = ReturnMode::Strongest; break;  // 0x37, or firmware without factory bytes
  }
  info.model = force ? *force : info.factory_model;
  for (int b = 0; b < kBlocks; ++b) {
    const std::uint8_t* blk = payload + b * kBlockBytes;
    const std::uint16_t flag = le16(blk);
    if (flag != kUpperBlockFlag) {
      info.error = "block " + std::to_string(b) + " (byte " + std::to_string(b * kBlockBytes) + ") flag " +
                   hexByte(blk[0]) + " " + hexByte(blk[1]) + ", expected 0xFF 0xEE";
      return false;
    }
    const std::uint16_t az = le16(blk + 2);
    if (az >= 36000) {
      info.error = "block " + std::to_string(b) + " azimuth " + std::to_string(az) + " (0.01 deg) is not below 36000";
      return false;
    }
    if (b == 0) info.first_azimuth_deg = az * 0.01f;
  }
  if (info.model == VelodyneModel::Unknown) {
    info.error = "unknown product id " + hexByte(info.factory_product_byte) +
                 " in factory byte 1205 (expected 0x22 VLP-16, 0x28 VLP-32C or 0x21 HDL-32E); force the model";
    return false;
  }
  return true;
}

}  // namespace

std::string toString(VelodyneModel model) {
  switch (model) {
    case VelodyneModel::VLP16: return "VLP-16";
    case VelodyneModel::VLP32C: return "VLP-32C";
    case VelodyneModel::HDL32E: return "HDL-32E";
    default: return "unknown";
  }
}

std::string toString(ReturnMode mode) {
  switch (mode) {
    case ReturnMode::Strongest: return "strongest";
    case ReturnMode::Last: return "last";
    case ReturnMode::Dual: return "dual";
  }
  return "unknown";
}

std::optional<VelodyneModel> parseVelodyneModel(const std::string& name) {
  std::string s;
  for (char c : name)
    if (c != '-' && c != '_' && c != ' ') s += char(std::toupper(static_cast<unsigned char>(c)));
  if (s == "VLP16" || s == "PUCK") return VelodyneModel::VLP16;
  if (s == "VLP32C" || s == "VLP32" || s == "ULTRAPUCK") return VelodyneModel::VLP32C;
  if (s == "HDL32E" || s == "HDL32") return VelodyneModel::HDL32E;
  return std::nullopt;
}

VelodyneModel modelFromFactoryByte(std::uint8_t product_id) {
  switch (product_id) {
    case 0x21: return VelodyneModel::HDL32E;
    case 0x22: return VelodyneModel::VLP16;
    case 0x28: return VelodyneModel::VLP32C;
    default: return VelodyneModel::Unknown;
  }
}

int laserCount(VelodyneModel model) { return table(model).lasers; }

double packetPeriodUs(VelodyneModel model, ReturnMode mode) {
  const ModelTable& t = table(model);
  const int distinct_blocks = mode == ReturnMode::Dual ? kBlocks / 2 : kBlocks;
  return distinct_blocks * t.blockUs();
}

double blockPeriodUs(VelodyneModel model) { return table(model).blockUs(); }

VelodyneDecoder::VelodyneDecoder(std::optional<VelodyneModel> force_model) : force_model_(force_model) {
  if (force_model_ && *force_model_ == VelodyneModel::Unknown) force_model_.reset();
}

PacketInfo VelodyneDecoder::inspect(const std::uint8_t* payload, std::size_t size) const {
  PacketInfo info;
  info.ok = readHeader(payload, size, force_model_, info);
  return info;
}

PacketInfo VelodyneDecoder::decode(const std::uint8_t* payload, std::size_t size, std::int64_t packet_stamp_ns,
                                   std::vector<LidarPoint>& out) const {
  return detail::decodePacket(*this, payload, size, packet_stamp_ns, out, nullptr);
}

namespace detail {

PacketInfo decodePacket(const VelodyneDecoder& decoder, const std::uint8_t* payload, std::size_t size,
                        std::int64_t packet_stamp_ns, std::vector<LidarPoint>& out, std::vector<FiringMark>* marks) {
  PacketInfo info;
  if (!readHeader(payload, size, decoder.forcedModel(), info)) return info;
  const ModelTable& t = table(info.model);
  const bool dual = info.return_mode == ReturnMode::Dual;
  const int blocks_per_firing = dual ? 2 : 1;
  const int firings = kBlocks / blocks_per_firing;
  const double block_us = t.blockUs();

  std::array<double, kBlocks> firing_az{};
  for (int f = 0; f < firings; ++f) firing_az[f] = le16(payload + f * blocks_per_firing * kBlockBytes + 2) * 0.01;
  // Azimuth advance over one firing block, from the next block's azimuth (the last block reuses the previous
  // gap, as the manuals do). A gap far above the rotation speed limit is a dropped block; reuse the last good.
  std::array<double, kBlocks> gap{};
  double last_good = 0;
  bool have_good = false;
  for (int f = 0; f + 1 < firings; ++f) {
    const double g = azimuthGap(firing_az[f], firing_az[f + 1]);
    if (g < 5.0) {
      gap[f] = g;
      last_good = g;
      have_good = true;
    } else {
      gap[f] = -1;
    }
  }
  for (int f = 0; f + 1 < firings; ++f)
    if (gap[f] < 0) gap[f] = have_good ? last_good : 0;
  gap[firings - 1] = firings >= 2 ? gap[firings - 2] : 0;

  out.reserve(out.size() + std::size_t(kBlocks * kChannelsPerBlock));
  for (int f = 0; f < firings; ++f) {
    const double deg_per_us = gap[f] / block_us;
    for (int seq = 0; seq < t.sequences_per_block; ++seq) {
      const double seq_us = f * block_us + seq * t.sequence_us;
      if (marks) {
        FiringMark m;
        m.azimuth_deg = wrap360(firing_az[f] + deg_per_us * (seq * t.sequence_us));
        m.begin = out.size();
        m.stamp_ns = packet_stamp_ns + std::int64_t(std::llround(seq_us * 1000.0));
        marks->push_back(m);
      }
      for (int rb = 0; rb < blocks_per_firing; ++rb) {
        const int b = f * blocks_per_firing + rb;
        const std::uint8_t* blk = payload + b * kBlockBytes + 4;
        for (int laser = 0; laser < t.lasers; ++laser) {
          const int ch = seq * t.lasers + laser;
          const std::uint8_t* rec = blk + ch * 3;
          const std::uint16_t raw = le16(rec);
          if (raw == 0) {
            ++info.zero_returns;
            continue;
          }
          if (dual && rb == 1) {
            // The manuals report the second-strongest return when the strongest is also the last, but some
            // firmware repeats it: skip the exact repeat rather than doubling the point.
            const std::uint8_t* prev = rec - kBlockBytes;
            if (le16(prev) == raw && prev[2] == rec[2]) continue;
          }
          const LaserGeometry& g = t.laser[laser];
          const double t_in_block_us = seq * t.sequence_us + t.laser_time_us[laser];
          const double az_deg = firing_az[f] + deg_per_us * t_in_block_us + g.azimuth_offset_deg;
          const double az = az_deg * kDegToRad;
          const float r = float(raw * t.distance_m);
          const float xy = r * g.cos_elev;
          LidarPoint p;
          p.range_m = r;
          p.azimuth_deg = wrap360(az_deg);
          // Velodyne frame (Y forward at azimuth 0, azimuth clockwise from above) turned into x forward, y left.
          p.x = float(xy * std::cos(az));
          p.y = float(-xy * std::sin(az));
          p.z = r * g.sin_elev + g.vertical_offset_m;
          p.intensity = float(rec[2]);
          p.ring = g.ring;
          // Dual: even block = last return, odd block = strongest.
          p.return_index = (dual && rb == 0) ? 1 : 0;
          p.stamp_ns = packet_stamp_ns + std::int64_t(std::llround((f * block_us + t_in_block_us) * 1000.0));
          out.push_back(p);
          ++info.points_emitted;
        }
      }
    }
  }
  info.ok = true;
  return info;
}

}  // namespace detail

// ---------------------------------------------------------------------------------------------------------
// Model evidence: the factory byte against the timing.

void ModelEvidenceCollector::add(const std::uint8_t* payload, std::size_t size) {
  PacketInfo info;
  if (!readHeader(payload, size, VelodyneModel::VLP16 /*any: only the header is read*/, info)) return;
  ++count_;
  if (product_bytes_.size() < 4096) product_bytes_.push_back(info.factory_product_byte);
  dual_ = dual_ || info.return_mode == ReturnMode::Dual;
  const int step = info.return_mode == ReturnMode::Dual ? 2 : 1;
  if (step_deg_.size() < 20000) {
    for (int b = 0; b + step < kBlocks; b += step) {
      const double g = azimuthGap(le16(payload + b * kBlockBytes + 2) * 0.01, le16(payload + (b + step) * kBlockBytes + 2) * 0.01);
      if (g > 0 && g < 5.0) step_deg_.push_back(g);
    }
  }
  if (last_toh_) {
    const double d = double(info.top_of_hour_us) - double(*last_toh_);
    if (d > 0 && d < 100000 && period_us_.size() < 20000) period_us_.push_back(d);
  }
  last_toh_ = info.top_of_hour_us;
}

ModelEvidence ModelEvidenceCollector::result() const {
  ModelEvidence e;
  if (count_ == 0) return e;
  // Majority product byte.
  std::array<std::size_t, 256> hist{};
  for (auto b : product_bytes_) ++hist[b];
  const std::uint8_t product = std::uint8_t(std::max_element(hist.begin(), hist.end()) - hist.begin());
  e.factory_model = modelFromFactoryByte(product);
  e.packet_period_us = median(period_us_);
  e.block_azimuth_step_deg = median(step_deg_);
  const ReturnMode mode = dual_ ? ReturnMode::Dual : ReturnMode::Strongest;

  // The packet period is set by the firing timing alone (12 blocks of one model's firing cycle), so it names
  // the model independently of the rotation speed. Fall back to plausibility of the implied rpm.
  const VelodyneModel models[] = {VelodyneModel::VLP16, VelodyneModel::VLP32C, VelodyneModel::HDL32E};
  auto rpmFor = [&](VelodyneModel m) {
    return e.block_azimuth_step_deg / blockPeriodUs(m) * 1e6 / 360.0 * 60.0;
  };
  if (e.packet_period_us > 0) {
    double best = 1e9;
    for (VelodyneModel m : models) {
      const double rel = std::abs(e.packet_period_us / packetPeriodUs(m, mode) - 1.0);
      if (rel < 0.05 && rel < best) {
        best = rel;
        e.timing_model = m;
      }
    }
  } else if (e.block_azimuth_step_deg > 0) {
    for (VelodyneModel m : models) {
      const double rpm = rpmFor(m);
      if (rpm >= 290 && rpm <= 1230) {
        if (e.timing_model == VelodyneModel::Unknown) e.timing_model = m;
        else if (e.timing_model != m) { e.timing_model = VelodyneModel::Unknown; break; }  // ambiguous
      }
    }
  }
  const VelodyneModel used = e.factory_model != VelodyneModel::Unknown ? e.factory_model : e.timing_model;
  if (used != VelodyneModel::Unknown && e.block_azimuth_step_deg > 0) e.rpm = rpmFor(used);

  if (e.factory_model != VelodyneModel::Unknown && e.timing_model != VelodyneModel::Unknown &&
      e.factory_model != e.timing_model) {
    e.contradiction = true;
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "factory byte %s says %s, but the timing says %s: packets every %.1f us with a %.3f deg azimuth "
                  "step per firing block fit %s at %.0f rpm (a %s would send a packet every %.1f us and this step "
                  "would mean %.0f rpm); decoding as %s, force the model to override (e.g. --model %s)",
                  hexByte(product).c_str(), toString(e.factory_model).c_str(), toString(e.timing_model).c_str(),
                  e.packet_period_us, e.block_azimuth_step_deg, toString(e.timing_model).c_str(),
                  rpmFor(e.timing_model), toString(e.factory_model).c_str(),
                  packetPeriodUs(e.factory_model, mode), rpmFor(e.factory_model),
                  toString(e.factory_model).c_str(), toString(e.timing_model).c_str());
    e.message = buf;
  }
  return e;
}

// ---------------------------------------------------------------------------------------------------------
// Rotation assembly.

ScanAssembler::ScanAssembler(std::optional<VelodyneModel> force_model) : decoder_(force_model) {}

PacketInfo ScanAssembler::addPacket(const std::uint8_t* payload, std::size_t size, std::int64_t packet_stamp_ns) {
  scratch_.clear();
  marks_.clear();
  PacketInfo info = detail::decodePacket(decoder_, payload, size, packet_stamp_ns, scratch_, &marks_);
  if (!info.ok) return info;
  sensor_ = toString(info.model);
  for (std::size_t i = 0; i < marks_.size(); ++i) {
    const detail::FiringMark& m = marks_[i];
    // A wrap is the firing azimuth jumping back by more than half a turn (360 -> 0); small backward steps are
    // jitter, not a new rotation.
    if (last_azimuth_ && m.azimuth_deg + 180.f < *last_azimuth_) closeCurrent();
    last_azimuth_ = m.azimuth_deg;
    if (!current_open_) {
      current_open_ = true;
      current_.stamp_ns = m.stamp_ns;
      current_.end_stamp_ns = m.stamp_ns;
    }
    const std::size_t end = i + 1 < marks_.size() ? marks_[i + 1].begin : scratch_.size();
    current_.end_stamp_ns = std::max(current_.end_stamp_ns, m.stamp_ns);
    for (std::size_t k = m.begin; k < end; ++k) {
      current_.points.push_back(scratch_[k]);
      current_.end_stamp_ns = std::max(current_.end_stamp_ns, scratch_[k].stamp_ns);
    }
  }
  return info;
}

void ScanAssembler::closeCurrent() {
  current_.index = next_index_++;
  current_.sensor = sensor_;
  closed_points_ += current_.points.size();
  ++closed_;
  const std::size_t last = current_.points.size();
  ready_.push_back(std::move(current_));
  current_ = LidarScan{};
  // Room for a rotation like the last one: growing the vector point by point copied each sweep several times
  // into fresh pages (a tenth of a run's page faults; docs/tracking-speed.md, session 13).
  current_.points.reserve(last + last / 16);
  current_open_ = false;
}

bool ScanAssembler::takeScan(LidarScan& scan) {
  if (ready_.empty()) return false;
  scan = std::move(ready_.front());
  ready_.pop_front();
  return true;
}

bool ScanAssembler::flush(LidarScan& scan) {
  if (!current_open_) return false;
  scan = std::move(current_);
  scan.index = next_index_;
  scan.sensor = sensor_;
  current_ = LidarScan{};
  current_open_ = false;
  return true;
}

}  // namespace thermomap

namespace thermomap {

namespace {
constexpr std::int64_t kHourNs = 3600LL * 1000000000LL;
std::int64_t floorDiv(std::int64_t a, std::int64_t b) {
  std::int64_t q = a / b;
  if ((a % b != 0) && ((a < 0) != (b < 0))) --q;
  return q;
}
}  // namespace

std::int64_t TopOfHourClock::stamp(std::int64_t capture_ns, std::uint32_t toh_us) {
  const std::int64_t toh_ns = std::int64_t(toh_us) * 1000;
  if (!anchored_) {
    anchored_ = true;
    if (anchor_to_capture_) {
      base_ns_ = capture_ns - toh_ns;
    } else {
      // Of the hours around the capture time, the one putting the sensor time nearest to it.
      const std::int64_t hour0 = floorDiv(capture_ns, kHourNs) * kHourNs;
      base_ns_ = hour0;
      for (int k = -1; k <= 1; ++k) {
        const std::int64_t cand = hour0 + k * kHourNs;
        if (std::llabs(cand + toh_ns - capture_ns) < std::llabs(base_ns_ + toh_ns - capture_ns)) base_ns_ = cand;
      }
    }
    offset_s_ = double(capture_ns - (base_ns_ + toh_ns)) * 1e-9;
    last_ns_ = base_ns_ + toh_ns;
    return last_ns_;
  }
  std::int64_t s = base_ns_ + toh_ns;
  if (s < last_ns_ - kHourNs / 2) {
    // The counter restarted at the top of the hour.
    base_ns_ += kHourNs;
    s += kHourNs;
  } else if (s > last_ns_ + kHourNs / 2) {
    // A late packet stamped just before a rollover already passed.
    return s - kHourNs;
  }
  last_ns_ = std::max(last_ns_, s);
  return s;
}

}  // namespace thermomap
