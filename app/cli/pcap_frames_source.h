#pragma once
// `thermomap-cli run --pcap F --frames DIR [--calib FILE]`: a bare Velodyne pcap with its folder of 16-bit
// frames (core/io frame_folder.h, docs/session-format.md) as the engine's SensorSource.
#include <memory>
#include <string>

#include "thermomap/engine/sensor_source.h"

namespace thermomap::cli {

// The calibration is `calib`, else found as locatePcapFrames() says; InputError naming the files looked for.
std::unique_ptr<SensorSource> openPcapFramesSource(const std::string& pcap, const std::string& frames_dir,
                                                   const std::string& calib);

}  // namespace thermomap::cli
