#include "thermomap/sensors/resend_relay.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <algorithm>
#include <mutex>
#include <random>
#include <thread>
#include <vector>

#include "thermomap/io/types.h"

namespace thermomap {

namespace {
// GigE Vision 2.x GVCP (control, UDP 3956) and GVSP (stream) constants.
constexpr int kGvcpPort = 3956;
constexpr std::uint16_t kDiscoveryAck = 0x0003;
constexpr std::uint16_t kPacketResendCmd = 0x0040;
constexpr std::uint16_t kWriteRegisterCmd = 0x0082;
constexpr std::uint8_t kFlagExtendedIds = 0x10;
constexpr std::uint32_t kRegStreamPort = 0x0d00;      // GevSCPHostPort (low 16 bits), stream channel 0
constexpr std::uint32_t kRegStreamAddress = 0x0d18;   // GevSCDA, stream channel 0
constexpr std::size_t kDiscoveryIpOffset = 8 + 0x24;  // header + current IP address in the discovery data

std::uint16_t be16(const std::uint8_t* p) { return std::uint16_t(p[0] << 8 | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) << 24 | std::uint32_t(p[1]) << 16 | std::uint32_t(p[2]) << 8 | p[3];
}
void put32(std::uint8_t* p, std::uint32_t v) {
  p[0] = std::uint8_t(v >> 24);
  p[1] = std::uint8_t(v >> 16);
  p[2] = std::uint8_t(v >> 8);
  p[3] = std::uint8_t(v);
}

sockaddr_in makeAddr(const std::string& ip, int port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  if (::inet_pton(AF_INET, ip.c_str(), &a.sin_addr) != 1)
    throw InputError("resend relay: '" + ip + "' is not an IPv4 address");
  return a;
}

int boundSocket(const std::string& ip, int port, const std::string& what) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw InputError("resend relay: socket: " + std::string(std::strerror(errno)));
  const int buf = 16 << 20;  // beyond rmem_max when allowed (root: the FORCE variants)
  if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &buf, sizeof buf) != 0)
    ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &buf, sizeof buf);
  if (::setsockopt(fd, SOL_SOCKET, SO_SNDBUFFORCE, &buf, sizeof buf) != 0)
    ::setsockopt(fd, SOL_SOCKET, SO_SNDBUF, &buf, sizeof buf);
  sockaddr_in a = makeAddr(ip, port);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd);
    throw InputError("resend relay " + what + " " + ip + ":" + std::to_string(port) + ": cannot bind: " + err +
                     " (expected a local address, e.g. 127.0.0.2 on loopback, with the port free)");
  }
  return fd;
}

int localPort(int fd) {
  sockaddr_in a{};
  socklen_t n = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  return ntohs(a.sin_port);
}

// A GVSP packet's block (frame) id and packet id, legacy (16-bit block id, 24-bit packet id) or extended
// (EI flag: 64-bit block id, 32-bit packet id).
bool parseGvsp(const std::uint8_t* p, std::size_t n, std::uint64_t& block, std::uint32_t& packet) {
  if (n < 8) return false;
  if (p[4] & 0x80) {
    if (n < 20) return false;
    block = std::uint64_t(be32(p + 8)) << 32 | be32(p + 12);
    packet = be32(p + 16);
  } else {
    block = be16(p + 2);
    packet = be32(p + 4) & 0x00ffffff;
  }
  return true;
}
}  // namespace

struct GvspResendRelay::Impl {
  ResendRelayOptions opt;
  int ctl = -1, up = -1, gvsp = -1, wake[2] = {-1, -1};
  sockaddr_in camera{}, client{}, stream_dest{};
  bool have_client = false, have_stream = false;
  std::uint32_t relay_ip_be = 0;  // network order
  std::thread thread;
  std::atomic<bool> stop{false};
  std::atomic<double> loss{0};
  std::atomic<bool> realtime{false};
  std::mt19937 rng;
  std::uniform_real_distribution<double> uni{0.0, 1.0};
  // Cache: a ring of the last cache_blocks blocks (frames), each packet's bytes by packet id; the slots'
  // storage is reused, so caching costs a copy and no allocation once the ring has turned.
  struct Block {
    std::uint64_t id = 0;
    bool used = false;
    std::vector<std::vector<std::uint8_t>> packets;
    std::vector<char> have;
  };
  std::vector<Block> ring;
  std::size_t next_slot = 0, last_slot = 0;
  std::vector<std::uint8_t> rbuf = std::vector<std::uint8_t>(65536);
  mutable std::mutex sm;
  ResendRelayStats st;

