// Velodyne decoding speed: packets per second through the decoder and the scan assembler, and a whole pcap
// through the reader. A VLP-16 sends 754 packets/s, an HDL-32E 1808: live decoding needs far more headroom
// than that because the same core also runs tracking.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <vector>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/velodyne.h"

namespace {

using Bytes = std::vector<std::uint8_t>;

std::vector<Bytes> dataPayloads(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const Bytes f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<Bytes> out;
  for (std::size_t off = 24; off + 16 <= f.size();) {
    const std::uint32_t incl = f[off + 8] | (f[off + 9] << 8) | (f[off + 10] << 16) | (std::uint32_t(f[off + 11]) << 24);
    if (incl == 42 + 1206 && off + 16 + incl <= f.size())
      out.emplace_back(f.begin() + long(off + 16 + 42), f.begin() + long(off + 16 + incl));
    off += 16 + incl;
  }
  return out;
}

const std::string kData = std::string(THERMOMAP_SHARED_DATA) + "/velodyne/";

void BM_DecodeVlp16Packet(benchmark::State& state) {
  const auto packets = dataPayloads(kData + "mrpt_vlp16_gps.pcap");
  if (packets.empty()) state.SkipWithError("no packets in mrpt_vlp16_gps.pcap");
  thermomap::VelodyneDecoder decoder;
  std::vector<thermomap::LidarPoint> pts;
  std::size_t i = 0;
  for (auto _ : state) {
    pts.clear();
    const auto& p = packets[i++ % packets.size()];
    benchmark::DoNotOptimize(decoder.decode(p.data(), p.size(), 0, pts));
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_DecodeVlp16Packet);

void BM_AssembleHdl32ePackets(benchmark::State& state) {
  const auto packets = dataPayloads(kData + "mrpt_hdl32.pcap");
  if (packets.empty()) state.SkipWithError("no packets in mrpt_hdl32.pcap");
  thermomap::ScanAssembler assembler;
  thermomap::LidarScan scan;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = packets[i++ % packets.size()];
    assembler.addPacket(p.data(), p.size(), std::int64_t(i) * 552960);
    while (assembler.takeScan(scan)) benchmark::DoNotOptimize(scan.points.data());
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK(BM_AssembleHdl32ePackets);

void BM_SummarizeMrptVlp16Pcap(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(thermomap::summarizePcap(kData + "mrpt_vlp16_gps.pcap").points);
  state.SetItemsProcessed(std::int64_t(state.iterations()) * 350);
}
BENCHMARK(BM_SummarizeMrptVlp16Pcap)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
