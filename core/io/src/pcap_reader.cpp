// Offline Velodyne pcap reading on libpcap. Link layer and IPv4/UDP are parsed by hand so that damaged
// headers (a wrong IPv4 total length, short captures) are tolerated or counted instead of failing.
#include "thermomap/io/pcap_reader.h"

#include <pcap/pcap.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>

#include "velodyne_internal.h"

namespace thermomap {

namespace {

constexpr std::int64_t kNsPerS = 1000000000LL;
constexpr std::int64_t kHourNs = 3600LL * kNsPerS;  // for messages
constexpr std::size_t kMaxStoredWarnings = 40;
constexpr std::size_t kMaxGpsRecords = 200000;

inline std::uint16_t be16(const std::uint8_t* p) { return std::uint16_t((p[0] << 8) | p[1]); }
inline std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) | (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

const char* linkTypeName(int dlt) {
  const char* n = pcap_datalink_val_to_name(dlt);
  return n ? n : "unknown";
}

bool supportedLinkType(int dlt) {
  switch (dlt) {
    case DLT_EN10MB:
    case DLT_LINUX_SLL:
#ifdef DLT_LINUX_SLL2
    case DLT_LINUX_SLL2:
#endif
    case DLT_RAW:
#ifdef DLT_IPV4
    case DLT_IPV4:
#endif
    case DLT_NULL:
    case DLT_LOOP:
      return true;
    default:
      return dlt == 101;  // LINKTYPE_RAW as stored on some systems
  }
}

}  // namespace

struct PcapLidarReader::Impl {
  std::string path;
  PcapReadOptions options;
  pcap_t* pcap = nullptr;
  int dlt = 0;
  bool eof = false;
  PcapStats stats;
  ScanAssembler assembler;
  TopOfHourClock clock;
  ModelEvidenceCollector evidence;
  std::vector<GpsRecord> gps;
  std::vector<std::string> warnings;
  std::size_t suppressed_warnings = 0;
  std::uint64_t bad_ip_length = 0;
  std::uint64_t first_bad_ip_length_packet = 0;
  std::uint64_t fragments = 0;
  std::map<int, std::uint64_t> foreign_ports;
  VelodyneModel model = VelodyneModel::Unknown;
  ReturnMode return_mode = ReturnMode::Strongest;
  bool have_data = false;
  bool clock_warned = false;
  using Bytes = std::vector<std::uint8_t>;
  struct PendingPacket {
    Bytes bytes;
    std::int64_t capture_ns = 0;
    long offset = 0;
    std::uint64_t record = 0;
    std::string error;
  };
  static constexpr std::size_t kMaxPending = 64;
  static constexpr std::size_t kPacketsToInfer = 8;
  std::vector<PendingPacket> pending;
  std::optional<VelodyneModel> inferred_model;
  bool gave_up_inferring = false;

  Impl(const std::string& p, const PcapReadOptions& o)
      : path(p), options(o), assembler(o.force_model), clock(o.anchor_to_capture_clock) {}
  ~Impl() {
    if (pcap) pcap_close(pcap);
  }

  void open(std::FILE* file) {
    char err[PCAP_ERRBUF_SIZE] = {0};
    if (file) {
      pcap = pcap_fopen_offline_with_tstamp_precision(file, PCAP_TSTAMP_PRECISION_NANO, err);
      if (!pcap) std::fclose(file);
    } else {
      struct stat st {};
      if (::stat(path.c_str(), &st) != 0)
        throw InputError(path + ": cannot open: " + std::strerror(errno));
      if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a pcap file");
      if (st.st_size == 0) throw InputError(path + ": empty file (0 bytes), expected a pcap capture");
      pcap = pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
    }
    if (!pcap) throw InputError(path + ": not a readable pcap/pcapng capture: " + err);
    dlt = pcap_datalink(pcap);
    if (!supportedLinkType(dlt)) {
      throw InputError(path + ": link type " + std::to_string(dlt) + " (" + linkTypeName(dlt) +
                       ") not supported; expected Ethernet, Linux cooked (SLL/SLL2), raw IPv4 or loopback");
    }
  }

