#include "thermomap/sensors/udp_replay.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pcap/pcap.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <thread>
#include <vector>

#include "thermomap/io/types.h"
#include "udp_frame.h"

namespace thermomap {

struct UdpReplayer::Impl {
  std::string path;
  UdpReplayOptions opt;
  pcap_t* pcap = nullptr;
  int fd = -1;
  ~Impl() {
    if (pcap) pcap_close(pcap);
    if (fd >= 0) ::close(fd);
  }
};

UdpReplayer::UdpReplayer(const std::string& pcap_path, const UdpReplayOptions& options) : impl_(std::make_unique<Impl>()) {
  impl_->path = pcap_path;
  impl_->opt = options;
  char err[PCAP_ERRBUF_SIZE] = {0};
  impl_->pcap = pcap_open_offline_with_tstamp_precision(pcap_path.c_str(), PCAP_TSTAMP_PRECISION_NANO, err);
  if (!impl_->pcap) throw InputError(pcap_path + ": cannot replay: " + err);
  impl_->fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (impl_->fd < 0) throw InputError(std::string("UDP replay: cannot create a socket: ") + std::strerror(errno));
  const int big = 8 << 20;
  ::setsockopt(impl_->fd, SOL_SOCKET, SO_SNDBUF, &big, sizeof big);
}

UdpReplayer::~UdpReplayer() = default;

UdpReplayStats UdpReplayer::run(const std::atomic<bool>& cancel, std::int64_t host_start_ns) {
  Impl& m = *impl_;
  UdpReplayStats st;
  sockaddr_in dst{};
  dst.sin_family = AF_INET;
  if (inet_pton(AF_INET, m.opt.host.c_str(), &dst.sin_addr) != 1)
    throw InputError("UDP replay: '" + m.opt.host + "' is not an IPv4 address");
  const int dlt = pcap_datalink(m.pcap);
  const auto clock_now = [] {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count();
  };
  const std::int64_t host0 = host_start_ns ? host_start_ns : clock_now();
  std::int64_t stamp0 = m.opt.start_stamp_ns;
  std::uint64_t data_count = 0;
  std::vector<std::uint8_t> shifted;
  pcap_pkthdr* h = nullptr;
  const u_char* d = nullptr;
  while (!cancel && pcap_next_ex(m.pcap, &h, &d) == 1) {
    const std::int64_t stamp = std::int64_t(h->ts.tv_sec) * 1000000000LL + std::int64_t(h->ts.tv_usec);
    if (stamp0 == 0) stamp0 = stamp;
    if (stamp < stamp0) {
      ++st.skipped;
      continue;
    }
    std::size_t n = 0;
    int port = 0;
    const std::uint8_t* payload = udpframe::udpPayload(dlt, d, h->caplen, n, port);
    if (!payload) {
      ++st.skipped;
      continue;
    }
    int to = 0;
    if (port == m.opt.recorded_data_port) to = m.opt.data_port;
    else if (port == m.opt.recorded_position_port) to = m.opt.position_port;
    else {
      ++st.skipped;
      continue;
    }
    if (port == m.opt.recorded_data_port && m.opt.drop_every > 0 && ++data_count % std::uint64_t(m.opt.drop_every) == 0) {
      ++st.dropped;
      continue;
    }
    if (m.opt.speed > 0) {
      const std::int64_t due = host0 + std::int64_t(double(stamp - stamp0) / m.opt.speed);
      while (!cancel) {
        const std::int64_t wait = due - clock_now();
        if (wait <= 0) break;
        std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<std::int64_t>(wait, 50000000)));
      }
    }
    dst.sin_port = htons(std::uint16_t(to));
    const std::uint8_t* out = payload;
    if (m.opt.sensor_time_shift_us != 0) {
      // VLP-16 layout: a 1206-byte data packet's time is at 1200, a 512-byte position packet's at 198 (LE us).
      const std::size_t at = n == 1206 ? 1200 : n == 512 ? 198 : 0;
      if (at) {
        shifted.assign(payload, payload + n);
        std::uint32_t t = 0;
        for (int b = 3; b >= 0; --b) t = t << 8 | shifted[at + std::size_t(b)];
        constexpr std::int64_t kHourUs = 3600LL * 1000000LL;
        const std::int64_t v = ((std::int64_t(t) + m.opt.sensor_time_shift_us) % kHourUs + kHourUs) % kHourUs;
        for (int b = 0; b < 4; ++b) shifted[at + std::size_t(b)] = std::uint8_t(std::uint64_t(v) >> (8 * b));
        out = shifted.data();
      }
    }
    if (::sendto(m.fd, out, n, 0, reinterpret_cast<sockaddr*>(&dst), sizeof dst) < 0) ++st.errors;
    else ++st.sent;
  }
  return st;
}

}  // namespace thermomap
