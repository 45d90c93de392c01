#pragma once
// Writes Ethernet/IPv4/UDP pcap files (classic libpcap format, microsecond timestamps) as a Velodyne sensor
// would put them on the wire. Used by the session writer, the simulator and tests.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace thermomap {

class PcapWriter {
 public:
  // Creates/truncates path; throws InputError naming the file on failure.
  explicit PcapWriter(const std::string& path, int snaplen = 65535);
  ~PcapWriter();  // closes (flushes) the file
  PcapWriter(const PcapWriter&) = delete;
  PcapWriter& operator=(const PcapWriter&) = delete;

  // One UDP datagram from 192.168.1.201:src_port to 255.255.255.255:dst_port captured at stamp_ns
  // (UNIX epoch). Throws InputError on write failure.
  void writeUdp(const std::uint8_t* payload, std::size_t n, std::int64_t stamp_ns, int src_port, int dst_port);
  void close();
  // Hands what is buffered to the kernel (a killed process then loses nothing written); throws InputError.
  void flush();
  std::size_t packetsWritten() const { return packets_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  int snaplen_;
  std::size_t packets_ = 0;
  std::uint16_t ip_id_ = 0;
};

}  // namespace thermomap
