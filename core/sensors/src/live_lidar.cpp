// Live Velodyne sources: UDP sockets and libpcap live capture (see live_lidar.h).
#include "thermomap/sensors/live_lidar.h"

#include "udp_frame.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <pcap/pcap.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <thread>

namespace thermomap {

namespace {

std::int64_t nowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

int parsePort(const std::string& s, const std::string& spec) {
  char* end = nullptr;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end || v < 0 || v > 65535)
    throw InputError("--lidar " + spec + ": '" + s + "' is not a UDP port (expected 0..65535)");
  return int(v);
}

}  // namespace

LiveLidarOptions parseLidarSpec(const std::string& spec) {
  LiveLidarOptions o;
  const std::string forms = "expected udp, udp:PORT, udp:ADDRESS:PORT, pcap:INTERFACE or pcap:INTERFACE:PORT";
  if (spec == "udp") return o;
  if (spec.rfind("udp:", 0) == 0) {
    const std::string rest = spec.substr(4);
    const auto colon = rest.rfind(':');
    if (colon == std::string::npos) {
      o.stream.data_port = parsePort(rest, spec);
    } else {
      o.bind_address = rest.substr(0, colon);
      o.stream.data_port = parsePort(rest.substr(colon + 1), spec);
    }
    return o;
  }
  if (spec.rfind("pcap:", 0) == 0 && spec.size() > 5) {
    o.kind = LiveLidarOptions::Kind::PcapLive;
    o.interface_name = spec.substr(5);
    const auto colon = o.interface_name.rfind(':');
    if (colon != std::string::npos) {
      o.stream.data_port = parsePort(o.interface_name.substr(colon + 1), spec);
      o.interface_name = o.interface_name.substr(0, colon);
    }
    return o;
  }
  throw InputError("--lidar '" + spec + "': " + forms);
}

std::vector<CaptureInterface> listCaptureInterfaces() {
  std::vector<CaptureInterface> out;
  pcap_if_t* all = nullptr;
  char err[PCAP_ERRBUF_SIZE] = {0};
  if (pcap_findalldevs(&all, err) != 0) return out;
  for (pcap_if_t* d = all; d; d = d->next) {
    CaptureInterface c;
    c.name = d->name ? d->name : "";
    c.description = d->description ? d->description : "";
    c.loopback = (d->flags & PCAP_IF_LOOPBACK) != 0;
    c.up = (d->flags & PCAP_IF_UP) != 0;
    for (pcap_addr_t* a = d->addresses; a; a = a->next) {
      if (a->addr && a->addr->sa_family == AF_INET) {
        char buf[INET_ADDRSTRLEN];
        inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(a->addr)->sin_addr, buf, sizeof buf);
        c.addresses.push_back(buf);
      }
    }
    out.push_back(c);
  }
  pcap_freealldevs(all);
  return out;
}

struct LiveLidarSource::Impl {
  LiveLidarOptions opt;
  int fd_data = -1, fd_pos = -1;
  int bound_data = 0, bound_pos = 0;
  pcap_t* pcap = nullptr;
  int dlt = 0;
  std::string filter;
  LidarStream stream;
  mutable std::mutex m;
  std::thread thread;
  std::atomic<bool> running{false};
  PacketCallback on_packet;
  ScanCallback on_scan;
  EventCallback on_event;
  std::vector<std::uint8_t> buf = std::vector<std::uint8_t>(65536);

  explicit Impl(const LiveLidarOptions& o) : opt(o), stream(o.stream) {}
  ~Impl() {
    if (fd_data >= 0) ::close(fd_data);
    if (fd_pos >= 0) ::close(fd_pos);
    if (pcap) pcap_close(pcap);
  }

  std::string where() const {
    if (opt.kind == LiveLidarOptions::Kind::Udp)
      return "LiDAR UDP " + opt.bind_address + ":" + std::to_string(bound_data) + "/" + std::to_string(bound_pos);
    return "LiDAR capture on " + opt.interface_name;
  }

