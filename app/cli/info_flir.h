#pragma once
// `thermomap-cli info` for FLIR files (.fff, .seq, .csq, radiometric JPEG; cmd_info.cpp dispatches here):
// kind, frames, size, raw coding, camera, Planck constants and object parameters, the time span, and the
// first frame's raw and temperature statistics from the file's own constants. Throws InputError naming the
// file and the offset or segment when the file is not readable.
#include <nlohmann/json.hpp>
#include <string>

namespace thermomap::cli {

nlohmann::ordered_json describeFlirFile(const std::string& path);

}  // namespace thermomap::cli