  void warn(const std::string& w) {
    if (warnings.size() < kMaxStoredWarnings) warnings.push_back(w);
    else ++suppressed_warnings;
  }

  std::string where(long offset, std::uint64_t record = 0) const {
    std::string s = "packet " + std::to_string(record ? record : stats.records);
    if (offset >= 0) s += " (file offset " + std::to_string(offset) + ")";
    return s;
  }

  void malformed(long offset, const std::string& why, std::uint64_t record = 0) {
    ++stats.malformed_packets;
    warn(where(offset, record) + ": " + why);
  }

  // Finds the IPv4 header inside a link-layer frame; nullptr for anything that is not IPv4.
  const std::uint8_t* ipv4(const std::uint8_t* d, std::size_t n, std::size_t& rest) const {
    std::size_t off = 0;
    std::uint16_t proto = 0;
    switch (dlt) {
      case DLT_EN10MB: {
        if (n < 14) return nullptr;
        off = 12;
        proto = be16(d + off);
        off += 2;
        // 802.1Q / 802.1ad VLAN tags.
        while ((proto == 0x8100 || proto == 0x88A8 || proto == 0x9100) && off + 4 <= n) {
          proto = be16(d + off + 2);
          off += 4;
        }
        break;
      }
      case DLT_LINUX_SLL:
        if (n < 16) return nullptr;
        proto = be16(d + 14);
        off = 16;
        break;
#ifdef DLT_LINUX_SLL2
      case DLT_LINUX_SLL2:
        if (n < 20) return nullptr;
        proto = be16(d);
        off = 20;
        break;
#endif
      case DLT_NULL:
      case DLT_LOOP: {
        if (n < 4) return nullptr;
        // Address family, host order for NULL, network order for LOOP: AF_INET is 2 everywhere.
        const std::uint32_t le = le32(d), be = (std::uint32_t(d[0]) << 24) | (d[1] << 16) | (d[2] << 8) | d[3];
        if (le != 2 && be != 2) return nullptr;
        proto = 0x0800;
        off = 4;
        break;
      }
      default:  // raw IP
        proto = (n > 0 && (d[0] >> 4) == 4) ? 0x0800 : 0;
        off = 0;
        break;
    }
    if (proto != 0x0800 || off >= n) return nullptr;
    rest = n - off;
    return d + off;
  }

  // One pcap record; false at the end of the file.
  bool readPacket() {
    if (eof || !pcap) return false;
    std::FILE* f = pcap_file(pcap);
    const long offset = f ? std::ftell(f) : -1;
    struct pcap_pkthdr* hdr = nullptr;
    const u_char* data = nullptr;
    const int rc = pcap_next_ex(pcap, &hdr, &data);
    if (rc == PCAP_ERROR_BREAK || rc == 0) {
      eof = true;
      dropPending();
      return false;
    }
    if (rc < 0) {
      ++stats.records;
      malformed(offset, std::string("unreadable record, file truncated or damaged: ") + pcap_geterr(pcap) +
                            "; reading stopped here");
      eof = true;
      dropPending();
      return false;
    }
    ++stats.records;
    const std::int64_t capture_ns = std::int64_t(hdr->ts.tv_sec) * kNsPerS + std::int64_t(hdr->ts.tv_usec);
    handleFrame(data, hdr->caplen, hdr->len, capture_ns, offset);
    return true;
  }

