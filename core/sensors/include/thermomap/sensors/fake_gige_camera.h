#pragma once
// A GigE Vision camera on a local address built on Aravis's own ArvGvFakeCamera (the test rig and
// `thermomap-cli serve`): real GVCP/GVSP on the wire, each buffer filled with the next frame a provider gives.
// Aravis and GLib stay in the .cpp.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "thermomap/geometry/radiometry.h"

namespace thermomap {

struct FakeGigeCameraOptions {
  std::string interface_address = "127.0.0.1";  // the fake camera listens here (GVCP port 3956)
  std::string serial = "TM01";                  // device id becomes "Aravis-Fake-<serial>"
  int width = 640, height = 512;
  double rate_hz = 30;
  double gvsp_loss_ratio = 0;   // Aravis's GVSP packet-loss ratio (0..1) on every packet sent
  bool mono8_only = false;      // a camera whose PixelFormat offers Mono8 but no Mono16 (bad-input tests)
  // A camera that describes its own radiometry with FLIR's GenICam features (values in its registers):
  // Ax5 (A35/A65): TemperatureLinearMode, TemperatureLinearResolution (0.04 or 0.4 K a count) and R, B, F, O;
  // IRFormat (A50/A70/A400/A700): IRFormat (Radiometric, TemperatureLinear100mK / 10mK) and R, B, F, O.
  // nullopt: Aravis's plain fake camera (then a client takes the rig calibration's radiometry).
  std::optional<Radiometry> radiometry;
  enum class RadiometryFeatures { Ax5, IRFormat };
  RadiometryFeatures radiometry_features = RadiometryFeatures::Ax5;
};

class FakeGigeCamera {
 public:
  // Fills `counts` (width*height) with the next frame and its session stamp (sent as the device timestamp);
  // false: no more frames (the camera then goes silent, as an unplugged one).
  using FrameProvider = std::function<bool(std::vector<std::uint16_t>& counts, std::int64_t& stamp_ns)>;

  // Throws InputError when the address cannot be used (no interface with it, GVCP port taken).
  FakeGigeCamera(const FakeGigeCameraOptions& options, FrameProvider provider);
  ~FakeGigeCamera();  // the camera disappears from the network
  FakeGigeCamera(const FakeGigeCamera&) = delete;
  FakeGigeCamera& operator=(const FakeGigeCamera&) = delete;

  std::string address() const;
  std::string deviceId() const;       // "Aravis-Fake-<serial>" as discovery lists it
  std::uint64_t framesServed() const; // frames handed to the wire
  bool finished() const;              // the provider said there are no more frames
  std::int64_t firstServeHostNs() const;  // host time of the first frame served (0 before)
  void setLossRatio(double ratio);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace thermomap
