// Live Velodyne input on loopback: the UDP socket source and the libpcap live source on `lo`, fed by the
// session's lidar.pcap sent over UDP (core/sensors UdpReplayer), against the pcap file reader.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <mutex>

#include "sensors_test_util.h"
#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/session.h"
#include "thermomap/sensors/live_lidar.h"
#include "thermomap/sensors/udp_replay.h"

using namespace thermomap;
using testutil::smallSession;
using testutil::waitFor;

namespace {

struct ScanSink {
  std::mutex m;
  std::vector<LidarScanPtr> scans;
  LiveLidarSource::ScanCallback cb() {
    return [this](const LidarScanPtr& s) {
      std::lock_guard<std::mutex> lk(m);
      scans.push_back(s);
    };
  }
};

std::vector<LidarScan> referenceScans(const std::string& pcap, PcapStats* stats = nullptr) {
  PcapReadOptions o;
  o.anchor_to_capture_clock = true;  // as the live sources: first packet's time + sensor time since
  PcapLidarReader r(pcap, o);
  std::vector<LidarScan> out;
  LidarScan s;
  while (r.nextScan(s)) out.push_back(s);
  if (stats) *stats = r.stats();
  return out;
}

// Same rotations, points and relative times; the absolute times differ by when the first packet came.
void expectSameScans(const std::vector<LidarScan>& ref, const std::vector<LidarScanPtr>& live, const std::string& what) {
  ASSERT_EQ(live.size(), ref.size()) << what;
  ASSERT_FALSE(ref.empty());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    const LidarScan& a = ref[i];
    const LidarScan& b = *live[i];
    ASSERT_EQ(a.points.size(), b.points.size()) << what << " scan " << i;
    EXPECT_EQ(a.sensor, b.sensor);
    EXPECT_EQ(a.stamp_ns - ref[0].stamp_ns, b.stamp_ns - live[0]->stamp_ns) << what << " scan " << i;
    EXPECT_EQ(a.end_stamp_ns - a.stamp_ns, b.end_stamp_ns - b.stamp_ns) << what << " scan " << i;
    for (std::size_t k = 0; k < a.points.size(); ++k) {
      const LidarPoint &p = a.points[k], &q = b.points[k];
      ASSERT_TRUE(p.x == q.x && p.y == q.y && p.z == q.z && p.ring == q.ring && p.intensity == q.intensity &&
                  p.azimuth_deg == q.azimuth_deg && p.stamp_ns - a.stamp_ns == q.stamp_ns - b.stamp_ns)
          << what << " scan " << i << " point " << k;
    }
  }
}

UdpReplayStats replay(const std::string& pcap, int data_port, int pos_port, int drop_every = 0) {
  UdpReplayOptions o;
  o.data_port = data_port;
  o.position_port = pos_port;
  o.speed = 2.0;
  o.drop_every = drop_every;
  UdpReplayer r(pcap, o);
  std::atomic<bool> cancel{false};
  return r.run(cancel);
}

int boundUdp(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  return fd;
}

}  // namespace

TEST(LiveLidar, UdpAndPcapLiveGiveThePcapReadersScans) {
  SessionReader session(smallSession());
  PcapStats ref_stats;
  const std::vector<LidarScan> ref = referenceScans(session.lidarPcapPath(), &ref_stats);
  // UDP on ephemeral loopback ports; the pcap capture on lo watches the same ports, so both see each packet.
  LiveLidarOptions uo = parseLidarSpec("udp:127.0.0.1:0");
  uo.stream.position_port = 0;
  LiveLidarSource udp(uo);
  LiveLidarOptions po = parseLidarSpec("pcap:lo:" + std::to_string(udp.dataPort()));
  po.stream.position_port = udp.positionPort();
  LiveLidarSource cap(po);
  EXPECT_NE(cap.description().find("dst port " + std::to_string(udp.dataPort())), std::string::npos) << cap.description();
  ScanSink a, b;
  std::atomic<std::uint64_t> raw_packets{0};
  udp.start([&](const std::uint8_t*, std::size_t, std::int64_t, int) { ++raw_packets; }, a.cb());
  cap.start({}, b.cb());
  const UdpReplayStats sent = replay(session.lidarPcapPath(), udp.dataPort(), udp.positionPort());
  ASSERT_TRUE(waitFor([&] { return udp.stats().data_packets + udp.stats().position_packets >= sent.sent &&
                                   cap.stats().data_packets + cap.stats().position_packets >= sent.sent; }, 5));
  udp.stop();
  cap.stop();
  EXPECT_EQ(raw_packets, sent.sent) << "every datagram reaches the recorder tap";
  for (const auto* src : {&udp, &cap}) {
    const LidarStreamStats s = src->stats();
    EXPECT_EQ(s.data_packets, ref_stats.data_packets) << src->description();
    EXPECT_EQ(s.position_packets, ref_stats.position_packets) << src->description();
    EXPECT_EQ(s.lost_packets, 0u) << src->description();
    EXPECT_EQ(s.malformed_packets, 0u) << src->description();
    EXPECT_EQ(s.sensor, "VLP-16");
    EXPECT_NEAR(s.rpm, 600.0, 30.0) << "the simulated VLP-16 spins at 10 Hz";
  }
  expectSameScans(ref, a.scans, "UDP");
  expectSameScans(ref, b.scans, "pcap live");
}

