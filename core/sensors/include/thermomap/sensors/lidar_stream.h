#pragma once
// Live Velodyne packets -> rotations, with the same VelodyneDecoder, TopOfHourClock and ScanAssembler the pcap
// file reader uses (core/io velodyne.h), plus the live counters: packets received, lost (gaps in the
// top-of-hour sequence, confirmed by the azimuth advance), malformed, and the rotation rate.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/types.h"
#include "thermomap/io/velodyne.h"

namespace thermomap {

struct LidarStreamOptions {
  int data_port = kVelodyneDataPort;          // 2368
  int position_port = kVelodynePositionPort;  // 8308
  std::optional<VelodyneModel> force_model;
  // true (default for live input): stamp = receive time of the first packet + sensor time elapsed since, so a
  // sensor without GPS (or a replayed recording) lines up with the camera's host stamps. false: the sensor's
  // GPS-disciplined top-of-hour clock in the hour of the receive time (as the pcap reader's default).
  bool anchor_to_capture_clock = true;
};

struct LidarStreamStats {
  std::uint64_t data_packets = 0;      // well-formed data packets
  std::uint64_t position_packets = 0;
  std::uint64_t lost_packets = 0;      // missing from the top-of-hour sequence
  std::uint64_t malformed_packets = 0; // wrong size, bad block flags, unknown product
  std::uint64_t foreign_packets = 0;   // other ports
  std::uint64_t scans = 0;             // rotations closed
  double rpm = 0;                      // rotation rate over the recent packets
  std::int64_t last_packet_ns = 0;     // receive time of the last data packet
  std::string sensor;                  // "VLP-16", ...
  std::string last_error;              // the last malformed packet's reason
};

class LidarStream {
 public:
  explicit LidarStream(const LidarStreamOptions& options = {});
  // One UDP payload received at capture_ns on dst_port. Returns true when it was a well-formed data packet.
  bool addPacket(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, int dst_port);
  bool takeScan(LidarScan& scan) { return assembler_.takeScan(scan); }
  const LidarStreamStats& stats() const { return stats_; }
  const LidarStreamOptions& options() const { return options_; }

 private:
  LidarStreamOptions options_;
  ScanAssembler assembler_;
  TopOfHourClock clock_;
  LidarStreamStats stats_;
  std::optional<std::uint32_t> last_toh_;
  std::optional<float> last_az_;
  double rpm_acc_deg_ = 0, rpm_acc_us_ = 0;
};

}  // namespace thermomap
