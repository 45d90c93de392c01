#pragma once
// Offline Velodyne pcap reader on libpcap: Ethernet, Linux cooked (SLL, SLL2), raw IPv4 and BSD loopback
// link types; IPv4/UDP; data and position packets told apart by destination port. Point times come from the
// packets' top-of-hour microseconds anchored to the capture time (the hour is taken from the pcap time,
// with rollover handled). Malformed packets are counted and reported with their index and file offset,
// never fatal.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/types.h"
#include "thermomap/io/velodyne.h"

namespace thermomap {

struct PcapReadOptions {
  int data_port = kVelodyneDataPort;          // 2368
  int position_port = kVelodynePositionPort;  // 8308
  std::optional<VelodyneModel> force_model;   // decode as this model whatever the factory byte says
  // false: stamp = the hour of the capture time (nearest to it) + the packet's top-of-hour microseconds, the
  // sensor's (GPS-disciplined) clock. true: stamp = capture time of the first packet + sensor time elapsed
  // since, for sensors without GPS whose top-of-hour counter runs free.
  bool anchor_to_capture_clock = false;
  // Called with every well-formed UDP payload on the data or position port, before it is decoded, with its
  // capture time; e.g. to copy a capture's LiDAR packets into a session (thermomap-cli convert).
  std::function<void(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, int dst_port)> on_udp;
};

// Per-file counters, updated as the reader advances.
struct PcapStats {
  std::uint64_t records = 0;           // pcap records read
  std::uint64_t data_packets = 0;      // well-formed data packets on data_port
  std::uint64_t position_packets = 0;  // packets on position_port
  std::uint64_t malformed_packets = 0; // truncated, bad headers, wrong payload size or bad block flags
  std::uint64_t foreign_packets = 0;   // non-IPv4/UDP or other ports
  std::uint64_t points = 0;            // non-zero returns decoded so far
  std::uint64_t zero_returns = 0;
  std::uint64_t gps_fixes = 0;         // position packets with a parsed $GPRMC sentence and status 'A'
  std::uint64_t gps_sentences = 0;     // position packets with a parsed $GPRMC sentence
  std::int64_t first_stamp_ns = 0;     // first / last data packet stamp (0 if none)
  std::int64_t last_stamp_ns = 0;
};

// A GPS record read from a position packet, with the capture time of the packet.
struct GpsRecord {
  std::int64_t stamp_ns = 0;
  PositionPacket packet;
};

struct PcapSummary;

class PcapLidarReader {
 public:
  // Throws InputError naming the file when it cannot be opened or is not a pcap.
  explicit PcapLidarReader(const std::string& path, const PcapReadOptions& options = {});
  // Reads an already open stream (e.g. fmemopen for fuzzing); takes ownership and closes it. `name` is used
  // in messages.
  PcapLidarReader(std::FILE* file, const std::string& name, const PcapReadOptions& options = {});
  ~PcapLidarReader();
  PcapLidarReader(const PcapLidarReader&) = delete;
  PcapLidarReader& operator=(const PcapLidarReader&) = delete;

  // Next rotation closed by an azimuth wrap (the first may be partial). false at end of file; the trailing
  // piece after the last wrap is not returned.
  bool nextScan(LidarScan& scan);

  const PcapStats& stats() const;
  const std::string& path() const;
  // Model and return mode of the last decoded data packet (Unknown / Strongest before any).
  VelodyneModel model() const;
  ReturnMode returnMode() const;
  // Position packets read so far.
  const std::vector<GpsRecord>& gpsRecords() const;
  // Malformed packets and other oddities so far, e.g. "packet 12 (offset 15234): ...". Capped in length;
  // stats().malformed_packets has the full count.
  const std::vector<std::string>& warnings() const;
  // Factory byte vs. timing evidence over the data packets read so far.
  ModelEvidence modelEvidence() const;
  // Link type name ("EN10MB", "LINUX_SLL", ...).
  std::string linkType() const;
  // Reads every remaining packet (decoding and counting them) without returning scans; afterwards
  // closedScans() is the file's number of rotations closed by an azimuth wrap.
  void readToEnd();
  std::uint64_t closedScans() const;

 private:
  friend PcapSummary summarize(PcapLidarReader& reader);
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct PcapSummary {
  std::string path;
  std::string sensor;        // "VLP-16", ... ("unknown" if no data packet)
  std::string return_mode;   // "strongest", "last", "dual"
  std::string link_type;
  std::uint64_t data_packets = 0;
  std::uint64_t position_packets = 0;
  std::uint64_t malformed_packets = 0;
  std::uint64_t foreign_packets = 0;
  std::uint64_t scans = 0;   // rotations closed by an azimuth wrap
  std::uint64_t points = 0;  // non-zero returns in the whole file
  double duration_s = 0;     // last - first data packet stamp
  std::uint64_t gps_fixes = 0;
  std::int64_t first_stamp_ns = 0;
  std::int64_t last_stamp_ns = 0;
  double rpm = 0;
  double sensor_clock_offset_s = 0;  // first data packet: capture time - sensor time
  ModelEvidence evidence;
  std::optional<PositionPacket> first_gps;  // first parsed $GPRMC
  std::vector<std::string> warnings;
};

// Reads the whole file. Throws InputError for unreadable, non-pcap or empty files (naming the file).
PcapSummary summarizePcap(const std::string& path, const PcapReadOptions& options = {});
// The same from an open reader (reads what is left of it); throws InputError if it held no data packet.
PcapSummary summarize(PcapLidarReader& reader);

}  // namespace thermomap
