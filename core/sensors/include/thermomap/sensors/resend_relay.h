#pragma once
// Test rig: a GigE Vision relay on a second loopback address that plays a real camera's packet-resend buffer
// in front of Aravis's ArvGvFakeCamera (which does not answer GVCP PACKETRESEND_CMD). Clients open the relay's
// address; it forwards GVCP both ways (rewriting the stream channel destination registers GevSCDA / GevSCPHostPort
// so the camera streams to the relay, and the discovery answer's current IP so the client keeps talking to the
// relay), forwards GVSP to the client's stream destination while dropping a fraction of the packets (a lossy
// link; every packet is cached first), and answers PACKETRESEND_CMD (legacy 16-bit and extended 64-bit block ids)
// from its cache, through the same lossy link. The resend buffer is the relay's, not Aravis's fake camera's.
#include <cstdint>
#include <memory>
#include <string>

namespace thermomap {

struct ResendRelayOptions {
  std::string camera_address = "127.0.0.1";  // the camera behind the relay (GVCP port 3956)
  std::string relay_address = "127.0.0.2";   // clients open this address (GVCP port 3956 on it)
  double loss_ratio = 0.0;                   // fraction of GVSP packets (first sends and resends) not forwarded
  std::uint32_t seed = 1;                    // of the loss pattern
  std::size_t cache_blocks = 48;             // frames kept for resends (older ones are not answered)
  bool answer_resends = true;                // false: a camera without a resend buffer
  bool realtime = true;                      // SCHED_FIFO for the relay thread when allowed (as a camera's hardware)
};

struct ResendRelayStats {
  std::uint64_t gvcp_commands = 0, gvsp_packets = 0, gvsp_dropped = 0;
  std::uint64_t resend_requests = 0, packets_resent = 0, resent_dropped = 0, resend_misses = 0;
};

class GvspResendRelay {
 public:
  // Binds relay_address:3956 (InputError naming the address when it cannot: no such local address, port taken).
  explicit GvspResendRelay(const ResendRelayOptions& options);
  ~GvspResendRelay();
  GvspResendRelay(const GvspResendRelay&) = delete;
  GvspResendRelay& operator=(const GvspResendRelay&) = delete;

  ResendRelayStats stats() const;
  void setLossRatio(double ratio);
  const std::string& address() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
