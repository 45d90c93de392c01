#pragma once
// Live Velodyne input: a UDP socket (bind address, data and position ports) or a libpcap live capture on a
// named interface (BPF filter on the two ports). Both feed a LidarStream (the pcap file reader's decoder and
// scan assembler) on their own receive thread, hand every raw packet to the recorder callback, and report
// silence (no packet for `lost_after_s`) and its end as events.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/sensors/lidar_stream.h"

namespace thermomap {

struct LiveLidarOptions {
  enum class Kind { Udp, PcapLive };
  Kind kind = Kind::Udp;
  std::string bind_address = "0.0.0.0";  // Udp
  std::string interface_name;            // PcapLive, e.g. "eth0" or "lo"
  std::string bpf_filter;                // PcapLive; empty: "udp and (dst port D or dst port P)"
  LidarStreamOptions stream;
  double lost_after_s = 1.0;
  int receive_buffer_bytes = 8 << 20;    // SO_RCVBUF / pcap buffer
};

// "udp", "udp:PORT", "udp:ADDR:PORT", "pcap:IFACE", "pcap:IFACE:PORT"; throws InputError naming the text and the forms expected.
LiveLidarOptions parseLidarSpec(const std::string& spec);

struct CaptureInterface {
  std::string name, description;
  std::vector<std::string> addresses;  // IPv4
  bool loopback = false, up = false;
};
std::vector<CaptureInterface> listCaptureInterfaces();  // pcap_findalldevs

class LiveLidarSource {
 public:
  using PacketCallback = std::function<void(const std::uint8_t* payload, std::size_t size, std::int64_t stamp_ns, int dst_port)>;
  using ScanCallback = std::function<void(const LidarScanPtr& scan)>;
  using EventCallback = std::function<void(const std::string& event, bool receiving)>;

  // Binds the socket / opens the capture; throws InputError naming the address or interface and what was
  // expected (port in use, no such interface, no permission to capture).
  explicit LiveLidarSource(const LiveLidarOptions& options);
  ~LiveLidarSource();  // stop()
  LiveLidarSource(const LiveLidarSource&) = delete;
  LiveLidarSource& operator=(const LiveLidarSource&) = delete;

  // Callbacks run on the receive thread.
  void start(PacketCallback on_packet, ScanCallback on_scan, EventCallback on_event = {});
  void stop();
  LidarStreamStats stats() const;
  std::string description() const;  // "UDP 127.0.0.1:2368/8308" or "pcap on lo (udp and ...)"
  int dataPort() const;              // the bound port (useful with port 0)
  int positionPort() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
