// libFuzzer target: Velodyne data/position packets through VelodyneDecoder, ScanAssembler and the
// position-packet parser. Input: consecutive 1206-byte data packets (so a raw packet file is a seed as it is);
// the bytes after the last whole packet are tried as a position packet and an NMEA sentence, and when there
// are some, the very last byte picks a forced model (0 = factory byte, 1 VLP-16, 2 VLP-32C, 3 HDL-32E).
// Invariants on every decoded point abort, so the fuzzer reports them like crashes.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "thermomap/io/velodyne.h"

namespace {

void check(bool ok) {
  if (!ok) std::abort();
}

void checkPoint(const thermomap::LidarPoint& p, int lasers) {
  check(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z));
  check(p.range_m > 0 && p.range_m <= 65535 * 0.004f + 1e-3f);
  check(p.azimuth_deg >= 0 && p.azimuth_deg < 360);
  check(p.intensity >= 0 && p.intensity <= 255);
  check(lasers > 0 && p.ring < lasers);
  check(p.return_index <= 1);
  const float r = std::sqrt(p.x * p.x + p.y * p.y + p.z * p.z);
  check(std::abs(r - p.range_m) < 0.02f + 1e-4f * p.range_m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace thermomap;
  if (size == 0) return 0;
  std::optional<VelodyneModel> force;
  const std::size_t tail = size % kVelodyneDataPacketSize;
  switch (tail ? data[size - 1] % 4 : 0) {
    case 1: force = VelodyneModel::VLP16; break;
    case 2: force = VelodyneModel::VLP32C; break;
    case 3: force = VelodyneModel::HDL32E; break;
    default: break;
  }

  VelodyneDecoder decoder(force);
  ScanAssembler assembler(force);
  ModelEvidenceCollector evidence;
  std::vector<LidarPoint> pts;
  std::int64_t stamp = 1'000'000'000LL;
  std::size_t offset = 0;
  std::size_t assembled = 0;
  while (offset + kVelodyneDataPacketSize <= size) {
    const std::uint8_t* pkt = data + offset;
    pts.clear();
    const PacketInfo info = decoder.decode(pkt, kVelodyneDataPacketSize, stamp, pts);
    if (info.ok) {
      check(info.points_emitted == pts.size());
      check(info.points_emitted + info.zero_returns <= 384);
      for (const auto& p : pts) {
        checkPoint(p, laserCount(info.model));
        check(p.stamp_ns >= stamp && p.stamp_ns < stamp + 2'000'000);
      }
    } else {
      check(pts.empty() && !info.error.empty());
    }
    const PacketInfo a = assembler.addPacket(pkt, kVelodyneDataPacketSize, stamp);
    check(a.ok == info.ok);
    if (a.ok) assembled += a.points_emitted;
    evidence.add(pkt, kVelodyneDataPacketSize);
    stamp += 1'327'104;
    offset += kVelodyneDataPacketSize;
  }
  // Any size is fed once too: wrong sizes must be refused, not read past.
  pts.clear();
  check(!decoder.decode(data + offset, size - offset, stamp, pts).ok || size - offset == kVelodyneDataPacketSize);

  LidarScan scan;
  std::size_t taken = 0;
  std::uint64_t last_index = 0;
  bool first = true;
  while (assembler.takeScan(scan)) {
    check(first || scan.index == last_index + 1);
    first = false;
    last_index = scan.index;
    check(scan.end_stamp_ns >= scan.stamp_ns);
    for (const auto& p : scan.points) check(p.stamp_ns >= scan.stamp_ns && p.stamp_ns <= scan.end_stamp_ns);
    taken += scan.points.size();
  }
  if (assembler.flush(scan)) taken += scan.points.size();
  check(taken == assembled);
  const ModelEvidence e = evidence.result();
  check(!e.contradiction || !e.message.empty());

  const std::size_t rest = size - offset;
  const PositionPacket pp = parsePositionPacket(data + offset, rest);
  check(pp.valid || !pp.error.empty());
  if (pp.valid) {
    check(std::abs(pp.latitude_deg) <= 90 && std::abs(pp.longitude_deg) <= 180);
  }
  PositionPacket sentence;
  parseGprmc(std::string(reinterpret_cast<const char*>(data + offset), rest), sentence);
  return 0;
}
