#pragma once
// A GigE Vision thermal camera through Aravis 0.8. Aravis and GLib stay inside the .cpp files (GLib's
// `signals` clashes with Qt), so this header carries only standard types.
//
// The camera streams into a pool of Aravis buffers; packet resend is on. An acquisition thread pops complete
// buffers, copies their 16-bit counts into a ThermalFrame stamped with the host receive time (the session
// clock), keeps the device timestamp and estimates the device clock's offset and drift against the host's.
// Incomplete buffers (missing packets) are counted and never delivered. A camera that sends nothing for
// `lost_after_s` is reported lost; it is then reopened every `reconnect_interval_s` until it answers again.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/io/calibration.h"
#include "thermomap/io/types.h"

namespace thermomap {

struct CameraDeviceInfo {
  std::string id;           // Aravis device id, e.g. "Aravis-Fake-GV01" or "FLIR-A65-12345"
  std::string vendor, model, serial;
  std::string address;      // IPv4 address for GigE cameras
  std::string protocol;     // "GigEVision", "USB3Vision", ...
};

// Every camera Aravis sees (GigE discovery broadcasts on every interface; a camera on 127.0.0.1 is not found
// this way, open it by address).
std::vector<CameraDeviceInfo> discoverCameras();

struct GigeCameraOptions {
  std::string device;            // IPv4 address, Aravis device id or serial number
  int width = 0, height = 0;     // 0: keep the camera's
  std::string pixel_format;      // "" = Mono16 if offered, else Mono14. Mono8 is refused (no radiometry).
  double frame_rate_hz = 0;      // AcquisitionFrameRate where the camera has it; 0: keep
  int buffers = 32;              // stream buffer pool
  bool packet_resend = true;
  int packet_size = 0;           // GevSCPSPacketSize in bytes; 0: keep the camera's
  double lost_after_s = 1.0;     // no frame for this long while streaming: the camera is lost
  double reconnect_interval_s = 0.5;
  bool reconnect = true;
  // DeviceMapped: the device timestamp moved onto the host clock by the smallest receive latency of the last
  // 1800 frames (the host receive time without its jitter); falls back to HostReceive while the device time is
  // missing or does not increase. HostReceive: the raw host receive time of the frame's first packet.
  enum class StampSource { DeviceMapped, HostReceive };
  StampSource stamp_source = StampSource::DeviceMapped;
};

struct CameraStats {
  std::uint64_t completed = 0;     // frames delivered
  std::uint64_t incomplete = 0;    // buffers with missing packets (after resend): counted, never delivered
  std::uint64_t dropped = 0;       // frames the camera numbered but that never arrived, plus buffer underruns
  std::uint64_t late = 0;          // complete, but after a newer frame (their resends came later): not delivered
  std::uint64_t resent_packets = 0, missing_packets = 0;  // Aravis GigE stream counters
  std::uint64_t lost_events = 0, reconnects = 0;
  bool connected = false;
  double fps = 0;                  // over the last second of deliveries
  double device_offset_s = 0;      // host receive time - device timestamp (latest fit)
  double device_drift_ppm = 0;     // slope of that offset against host time, in parts per million
  std::int64_t last_frame_host_ns = 0;
  double stamp_offset_s = 0;       // last frame: its stamp - its device timestamp (the mapping in use)
  double receive_jitter_ms = 0;    // last frame: host receive time - its stamp
  std::string last_event;          // "camera 127.0.0.1 lost at ..." / "reconnected ..."
};

class GigeCamera {
 public:
  // Opens and configures the camera; throws InputError naming the device and what was expected (not found,
  // Mono8 only, a size the camera refuses ...).
  explicit GigeCamera(const GigeCameraOptions& options);
  ~GigeCamera();  // stop()
  GigeCamera(const GigeCamera&) = delete;
  GigeCamera& operator=(const GigeCamera&) = delete;

  const CameraDeviceInfo& info() const;
  int width() const;
  int height() const;
  std::string pixelFormat() const;   // "Mono16" or "Mono14"
  double frameRate() const;          // AcquisitionFrameRate, 0 if the camera has none
  // The camera's own radiometry (FLIR TLinear mode and resolution, or Planck R/B/F/O features); nullopt when
  // it has none (then the rig calibration's is used).
  std::optional<Radiometry> radiometry() const;
  std::string description() const;   // "FLIR A65 (serial 1234) at 192.168.0.10, 640x512 Mono16[, radiometric: ...]"
  std::string radiometrySummary() const;  // ", radiometric: Planck R .. B .. F .. O .." or "" (none of its own)

  using FrameCallback = std::function<void(const ThermalFramePtr& frame, std::int64_t device_stamp_ns)>;
  using EventCallback = std::function<void(const std::string& event, bool connected)>;
  // Starts acquisition; callbacks run on the acquisition thread (keep them short: queue and return).
  void start(FrameCallback on_frame, EventCallback on_event = {});
  void stop();
  CameraStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
