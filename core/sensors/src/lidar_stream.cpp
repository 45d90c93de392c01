#include "thermomap/sensors/lidar_stream.h"

#include <cmath>

namespace thermomap {

LidarStream::LidarStream(const LidarStreamOptions& options)
    : options_(options), assembler_(options.force_model), clock_(options.anchor_to_capture_clock) {}

bool LidarStream::addPacket(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, int dst_port) {
  if (dst_port == options_.position_port) {
    if (size == kVelodynePositionPacketSize) ++stats_.position_packets;
    else {
      ++stats_.malformed_packets;
      stats_.last_error = "position packet of " + std::to_string(size) + " bytes, expected 512";
    }
    return false;
  }
  if (dst_port != options_.data_port) {
    ++stats_.foreign_packets;
    return false;
  }
  const PacketInfo header = assembler_.decoder().inspect(payload, size);
  if (!header.ok) {
    ++stats_.malformed_packets;
    stats_.last_error = "data packet: " + header.error;
    return false;
  }
  std::int64_t stamp = capture_ns;
  if (header.top_of_hour_us < 3600u * 1000000u) stamp = clock_.stamp(capture_ns, header.top_of_hour_us);
  const PacketInfo info = assembler_.addPacket(payload, size, stamp);
  if (!info.ok) {
    ++stats_.malformed_packets;
    stats_.last_error = "data packet: " + info.error;
    return false;
  }
  // Loss: the top-of-hour step against the packet period; the azimuth advance tells a lost packet from a
  // sensor that paused.
  const double period_us = packetPeriodUs(info.model, info.return_mode);
  if (last_toh_ && period_us > 0) {
    const std::int64_t d = (std::int64_t(info.top_of_hour_us) - std::int64_t(*last_toh_) + 3600000000LL) % 3600000000LL;
    const double steps = double(d) / period_us;
    if (steps > 1.5 && steps < 1e6) stats_.lost_packets += std::uint64_t(std::llround(steps)) - 1;
    if (last_az_ && d > 0) {
      double daz = info.first_azimuth_deg - *last_az_;
      if (daz < 0) daz += 360;
      rpm_acc_deg_ += daz;
      rpm_acc_us_ += double(d);
      if (rpm_acc_us_ >= 200000) {  // every 0.2 s of sensor time
        stats_.rpm = (rpm_acc_deg_ / 360.0) / (rpm_acc_us_ * 1e-6) * 60.0;
        rpm_acc_deg_ = rpm_acc_us_ = 0;
      }
    }
  }
  last_toh_ = info.top_of_hour_us;
  last_az_ = info.first_azimuth_deg;
  ++stats_.data_packets;
  stats_.last_packet_ns = capture_ns;
  stats_.sensor = toString(info.model);
  stats_.scans = assembler_.closedScans();
  return true;
}

}  // namespace thermomap