  int bindUdp(int port, const char* what) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (fd < 0) throw InputError(std::string("LiDAR UDP: cannot create a socket: ") + std::strerror(errno));
    const int on = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on);
    // The kernel caps SO_RCVBUF at net.core.rmem_max (208 KiB by default: a fifth of a second of VLP-16 data
    // at most); with CAP_NET_ADMIN (root, as a rig computer often runs) SO_RCVBUFFORCE passes the cap.
    if (::setsockopt(fd, SOL_SOCKET, SO_RCVBUFFORCE, &opt.receive_buffer_bytes, sizeof opt.receive_buffer_bytes) != 0)
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &opt.receive_buffer_bytes, sizeof opt.receive_buffer_bytes);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    if (inet_pton(AF_INET, opt.bind_address.c_str(), &a.sin_addr) != 1) {
      ::close(fd);
      throw InputError("LiDAR UDP: bind address '" + opt.bind_address + "' is not an IPv4 address (expected e.g. 0.0.0.0 or 192.168.1.77)");
    }
    if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
      const int e = errno;
      ::close(fd);
      std::string hint;
      if (e == EADDRINUSE) hint = ": the port is already in use by another program (another recorder, VeloView, a ROS driver?); expected a free UDP port";
      else if (e == EADDRNOTAVAIL) hint = ": no local interface has this address";
      else if (e == EACCES) hint = ": permission denied (ports below 1024 need root)";
      throw InputError("LiDAR UDP " + opt.bind_address + ":" + std::to_string(port) + " (" + what + "): cannot bind: " +
                       std::strerror(e) + hint);
    }
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return fd;
  }

  static int boundPort(int fd) {
    sockaddr_in a{};
    socklen_t len = sizeof a;
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
    return ntohs(a.sin_port);
  }

  void open() {
    if (opt.kind == LiveLidarOptions::Kind::Udp) {
      fd_data = bindUdp(opt.stream.data_port, "data packets");
      bound_data = boundPort(fd_data);
      if (opt.stream.position_port >= 0) {
        fd_pos = bindUdp(opt.stream.position_port, "position packets");
        bound_pos = boundPort(fd_pos);
      }
      // The stream tells packets apart by port: use the bound ones.
      LidarStreamOptions so = opt.stream;
      so.data_port = bound_data;
      so.position_port = fd_pos >= 0 ? bound_pos : -1;
      stream = LidarStream(so);
      return;
    }
    char err[PCAP_ERRBUF_SIZE] = {0};
    const std::string name = opt.interface_name;
    pcap = pcap_create(name.c_str(), err);
    if (!pcap) throw InputError("LiDAR capture on '" + name + "': " + err);
    pcap_set_snaplen(pcap, 65535);
    pcap_set_promisc(pcap, 0);
    pcap_set_timeout(pcap, 50);
    pcap_set_immediate_mode(pcap, 1);
    pcap_set_buffer_size(pcap, opt.receive_buffer_bytes);
    pcap_set_tstamp_precision(pcap, PCAP_TSTAMP_PRECISION_NANO);
    const int rc = pcap_activate(pcap);
    if (rc < 0) {
      std::string names;
      for (const auto& i : listCaptureInterfaces()) names += (names.empty() ? "" : ", ") + i.name;
      std::string why = pcap_geterr(pcap);
      pcap_close(pcap);
      pcap = nullptr;
      if (rc == PCAP_ERROR_NO_SUCH_DEVICE)
        throw InputError("LiDAR capture on '" + name + "': no such network interface (expected one of: " + names + ")");
      if (rc == PCAP_ERROR_PERM_DENIED)
        throw InputError("LiDAR capture on '" + name + "': permission denied (" + why +
                         "); live capture needs root or the CAP_NET_RAW capability (e.g. setcap cap_net_raw,cap_net_admin=eip "
                         "on thermomap-cli), or use --lidar udp");
      if (rc == PCAP_ERROR_IFACE_NOT_UP)
        throw InputError("LiDAR capture on '" + name + "': the interface is down (bring it up first)");
      throw InputError("LiDAR capture on '" + name + "': cannot start capturing: " + why);
    }
    dlt = pcap_datalink(pcap);
    filter = opt.bpf_filter.empty() ? "udp and (dst port " + std::to_string(opt.stream.data_port) + " or dst port " +
                                          std::to_string(opt.stream.position_port) + ")"
                                    : opt.bpf_filter;
    bpf_program prog{};
    if (pcap_compile(pcap, &prog, filter.c_str(), 1, PCAP_NETMASK_UNKNOWN) != 0 || pcap_setfilter(pcap, &prog) != 0) {
      const std::string why = pcap_geterr(pcap);
      pcap_freecode(&prog);
      throw InputError("LiDAR capture on '" + name + "': BPF filter '" + filter + "' rejected: " + why);
    }
    pcap_freecode(&prog);
    pcap_setnonblock(pcap, 1, err);
    bound_data = opt.stream.data_port;
    bound_pos = opt.stream.position_port;
  }

  void handle(const std::uint8_t* p, std::size_t n, std::int64_t stamp, int port) {
    if (on_packet) on_packet(p, n, stamp, port);
    std::vector<LidarScanPtr> ready;
    {
      std::lock_guard<std::mutex> lk(m);
      stream.addPacket(p, n, stamp, port);
      LidarScan s;
      while (stream.takeScan(s)) ready.push_back(std::make_shared<LidarScan>(std::move(s)));
    }
    if (on_scan)
      for (const auto& s : ready) on_scan(s);
  }

  void receiveUdp(int fd, int port) {
    for (int k = 0; k < 256; ++k) {  // drain what is queued
      iovec iov{buf.data(), buf.size()};
      char ctrl[256];
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = ctrl;
      msg.msg_controllen = sizeof ctrl;
      const ssize_t n = ::recvmsg(fd, &msg, MSG_DONTWAIT);
      if (n < 0) return;
      std::int64_t stamp = 0;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts;
          std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
          stamp = std::int64_t(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
        }
      handle(buf.data(), std::size_t(n), stamp ? stamp : nowNs(), port);
    }
  }

  static void pcapPacket(u_char* user, const pcap_pkthdr* h, const u_char* bytes) {
    auto* self = reinterpret_cast<Impl*>(user);
    std::size_t size = 0;
    int port = 0;
    const std::uint8_t* p = udpframe::udpPayload(self->dlt, bytes, h->caplen, size, port);
    if (!p) return;
    // Nanosecond precision was asked for: tv_usec holds nanoseconds.
    const std::int64_t stamp = std::int64_t(h->ts.tv_sec) * 1000000000LL + std::int64_t(h->ts.tv_usec);
    self->handle(p, size, stamp, port);
  }

  void run() {
    bool receiving = false;
    auto last = std::chrono::steady_clock::now();
    std::uint64_t seen = 0;
    while (running) {
      pollfd fds[2];
      int nfds = 0;
      if (pcap) fds[nfds++] = {pcap_get_selectable_fd(pcap), POLLIN, 0};
      if (fd_data >= 0) fds[nfds++] = {fd_data, POLLIN, 0};
      if (fd_pos >= 0) fds[nfds++] = {fd_pos, POLLIN, 0};
      if (nfds > 2) nfds = 2;
      ::poll(fds, nfds_t(nfds), 100);
      if (pcap) {
        pcap_dispatch(pcap, 512, &Impl::pcapPacket, reinterpret_cast<u_char*>(this));
      } else {
        receiveUdp(fd_data, bound_data);
        if (fd_pos >= 0) receiveUdp(fd_pos, bound_pos);
      }
      std::uint64_t now_seen;
      {
        std::lock_guard<std::mutex> lk(m);
        now_seen = stream.stats().data_packets + stream.stats().malformed_packets;
      }
      const auto now = std::chrono::steady_clock::now();
      if (now_seen != seen) {
        seen = now_seen;
        last = now;
        if (!receiving) {
          receiving = true;
          if (on_event) on_event(where() + ": receiving", true);
        }
      } else if (receiving && std::chrono::duration<double>(now - last).count() > opt.lost_after_s) {
        receiving = false;
        char when[64];
        const std::time_t t = std::time(nullptr);
        std::strftime(when, sizeof when, "%H:%M:%S", std::localtime(&t));
        if (on_event)
          on_event(where() + " lost at " + when + ": no packet for " +
                       std::to_string(int(std::chrono::duration<double>(now - last).count() * 1000)) + " ms",
                   false);
      }
    }
  }
};

LiveLidarSource::LiveLidarSource(const LiveLidarOptions& options) : impl_(std::make_unique<Impl>(options)) {
  impl_->open();
}

LiveLidarSource::~LiveLidarSource() { stop(); }

void LiveLidarSource::start(PacketCallback on_packet, ScanCallback on_scan, EventCallback on_event) {
  if (impl_->running) return;
  impl_->on_packet = std::move(on_packet);
  impl_->on_scan = std::move(on_scan);
  impl_->on_event = std::move(on_event);
  impl_->running = true;
  impl_->thread = std::thread([this] { impl_->run(); });
}

void LiveLidarSource::stop() {
  if (!impl_->running) return;
  impl_->running = false;
  if (impl_->thread.joinable()) impl_->thread.join();
}

LidarStreamStats LiveLidarSource::stats() const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->stream.stats();
}

std::string LiveLidarSource::description() const {
  if (impl_->opt.kind == LiveLidarOptions::Kind::Udp) return impl_->where();
  return "LiDAR capture on " + impl_->opt.interface_name + " (" + impl_->filter + ")";
}

int LiveLidarSource::dataPort() const { return impl_->bound_data; }
int LiveLidarSource::positionPort() const { return impl_->bound_pos; }

}  // namespace thermomap
