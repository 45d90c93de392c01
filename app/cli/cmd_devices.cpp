// thermomap-cli devices [--json] [--probe ADDRESS...]: the cameras Aravis discovers (GigE broadcast on every
// interface, plus each --probe address asked directly: a camera on 127.0.0.1 is not found by broadcast) and
// the capture interfaces libpcap can open.
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "thermomap/sensors/gige_camera.h"
#include "thermomap/sensors/live_lidar.h"

namespace thermomap::cli {
namespace {

struct DevicesArgs {
  bool json = false;
  std::vector<std::string> probe;
};

int runDevices(const DevicesArgs& a) {
  std::vector<CameraDeviceInfo> cams = discoverCameras();
  std::vector<nlohmann::ordered_json> extra;
  for (const auto& addr : a.probe) {
    bool known = false;
    for (const auto& c : cams) known |= c.address == addr;
    if (known) continue;
    try {
      GigeCameraOptions o;
      o.device = addr;
      o.reconnect = false;
      GigeCamera cam(o);
      CameraDeviceInfo d = cam.info();
      cams.push_back(d);
    } catch (const InputError& e) {
      std::cerr << "thermomap-cli devices: " << e.what() << "\n";
    }
  }
  const auto ifaces = listCaptureInterfaces();
  if (a.json) {
    nlohmann::ordered_json j;
    j["cameras"] = nlohmann::json::array();
    for (const auto& c : cams)
      j["cameras"].push_back({{"id", c.id}, {"vendor", c.vendor}, {"model", c.model}, {"serial", c.serial},
                              {"address", c.address}, {"protocol", c.protocol}});
    j["interfaces"] = nlohmann::json::array();
    for (const auto& i : ifaces)
      j["interfaces"].push_back({{"name", i.name}, {"description", i.description}, {"addresses", i.addresses},
                                 {"loopback", i.loopback}, {"up", i.up}});
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << "cameras (" << cams.size() << "):\n";
  for (const auto& c : cams)
    std::cout << "  " << c.id << "  " << c.vendor << " " << c.model << "  serial " << c.serial << "  " << c.address
              << "  " << c.protocol << "\n";
  if (cams.empty()) std::cout << "  none found (a camera on 127.0.0.1 needs --probe 127.0.0.1)\n";
  std::cout << "capture interfaces (" << ifaces.size() << "):\n";
  for (const auto& i : ifaces) {
    std::cout << "  " << i.name;
    for (const auto& ad : i.addresses) std::cout << "  " << ad;
    std::cout << (i.loopback ? "  loopback" : "") << (i.up ? "  up" : "  down") << "\n";
  }
  return kOk;
}

CommandRegistrar reg_devices(51, [](CLI::App& app) {
  auto a = std::make_shared<DevicesArgs>();
  auto* cmd = app.add_subcommand("devices", "List GigE Vision cameras and LiDAR capture interfaces");
  cmd->add_flag("--json", a->json, "print JSON");
  cmd->add_option("--probe", a->probe, "also ask this camera address directly (repeatable)");
  cmd->callback([a]() { guarded("devices", [&] { return runDevices(*a); }); });
});

}  // namespace
}  // namespace thermomap::cli