  ~Impl() {
    stop = true;
    if (wake[1] >= 0) (void)!::write(wake[1], "x", 1);
    if (thread.joinable()) thread.join();
    for (int fd : {ctl, up, gvsp, wake[0], wake[1]})
      if (fd >= 0) ::close(fd);
  }

  bool lost() { return loss > 0 && uni(rng) < loss; }

  void sendStream(const std::uint8_t* p, std::size_t n) {
    if (have_stream) ::sendto(gvsp, p, n, 0, reinterpret_cast<const sockaddr*>(&stream_dest), sizeof stream_dest);
  }

  void onClientCommand(std::uint8_t* p, std::size_t n) {
    if (n < 8) return;
    const std::uint8_t flags = p[1];
    const std::uint16_t cmd = be16(p + 2);
    {
      std::lock_guard<std::mutex> lk(sm);
      ++st.gvcp_commands;
    }
    if (cmd == kPacketResendCmd) {
      if (opt.answer_resends) resend(p, n, flags);
      return;  // the camera behind has no resend buffer: answered here or not at all
    }
    if (cmd == kWriteRegisterCmd) {
      for (std::size_t o = 8; o + 8 <= n; o += 8) {
        const std::uint32_t reg = be32(p + o), value = be32(p + o + 4);
        if (reg == kRegStreamAddress) {
          stream_dest.sin_family = AF_INET;
          stream_dest.sin_addr.s_addr = htonl(value);
          put32(p + o + 4, ntohl(relay_ip_be));
        } else if (reg == kRegStreamPort) {
          stream_dest.sin_port = htons(std::uint16_t(value & 0xffff));
          put32(p + o + 4, (value & 0xffff0000u) | std::uint32_t(localPort(gvsp)));
          have_stream = (value & 0xffff) != 0;
        }
      }
    }
    ::sendto(up, p, n, 0, reinterpret_cast<const sockaddr*>(&camera), sizeof camera);
  }

  void onCameraAnswer(std::uint8_t* p, std::size_t n) {
    if (!have_client || n < 8) return;
    if (be16(p + 2) == kDiscoveryAck && n >= kDiscoveryIpOffset + 4)
      std::memcpy(p + kDiscoveryIpOffset, &relay_ip_be, 4);  // the client keeps talking to the relay
    ::sendto(ctl, p, n, 0, reinterpret_cast<const sockaddr*>(&client), sizeof client);
  }

  Block* findBlock(std::uint64_t id) {
    if (ring[last_slot].used && ring[last_slot].id == id) return &ring[last_slot];
    for (std::size_t i = 0; i < ring.size(); ++i)
      if (ring[i].used && ring[i].id == id) return &ring[last_slot = i];
    return nullptr;
  }

  void onStream(const std::uint8_t* p, std::size_t n) {
    std::uint64_t block = 0;
    std::uint32_t packet = 0;
    if (!parseGvsp(p, n, block, packet) || packet > 1000000) return;
    Block* b = findBlock(block);
    if (!b) {
      last_slot = next_slot;
      b = &ring[next_slot];
      next_slot = (next_slot + 1) % ring.size();
      b->id = block;
      b->used = true;
      std::fill(b->have.begin(), b->have.end(), 0);
    }
    if (b->packets.size() <= packet) {
      b->packets.resize(packet + 1);
      b->have.resize(packet + 1, 0);
    }
    b->packets[packet].assign(p, p + n);
    b->have[packet] = 1;
    const bool drop = lost();
    {
      std::lock_guard<std::mutex> lk(sm);
      ++st.gvsp_packets;
      if (drop) ++st.gvsp_dropped;
    }
    if (!drop) sendStream(p, n);
  }

  void drainStream() {
    for (;;) {
      const ssize_t r = ::recv(gvsp, rbuf.data(), rbuf.size(), MSG_DONTWAIT);
      if (r <= 0) break;
      onStream(rbuf.data(), std::size_t(r));
    }
  }

