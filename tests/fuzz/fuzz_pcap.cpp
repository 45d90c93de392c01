// libFuzzer target: the pcap reader on arbitrary bytes, read from memory (fmemopen + pcap_fopen_offline).
// Every record must land in exactly one counter; InputError is the only exception allowed.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "thermomap/io/pcap_reader.h"

namespace {
void check(bool ok) {
  if (!ok) std::abort();
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace thermomap;
  if (size == 0) return 0;
  // fmemopen needs a writable buffer even for reading.
  std::vector<std::uint8_t> copy(data, data + size);
  for (int pass = 0; pass < 2; ++pass) {
    std::FILE* f = fmemopen(copy.data(), copy.size(), "rb");
    if (!f) return 0;
    PcapReadOptions o;
    if (pass == 1) {
      o.force_model = VelodyneModel::VLP16;
      o.anchor_to_capture_clock = true;
    }
    try {
      PcapLidarReader reader(f, "fuzz-input", o);
      LidarScan scan;
      std::uint64_t points_in_scans = 0;
      while (reader.nextScan(scan)) {
        check(scan.end_stamp_ns >= scan.stamp_ns);
        points_in_scans += scan.points.size();
        for (const auto& p : scan.points) check(p.ring < 32 && p.range_m > 0);
      }
      const PcapStats& s = reader.stats();
      check(s.records == s.data_packets + s.position_packets + s.malformed_packets + s.foreign_packets);
      check(points_in_scans <= s.points);
      check(s.gps_fixes <= s.gps_sentences && s.gps_sentences <= s.position_packets);
      check(reader.warnings().size() <= 64);
      try {
        const PcapSummary sum = summarize(reader);
        check(sum.data_packets > 0 && sum.scans == reader.closedScans());
      } catch (const InputError&) {
        check(reader.stats().data_packets == 0);
      }
    } catch (const InputError&) {
    }
  }
  return 0;
}
