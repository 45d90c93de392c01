#pragma once
// The test rig: streams a recorded or simulated session over the real protocols, as the rig would on site.
// A GigE Vision camera on a local address (Aravis's ArvGvFakeCamera, FakeGigeCamera) sends the session's
// 16-bit frames at the session's rate, and lidar.pcap's UDP payloads go to host:2368/8308 with their recorded
// timing, started with the first frame so camera and LiDAR keep the session's relative timing.
// Used by `thermomap-cli serve` and the live tests.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

namespace thermomap {

struct SessionServerOptions {
  std::string camera_address = "127.0.0.1";
  std::string camera_serial = "TM01";
  double gvsp_loss_ratio = 0;
  bool mono8_only = false;
  // The camera describes the session calibration's radiometry with FLIR's GenICam features, as a FLIR camera
  // does (None: Aravis's plain fake camera; clients then take the rig calibration's).
  enum class CameraRadiometry { None, Ax5, IRFormat };
  CameraRadiometry camera_radiometry = CameraRadiometry::None;
  std::string lidar_host = "127.0.0.1";
  int lidar_data_port = 2368, lidar_position_port = 8308;
  bool lidar = true;            // false: camera only
  bool camera = true;           // false: LiDAR only (starts at once)
  std::size_t max_frames = 0;   // 0: all
  bool loop = false;            // start over at the end (stamps keep increasing): long runs, benchmarks
  // Set (e.g. "127.0.0.2"): clients open the camera at this address through a GvspResendRelay, which applies
  // gvsp_loss_ratio and answers packet resends from its cache (Aravis's fake camera has no resend buffer).
  std::string resend_relay_address;
};

struct SessionServerStats {
  std::uint64_t frames_served = 0, packets_sent = 0;
  bool camera_finished = false, lidar_finished = false;
  // With the resend relay: GVSP packets dropped by the lossy link, resend requests answered, packets resent.
  std::uint64_t link_dropped = 0, resend_requests = 0, packets_resent = 0, resend_misses = 0;
};

class SessionServer {
 public:
  // Opens the session (core/io SessionReader) and starts the camera; the LiDAR replay starts with the first
  // frame a client takes. Throws InputError.
  SessionServer(const std::string& session_dir, const SessionServerOptions& options);
  ~SessionServer();  // both streams stop, the camera leaves the network
  SessionServer(const SessionServer&) = delete;
  SessionServer& operator=(const SessionServer&) = delete;

  std::string cameraDeviceId() const;
  std::string cameraAddress() const;
  int width() const;
  int height() const;
  double rateHz() const;
  std::size_t frameCount() const;
  SessionServerStats stats() const;
  bool finished() const;   // every frame served and every packet sent
  void setLossRatio(double ratio);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