  void resend(const std::uint8_t* p, std::size_t n, std::uint8_t flags) {
    if (n < 8 + 12) return;
    std::uint64_t block = 0;
    std::uint32_t first = 0, last = 0;
    if (flags & kFlagExtendedIds) {
      if (n < 8 + 20) return;
      first = be32(p + 12);
      last = be32(p + 16);
      block = std::uint64_t(be32(p + 20)) << 32 | be32(p + 24);
    } else {
      block = be16(p + 10);
      first = be32(p + 12) & 0x00ffffff;
      last = be32(p + 16) & 0x00ffffff;
    }
    drainStream();  // what the camera already sent is in the cache before the request is answered
    std::uint64_t sent = 0, dropped = 0, misses = 0;
    Block* b = findBlock(block);
    if (!b || last < first) {
      misses = last >= first ? std::uint64_t(last - first) + 1 : 1;
    } else {
      for (std::uint64_t id = first; id <= last && id - first < 100000; ++id) {
        if (id >= b->have.size() || !b->have[id]) {
          ++misses;
          continue;
        }
        if (lost()) {
          ++dropped;
          continue;
        }
        sendStream(b->packets[id].data(), b->packets[id].size());
        ++sent;
      }
    }
    std::lock_guard<std::mutex> lk(sm);
    ++st.resend_requests;
    st.packets_resent += sent;
    st.resent_dropped += dropped;
    st.resend_misses += misses;
  }

  void loop() {
    // A camera answers resends from hardware; on a loaded machine a normal-priority relay answers tens of ms
    // late and the client gives the frame up. Real-time priority when allowed (root), else as it is.
    if (opt.realtime) {
      sched_param sp{};
      sp.sched_priority = 10;
      realtime = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    }
    std::vector<std::uint8_t> buf(65536);
    pollfd fds[4] = {{ctl, POLLIN, 0}, {up, POLLIN, 0}, {gvsp, POLLIN, 0}, {wake[0], POLLIN, 0}};
    while (!stop) {
      if (::poll(fds, 4, 200) <= 0) continue;
      if (fds[3].revents) break;
      if (fds[2].revents & POLLIN) drainStream();
      if (fds[0].revents & POLLIN) {
        sockaddr_in from{};
        socklen_t fl = sizeof from;
        const ssize_t r = ::recvfrom(ctl, buf.data(), buf.size(), 0, reinterpret_cast<sockaddr*>(&from), &fl);
        if (r > 0) {
          client = from;
          have_client = true;
          onClientCommand(buf.data(), std::size_t(r));
        }
      }
      if (fds[1].revents & POLLIN) {
        const ssize_t r = ::recv(up, buf.data(), buf.size(), 0);
        if (r > 0) onCameraAnswer(buf.data(), std::size_t(r));
      }
    }
  }
};

GvspResendRelay::GvspResendRelay(const ResendRelayOptions& options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.opt = options;
  m.loss = options.loss_ratio;
  m.rng.seed(options.seed);
  m.ring.resize(std::max<std::size_t>(2, options.cache_blocks));
  m.camera = makeAddr(options.camera_address, kGvcpPort);
  const sockaddr_in relay = makeAddr(options.relay_address, 0);
  m.relay_ip_be = relay.sin_addr.s_addr;
  m.ctl = boundSocket(options.relay_address, kGvcpPort, "GVCP");
  m.up = boundSocket(options.relay_address, 0, "GVCP (camera side)");
  m.gvsp = boundSocket(options.relay_address, 0, "GVSP");
  if (::pipe2(m.wake, O_CLOEXEC) != 0) throw InputError("resend relay: pipe: " + std::string(std::strerror(errno)));
  m.thread = std::thread([this] { impl_->loop(); });
}

GvspResendRelay::~GvspResendRelay() = default;

ResendRelayStats GvspResendRelay::stats() const {
  std::lock_guard<std::mutex> lk(impl_->sm);
  return impl_->st;
}

void GvspResendRelay::setLossRatio(double ratio) { impl_->loss = ratio; }
const std::string& GvspResendRelay::address() const { return impl_->opt.relay_address; }

}  // namespace thermomap