TEST(LiveLidar, LostAndMalformedPacketsCounted) {
  SessionReader session(smallSession());
  LiveLidarOptions uo = parseLidarSpec("udp:127.0.0.1:0");
  uo.stream.position_port = 0;
  LiveLidarSource udp(uo);
  udp.start({}, {});
  const UdpReplayStats sent = replay(session.lidarPcapPath(), udp.dataPort(), udp.positionPort(), 50);
  ASSERT_GT(sent.dropped, 10u);
  // A datagram that is no Velodyne packet.
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(std::uint16_t(udp.dataPort()));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const char junk[100] = {1, 2, 3};
  ::sendto(fd, junk, sizeof junk, 0, reinterpret_cast<sockaddr*>(&a), sizeof a);
  ::close(fd);
  ASSERT_TRUE(waitFor([&] { return udp.stats().malformed_packets >= 1; }, 3));
  udp.stop();
  const LidarStreamStats s = udp.stats();
  EXPECT_EQ(s.lost_packets, sent.dropped) << "every packet left out of the sequence is counted as lost";
  EXPECT_EQ(s.malformed_packets, 1u);
  EXPECT_NE(s.last_error.find("100"), std::string::npos) << s.last_error;
}

TEST(LiveLidar, PortInUseNamed) {
  const int fd = boundUdp(0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  try {
    LiveLidarSource s(parseLidarSpec("udp:127.0.0.1:" + std::to_string(port)));
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("127.0.0.1:" + std::to_string(port)), std::string::npos) << m;
    EXPECT_NE(m.find("already in use"), std::string::npos) << m;
  }
  ::close(fd);
}

TEST(LiveLidar, UnknownInterfaceAndBadSpecNamed) {
  try {
    LiveLidarSource s(parseLidarSpec("pcap:nosuch7"));
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("nosuch7"), std::string::npos) << m;
    EXPECT_NE(m.find("no such network interface"), std::string::npos) << m;
    EXPECT_NE(m.find("lo"), std::string::npos) << m << " (the interfaces there are)";
  }
  for (const std::string bad : {"tcp:2368", "udp:70000", "udp:1.2.3.4:x"}) {
    try {
      parseLidarSpec(bad);
      FAIL() << bad;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.substr(0, 4)), std::string::npos) << e.what();
    }
  }
}

TEST(LiveLidar, CaptureWithoutPermissionNamed) {
  // A user without the capture right (uid nobody when the test runs as root) tries to capture on lo.
  int p[2];
  ASSERT_EQ(pipe(p), 0);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::close(p[0]);
    std::string msg = "opened";
    // As root, drop to nobody; a test run without root is already such a user (setuid to itself is a no-op).
    if (::geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) msg = "setuid failed";
    else {
      try {
        LiveLidarSource s(parseLidarSpec("pcap:lo"));
      } catch (const InputError& e) {
        msg = e.what();
      }
    }
    if (::write(p[1], msg.data(), msg.size()) < 0) _exit(2);
    _exit(0);
  }
  ::close(p[1]);
  std::string msg;
  char buf[512];
  ssize_t n;
  while ((n = ::read(p[0], buf, sizeof buf)) > 0) msg.append(buf, std::size_t(n));
  ::close(p[0]);
  waitpid(pid, nullptr, 0);
  ASSERT_NE(msg, "setuid failed") << "root could not drop to uid 65534";
  ASSERT_NE(msg, "opened") << "a user without CAP_NET_RAW opened a live capture on lo";
  EXPECT_NE(msg.find("'lo'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("permission denied"), std::string::npos) << msg;
  EXPECT_NE(msg.find("CAP_NET_RAW"), std::string::npos) << msg;
}

// serve --loop: each pass's packets carry the sensor time shifted by the passes so far (modulo the hour), so
// the LiDAR time keeps increasing across passes as the camera's stamps do.
TEST(LiveLidar, ReplayShiftsTheSensorTime) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n), 0);
  timeval tv{2, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  auto firstTime = [&](std::int64_t shift_us) -> std::int64_t {
    UdpReplayOptions o;
    o.data_port = ntohs(a.sin_port);
    o.position_port = 9;  // discard
    o.speed = 0;
    o.sensor_time_shift_us = shift_us;
    UdpReplayer r(SessionReader(smallSession()).lidarPcapPath(), o);
    std::atomic<bool> cancel{false};
    std::thread t([&] { r.run(cancel); });
    std::uint8_t buf[2048];
    const ssize_t got = ::recv(fd, buf, sizeof buf, 0);
    cancel = true;
    t.join();
    std::uint8_t drain[2048];
    while (::recv(fd, drain, sizeof drain, MSG_DONTWAIT) > 0) {
    }
    if (got != 1206) return -1;
    return std::int64_t(buf[1200]) | std::int64_t(buf[1201]) << 8 | std::int64_t(buf[1202]) << 16 |
           std::int64_t(buf[1203]) << 24;
  };
  const std::int64_t t0 = firstTime(0);
  ASSERT_GE(t0, 0);
  const std::int64_t shift = 2'066'667;  // a 2 s session's span, second pass
  EXPECT_EQ(firstTime(shift), (t0 + shift) % 3'600'000'000LL);
  EXPECT_EQ(firstTime(3'600'000'000LL - t0), 0) << "modulo the hour";
  ::close(fd);
}