  void handleFrame(const std::uint8_t* d, std::size_t caplen, std::size_t wirelen, std::int64_t capture_ns,
                   long offset) {
    std::size_t n = 0;
    const std::uint8_t* ip = ipv4(d, caplen, n);
    if (!ip) {
      ++stats.foreign_packets;
      return;
    }
    if (n < 20 || (ip[0] >> 4) != 4 || (ip[0] & 0x0F) < 5) {
      ++stats.foreign_packets;
      return;
    }
    const std::size_t ihl = std::size_t(ip[0] & 0x0F) * 4;
    if (ip[9] != 17) {  // not UDP
      ++stats.foreign_packets;
      return;
    }
    if (n < ihl + 8) {
      ++stats.foreign_packets;
      return;
    }
    const std::uint8_t* udp = ip + ihl;
    const int src_port = be16(udp), dst_port = be16(udp + 2);
    const bool is_data = dst_port == options.data_port;
    const bool is_position = dst_port == options.position_port;
    if (!is_data && !is_position) {
      ++stats.foreign_packets;
      ++foreign_ports[dst_port];
      (void)src_port;
      return;
    }
    const std::uint16_t frag = be16(ip + 6);
    if ((frag & 0x3FFF) != 0) {
      ++fragments;
      malformed(offset, "IPv4 fragment (offset " + std::to_string((frag & 0x1FFF) * 8) +
                            "), fragmented Velodyne packets are not reassembled");
      return;
    }
    // The UDP length names the payload; the IPv4 total length is only checked (some recorders write it wrong).
    const std::size_t udp_len = be16(udp + 4);
    const std::size_t ip_total = be16(ip + 2);
    const std::size_t captured_payload = n - ihl - 8;
    std::size_t payload_len = udp_len >= 8 ? udp_len - 8 : captured_payload;
    if (ip_total != ihl + 8 + payload_len) {
      if (bad_ip_length++ == 0) first_bad_ip_length_packet = stats.records;
    }
    if (payload_len > captured_payload) {
      std::string why = "UDP payload on port " + std::to_string(dst_port) + " declares " + std::to_string(payload_len) +
                        " bytes but only " + std::to_string(captured_payload) + " were captured";
      if (wirelen > caplen) why += " (capture snap length cut the packet)";
      malformed(offset, why);
      return;
    }
    const std::uint8_t* payload = udp + 8;
    if (options.on_udp) options.on_udp(payload, payload_len, capture_ns, dst_port);
    if (is_data) {
      handleData(payload, payload_len, capture_ns, offset);
    } else {
      handlePosition(payload, payload_len, capture_ns, offset);
    }
  }

  void handleData(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, long offset) {
    const PacketInfo header = assembler.decoder().inspect(payload, size);
    if (!header.ok) {
      // A product byte naming no model (e.g. firmware that leaves the factory bytes 0): hold the packets back
      // until their timing names the model, then decode them as that.
      if (!options.force_model && !inferred_model && !have_data && !gave_up_inferring &&
          VelodyneDecoder(VelodyneModel::VLP16).inspect(payload, size).ok) {
        pending.push_back({Bytes(payload, payload + size), capture_ns, offset, stats.records, header.error});
        evidence.add(payload, size);
        const ModelEvidence e = evidence.result();
        if (evidence.packets() >= kPacketsToInfer && e.timing_model != VelodyneModel::Unknown) {
          adopt(e.timing_model);
        } else if (pending.size() >= kMaxPending) {
          gave_up_inferring = true;
          dropPending();
        }
        return;
      }
      malformed(offset, "data packet: " + header.error);
      return;
    }
    decodeData(payload, size, capture_ns, offset, stats.records, true);
  }

  void decodeData(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, long offset,
                  std::uint64_t record, bool add_evidence) {
    const PacketInfo header = assembler.decoder().inspect(payload, size);
    if (!header.ok) {
      malformed(offset, "data packet: " + header.error, record);
      return;
    }
    const std::int64_t stamp = sensorStamp(capture_ns, header.top_of_hour_us, offset);
    const PacketInfo info = assembler.addPacket(payload, size, stamp);
    if (!info.ok) {
      malformed(offset, "data packet: " + info.error, record);
      return;
    }
    if (add_evidence) evidence.add(payload, size);
    ++stats.data_packets;
    stats.points += info.points_emitted;
    stats.zero_returns += info.zero_returns;
    if (!have_data) stats.first_stamp_ns = stamp;
    stats.first_stamp_ns = std::min(stats.first_stamp_ns, stamp);
    stats.last_stamp_ns = std::max(have_data ? stats.last_stamp_ns : stamp, stamp);
    have_data = true;
    model = info.model;
    return_mode = info.return_mode;
  }

