#pragma once
// Sends a recorded lidar.pcap's UDP payloads to a host (127.0.0.1 by default) on the Velodyne ports, with the
// recorded timing: the test rig's live LiDAR and `thermomap-cli serve`'s.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace thermomap {

struct UdpReplayOptions {
  std::string host = "127.0.0.1";
  int data_port = 2368;        // where packets recorded to 2368 go
  int position_port = 8308;    // where packets recorded to 8308 go
  int recorded_data_port = 2368, recorded_position_port = 8308;
  double speed = 1.0;          // 1 = recorded timing; 0 = as fast as possible
  // Session-clock time that maps to the replay's start (the packets before it are skipped); 0: the first packet.
  std::int64_t start_stamp_ns = 0;
  int drop_every = 0;          // > 0: every n-th data packet is not sent (a lossy link, for tests)
  // Added to the sensor's top-of-hour time in every data and position packet (modulo one hour): a looped
  // replay's k-th pass shifts by k times the session's span, so the sensor time keeps increasing.
  std::int64_t sensor_time_shift_us = 0;
};

struct UdpReplayStats {
  std::uint64_t sent = 0, skipped = 0, errors = 0, dropped = 0;
};

class UdpReplayer {
 public:
  // Opens the pcap (throws InputError naming it).
  UdpReplayer(const std::string& pcap_path, const UdpReplayOptions& options);
  ~UdpReplayer();
  // Sends everything on the calling thread, starting now (host_start_ns: the host time that corresponds to
  // start_stamp_ns; 0 = now); returns early when `cancel` becomes true.
  UdpReplayStats run(const std::atomic<bool>& cancel, std::int64_t host_start_ns = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
