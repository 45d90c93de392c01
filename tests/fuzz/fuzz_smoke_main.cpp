// Bounded smoke pass of a libFuzzer target with the ordinary compiler: the target's LLVMFuzzerTestOneInput
// over the real recordings and a few thousand deterministic mutations of them, plus random buffers. The
// target aborts on a broken invariant, so any failure shows as a crashed test. The clang -fsanitize=fuzzer
// build of the same target (when clang is available) explores further.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>


extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

using Bytes = std::vector<std::uint8_t>;
const std::string kVelodyne = std::string(THERMOMAP_SHARED_DATA) + "/velodyne/";

Bytes readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

#if !THERMOMAP_FUZZ_PCAP
// UDP payloads of a classic Ethernet pcap (the real recordings are all of that kind).
std::vector<Bytes> udpPayloads(const Bytes& pcap, std::size_t payload_size) {
  std::vector<Bytes> out;
  std::size_t off = 24;
  while (off + 16 <= pcap.size()) {
    const std::uint32_t incl = pcap[off + 8] | (pcap[off + 9] << 8) | (pcap[off + 10] << 16) | (std::uint32_t(pcap[off + 11]) << 24);
    if (off + 16 + incl > pcap.size()) break;
    if (incl >= 42 + payload_size && (incl - 42) == payload_size)
      out.emplace_back(pcap.begin() + long(off + 16 + 42), pcap.begin() + long(off + 16 + incl));
    off += 16 + incl;
  }
  return out;
}
#endif

Bytes mutate(const Bytes& seed, std::mt19937& rng) {
  Bytes b = seed;
  const int ops = 1 + int(rng() % 6);
  for (int k = 0; k < ops; ++k) {
    const std::size_t n = b.size();
    switch (rng() % 7) {
      case 0:  // bit flips
        if (n) for (int i = 0; i < 8; ++i) b[rng() % n] ^= std::uint8_t(1u << (rng() % 8));
        break;
      case 1: {  // interesting bytes
        static const std::uint8_t v[] = {0x00, 0xFF, 0x7F, 0x80, 0xEE, 0x01, 0x37, 0x39, 0x21, 0x22, 0x28};
        if (n) for (int i = 0; i < 4; ++i) b[rng() % n] = v[rng() % sizeof v];
        break;
      }
      case 2:  // truncate
        if (n) b.resize(rng() % n);
        break;
      case 3: {  // duplicate a chunk
        if (n < 2) break;
        const std::size_t a = rng() % n, len = 1 + rng() % std::min<std::size_t>(n - a, 1500);
        const Bytes chunk(b.begin() + long(a), b.begin() + long(a + len));
        const std::size_t at = rng() % n;
        b.insert(b.begin() + long(at), chunk.begin(), chunk.end());
        break;
      }
      case 4: {  // random 32-bit field (lengths, timestamps)
        if (n < 4) break;
        const std::size_t at = rng() % (n - 3);
        const std::uint32_t v = rng();
        for (int i = 0; i < 4; ++i) b[at + i] = std::uint8_t(v >> (8 * i));
        break;
      }
      case 5: {  // erase
        if (n < 2) break;
        const std::size_t a = rng() % n, len = 1 + rng() % std::min<std::size_t>(n - a, 64);
        b.erase(b.begin() + long(a), b.begin() + long(a + len));
        break;
      }
      default:  // insert random bytes
        for (int i = 0, m = 1 + int(rng() % 16); i < m; ++i) b.insert(b.begin() + long(n ? rng() % n : 0), std::uint8_t(rng()));
        break;
    }
  }
  return b;
}

std::vector<Bytes> seeds() {
  std::vector<Bytes> s;
  const Bytes vlp16 = readFile(kVelodyne + "mrpt_vlp16_gps.pcap");
  const Bytes hdl32 = readFile(kVelodyne + "mrpt_hdl32.pcap");
  const Bytes rust = readFile(kVelodyne + "rustlidar_vlp16_mislabelled.pcap");
  const Bytes einride = readFile(kVelodyne + "einride_vlp16_packet.bin");
  EXPECT_GT(vlp16.size(), 0u) << "missing " << kVelodyne << "mrpt_vlp16_gps.pcap";
  EXPECT_GT(hdl32.size(), 0u);
  EXPECT_GT(rust.size(), 0u);
  EXPECT_EQ(einride.size(), 1206u);
#if THERMOMAP_FUZZ_PCAP
  // Whole files once; the mutation seeds are cut to 40 kB so a mutated input reads in well under a millisecond.
  for (const Bytes* f : {&vlp16, &hdl32, &rust}) {
    s.push_back(*f);
    s.emplace_back(f->begin(), f->begin() + long(std::min<std::size_t>(f->size(), 40000)));
  }
#else
  for (const Bytes* f : {&vlp16, &hdl32, &rust}) {
    const auto data = udpPayloads(*f, 1206);
    const auto pos = udpPayloads(*f, 512);
    EXPECT_FALSE(data.empty());
    Bytes packets;
    for (std::size_t i = 0; i < data.size() && i < 40; ++i) packets.insert(packets.end(), data[i].begin(), data[i].end());
    s.push_back(packets);
    for (std::uint8_t option = 0; option < 4; ++option) {
      // Trailing bytes: a position packet (when the file has some) and the forced-model byte last.
      Bytes in = packets;
      if (!pos.empty()) in.insert(in.end(), pos[0].begin(), pos[0].end());
      in.push_back(option);
      s.push_back(in);
    }
  }
  s.push_back(einride);
#endif
  return s;
}

}  // namespace

TEST(FuzzSmoke, SeedsMutationsAndNoise) {
  const std::vector<Bytes> corpus = seeds();
  ASSERT_FALSE(corpus.empty());
  for (const auto& s : corpus) ASSERT_EQ(LLVMFuzzerTestOneInput(s.data(), s.size()), 0);

  std::mt19937 rng(20260101);
  std::size_t runs = 0;
  for (int i = 0; i < THERMOMAP_FUZZ_SMOKE_RUNS; ++i) {
    const Bytes& seed = corpus[std::size_t(i) % corpus.size()];
    const Bytes m = seed.size() > 100000 ? Bytes(seed.begin(), seed.begin() + 40000) : seed;
    const Bytes in = mutate(m, rng);
    ASSERT_EQ(LLVMFuzzerTestOneInput(in.data(), in.size()), 0);
    ++runs;
  }
  for (int i = 0; i < 300; ++i) {
    Bytes noise(rng() % 4096);
    for (auto& b : noise) b = std::uint8_t(rng());
    if (i % 3 == 0 && noise.size() >= 24) {  // a valid pcap header over noise gets past the format check
      const std::uint8_t hdr[24] = {0xD4, 0xC3, 0xB2, 0xA1, 2, 0, 4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0xFF, 0xFF, 0, 0, 1, 0, 0, 0};
      std::copy(std::begin(hdr), std::end(hdr), noise.begin());
    }
    ASSERT_EQ(LLVMFuzzerTestOneInput(noise.data(), noise.size()), 0);
    ++runs;
  }
  EXPECT_EQ(runs, std::size_t(THERMOMAP_FUZZ_SMOKE_RUNS) + 300u);
}