  void adopt(VelodyneModel m) {
    inferred_model = m;
    assembler = ScanAssembler(m);
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", unsigned(pending.front().bytes[1205]));
    warn(std::string("factory byte ") + byte + " names no model; the packet timing fits " + toString(m) +
         ", decoding as " + toString(m) + " (force the model to override)");
    std::vector<PendingPacket> held;
    held.swap(pending);
    for (const auto& p : held) decodeData(p.bytes.data(), p.bytes.size(), p.capture_ns, p.offset, p.record, false);
  }

  // End of file with packets still held back: their timing never named a model.
  void dropPending() {
    for (const auto& p : pending) malformed(p.offset, "data packet: " + p.error, p.record);
    pending.clear();
  }

  std::int64_t sensorStamp(std::int64_t capture_ns, std::uint32_t toh_us, long offset) {
    if (toh_us >= 3600u * 1000000u) {
      warn(where(offset) + ": top-of-hour time " + std::to_string(toh_us) +
           " us is past one hour; the capture time is used instead");
      return capture_ns;
    }
    const bool first = !clock.anchored();
    const std::int64_t s = clock.stamp(capture_ns, toh_us);
    if (first && !clock_warned && std::abs(clock.offsetSeconds()) > 1.0) {
      clock_warned = true;
      warn("the sensor clock differs from the capture clock by " + fmt("%.3f", clock.offsetSeconds()) +
           " s (top of hour " + fmt("%.6f", toh_us * 1e-6) + " s, capture " +
           fmt("%.6f", double(((capture_ns % kHourNs) + kHourNs) % kHourNs) * 1e-9) +
           " s past the hour); point times follow the sensor clock" +
           (options.anchor_to_capture_clock ? "" : " (anchor to the capture clock if the sensor has no GPS)"));
    }
    return s;
  }

  void handlePosition(const std::uint8_t* payload, std::size_t size, std::int64_t capture_ns, long offset) {
    if (size != kVelodynePositionPacketSize) {
      malformed(offset, "position packet payload is " + std::to_string(size) + " bytes, expected 512");
      return;
    }
    ++stats.position_packets;
    GpsRecord rec;
    rec.packet = parsePositionPacket(payload, size);
    if (!rec.packet.valid) {
      // No GPS receiver (empty sentence) is normal; a damaged sentence is worth a note.
      if (!rec.packet.nmea.empty()) warn(where(offset) + ": position packet: " + rec.packet.error);
      return;
    }
    ++stats.gps_sentences;
    if (rec.packet.fix_valid) ++stats.gps_fixes;
    rec.stamp_ns = rec.packet.top_of_hour_us < 3600u * 1000000u ? clock.stamp(capture_ns, rec.packet.top_of_hour_us)
                                                                 : capture_ns;
    if (gps.size() < kMaxGpsRecords) gps.push_back(std::move(rec));
  }
};

PcapLidarReader::PcapLidarReader(const std::string& path, const PcapReadOptions& options)
    : impl_(std::make_unique<Impl>(path, options)) {
  impl_->open(nullptr);
}

PcapLidarReader::PcapLidarReader(std::FILE* file, const std::string& name, const PcapReadOptions& options)
    : impl_(std::make_unique<Impl>(name, options)) {
  if (!file) throw InputError(name + ": no stream to read");
  impl_->open(file);
}

PcapLidarReader::~PcapLidarReader() = default;

bool PcapLidarReader::nextScan(LidarScan& scan) {
  while (!impl_->assembler.hasScan()) {
    if (!impl_->readPacket()) break;
  }
  return impl_->assembler.takeScan(scan);
}

void PcapLidarReader::readToEnd() {
  LidarScan drop;
  while (impl_->readPacket()) {
    while (impl_->assembler.takeScan(drop)) {
    }
  }
  while (impl_->assembler.takeScan(drop)) {
  }
}

std::uint64_t PcapLidarReader::closedScans() const { return impl_->assembler.closedScans(); }
const PcapStats& PcapLidarReader::stats() const { return impl_->stats; }
const std::string& PcapLidarReader::path() const { return impl_->path; }
VelodyneModel PcapLidarReader::model() const { return impl_->model; }
ReturnMode PcapLidarReader::returnMode() const { return impl_->return_mode; }
const std::vector<GpsRecord>& PcapLidarReader::gpsRecords() const { return impl_->gps; }
const std::vector<std::string>& PcapLidarReader::warnings() const { return impl_->warnings; }
ModelEvidence PcapLidarReader::modelEvidence() const { return impl_->evidence.result(); }
std::string PcapLidarReader::linkType() const { return linkTypeName(impl_->dlt); }

PcapSummary summarize(PcapLidarReader& reader) {
  reader.readToEnd();
  PcapLidarReader::Impl& im = *reader.impl_;
  const PcapStats& st = im.stats;
  if (st.data_packets == 0) {
    std::string why = im.path + ": no Velodyne data packets (1206-byte UDP payloads to port " +
                      std::to_string(im.options.data_port) + ") among " + std::to_string(st.records) + " records";
    if (st.malformed_packets) why += "; " + std::to_string(st.malformed_packets) + " malformed";
    if (st.foreign_packets) {
      why += "; " + std::to_string(st.foreign_packets) + " foreign packets";
      if (!im.foreign_ports.empty()) {
        std::vector<std::pair<std::uint64_t, int>> ports;
        for (const auto& [port, count] : im.foreign_ports) ports.emplace_back(count, port);
        std::sort(ports.rbegin(), ports.rend());
        why += " (UDP ports";
        for (std::size_t i = 0; i < ports.size() && i < 5; ++i)
          why += " " + std::to_string(ports[i].second) + " x" + std::to_string(ports[i].first);
        why += ")";
      }
    }
    if (!im.warnings.empty()) why += "; first problem: " + im.warnings.front();
    throw InputError(why);
  }
  PcapSummary s;
  s.path = im.path;
  s.sensor = toString(im.model);
  s.return_mode = toString(im.return_mode);
  s.link_type = linkTypeName(im.dlt);
  s.data_packets = st.data_packets;
  s.position_packets = st.position_packets;
  s.malformed_packets = st.malformed_packets;
  s.foreign_packets = st.foreign_packets;
  s.scans = reader.closedScans();
  s.points = st.points;
  s.first_stamp_ns = st.first_stamp_ns;
  s.last_stamp_ns = st.last_stamp_ns;
  s.duration_s = double(st.last_stamp_ns - st.first_stamp_ns) * 1e-9;
  s.gps_fixes = st.gps_fixes;
  s.sensor_clock_offset_s = im.clock.offsetSeconds();
  s.evidence = im.evidence.result();
  s.rpm = s.evidence.rpm;
  if (im.options.force_model && *im.options.force_model != VelodyneModel::Unknown) {
    const VelodyneModel forced = *im.options.force_model;
    if (forced != s.evidence.factory_model && s.evidence.factory_model != VelodyneModel::Unknown)
      s.warnings.push_back("model forced to " + toString(forced) + " although the factory byte says " +
                           toString(s.evidence.factory_model));
    if (s.evidence.timing_model != VelodyneModel::Unknown && forced != s.evidence.timing_model)
      s.warnings.push_back("model forced to " + toString(forced) + " but the packet timing fits " +
                           toString(s.evidence.timing_model));
    if (s.evidence.block_azimuth_step_deg > 0)
      s.rpm = s.evidence.block_azimuth_step_deg / blockPeriodUs(forced) * 1e6 / 360.0 * 60.0;
  } else if (s.evidence.contradiction) {
    s.warnings.push_back(s.evidence.message);
  }
  for (const auto& g : im.gps)
    if (g.packet.valid) {
      s.first_gps = g.packet;
      break;
    }
  if (im.bad_ip_length)
    s.warnings.push_back(std::to_string(im.bad_ip_length) + " packets (first: packet " +
                         std::to_string(im.first_bad_ip_length_packet) +
                         ") carry an IPv4 total length that disagrees with their UDP length; the UDP length was used");
  for (const auto& w : im.warnings) s.warnings.push_back(w);
  if (im.suppressed_warnings)
    s.warnings.push_back("... and " + std::to_string(im.suppressed_warnings) + " more problems not listed");
  return s;
}

PcapSummary summarizePcap(const std::string& path, const PcapReadOptions& options) {
  PcapLidarReader reader(path, options);
  return summarize(reader);
}

}  // namespace thermomap
