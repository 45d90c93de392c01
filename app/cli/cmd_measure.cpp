// thermomap-cli measure INPUT [--frame N] [--spot X,Y[,SIZE]]... [--box X,Y,W,H]... [--polygon X1,Y1,...]...
// [--line X1,Y1,X2,Y2]... [--delta A,B]... [--kelvin-per-count K [--offset-k O]] [--json]: the thermal view's
// measurement tools on one frame of a session folder, a FLIR file or a 16-bit PNG / TIFF (same numbers as the
// GUI: both call thermomap/inspect/image_tools.h). A tool may end in "@e=E" and/or "@tr=C" (its emissivity
// and reflected apparent temperature in deg C). Tools are numbered 1.. in the order spots, boxes, polygons,
// lines; --delta A,B prints A's mean minus B's.
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "commands.h"
#include "thermomap/inspect/image_tools.h"
#include "thermomap/io/flir_file.h"
#include "thermomap/io/session.h"
#include "thermomap/io/thermal_image.h"

namespace thermomap::cli {
namespace {

namespace fs = std::filesystem;
using namespace thermomap::inspect;

struct MeasureArgs {
  std::string input;
  std::size_t frame = 0;
  std::vector<std::string> spots, boxes, polygons, lines, deltas;
  std::optional<double> kelvin_per_count;
  double offset_k = 0;
  bool json = false;
};

struct Input {
  ThermalFrame frame;
  Radiometry radiometry;
  std::string source;
};

Input readInput(const MeasureArgs& a) {
  Input in;
  std::error_code ec;
  if (!fs::exists(a.input, ec)) throw InputError(a.input + ": no such file or folder");
  auto frameRange = [&](std::size_t n) {
    if (a.frame >= n)
      throw InputError(a.input + ": --frame " + std::to_string(a.frame) + " but it has " + std::to_string(n) +
                       " frames");
  };
  if (fs::is_directory(a.input, ec)) {
    const SessionReader s(a.input);
    frameRange(s.frames().size());
    in.frame = s.readFrame(a.frame);
    in.radiometry = s.calibration().radiometry;
    in.source = "session";
  } else if (sniffFlirFile(a.input) != FlirFileKind::None) {
    FlirRecording rec = readFlirFile(a.input);
    frameRange(rec.frames.size());
    const FlirFrame& f = rec.frames[a.frame];
    if (!f.has_camera_info && !a.kelvin_per_count)
      throw InputError(a.input + ": no camera-info record (Planck constants): give --kelvin-per-count");
    in.frame = f.raw;
    in.radiometry = f.radiometry();
    in.source = std::string("flir-") + flirFileKindName(rec.kind);
  } else {
    frameRange(1);
    in.frame = readThermalImage(a.input);
    if (!a.kelvin_per_count)
      throw InputError(a.input + ": a plain 16-bit image carries no radiometry: give --kelvin-per-count (and --offset-k)");
    in.source = "image";
  }
  if (a.kelvin_per_count) {
    in.radiometry = Radiometry{};
    in.radiometry.mode = Radiometry::Mode::TemperatureLinear;
    in.radiometry.kelvin_per_count = *a.kelvin_per_count;
    in.radiometry.offset_k = a.offset_k;
  }
  return in;
}

// "GEOMETRY[@e=E][@tr=C]"
ImageTool parseTool(ImageToolKind kind, const std::string& text) {
  const std::string opt = std::string("--") + imageToolKindName(kind);
  const auto at = text.find('@');
  ImageTool t = parseImageTool(kind, std::string_view(text).substr(0, at), opt);
  std::size_t pos = at;
  while (pos != std::string::npos) {
    const std::size_t next = text.find('@', pos + 1);
    const std::string item = text.substr(pos + 1, next == std::string::npos ? std::string::npos : next - pos - 1);
    const auto eq = item.find('=');
    const std::string key = item.substr(0, eq);
    double v = NAN;
    try {
      v = std::stod(item.substr(eq == std::string::npos ? item.size() : eq + 1));
    } catch (const std::exception&) {
      throw InputError(opt + " '" + text + "': '" + item + "' is not KEY=NUMBER (e=EMISSIVITY, tr=REFLECTED_C)");
    }
    if (key == "e")
      t.object.emissivity = v;
    else if (key == "tr")
      t.object.reflected_temp_k = v + kZeroCelsiusK;
    else
      throw InputError(opt + " '" + text + "': unknown '" + key + "' (e=EMISSIVITY, tr=REFLECTED_C)");
    pos = next;
  }
  return t;
}

double c(double k) { return k - kZeroCelsiusK; }
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

int measureCommand(const MeasureArgs& a) {
  std::vector<ImageTool> tools;
  for (const auto& [kind, list] : {std::pair{ImageToolKind::Spot, &a.spots}, {ImageToolKind::Box, &a.boxes},
                                   {ImageToolKind::Polygon, &a.polygons}, {ImageToolKind::Line, &a.lines}})
    for (const auto& s : *list) tools.push_back(parseTool(kind, s));
  if (tools.empty()) throw InputError("measure: no tool given (--spot, --box, --polygon or --line)");
  std::vector<std::pair<int, int>> deltas;
  for (const auto& d : a.deltas) {
    int i = 0, j = 0;
    char comma = 0;
    std::istringstream ss(d);
    if (!(ss >> i >> comma >> j) || comma != ',' || i < 1 || j < 1 || i > int(tools.size()) || j > int(tools.size()))
      throw InputError("--delta '" + d + "': expected A,B with tool numbers 1.." + std::to_string(tools.size()));
    deltas.emplace_back(i, j);
  }
  const Input in = readInput(a);
  std::vector<ToolReading> readings;
  for (std::size_t i = 0; i < tools.size(); ++i) {
    readings.push_back(measureTool(in.frame, in.radiometry, tools[i]));
    if (readings.back().stats.pixels == 0)
      std::cerr << "thermomap-cli measure: tool " << i + 1 << " (" << imageToolKindName(tools[i].kind)
                << ") has no temperature: outside the " << in.frame.width << "x" << in.frame.height << " frame?\n";
  }

  nlohmann::ordered_json j;
  j["input"] = a.input;
  j["source"] = in.source;
  j["frame"] = a.frame;
  j["width"] = in.frame.width;
  j["height"] = in.frame.height;
  j["radiometry"] = in.radiometry.mode == Radiometry::Mode::Planck ? "planck" : "temperature-linear";
  auto& jt = j["tools"] = nlohmann::json::array();
  for (std::size_t i = 0; i < tools.size(); ++i) {
    const ToolStats& s = readings[i].stats;
    nlohmann::ordered_json t;
    t["id"] = i + 1;
    t["kind"] = imageToolKindName(tools[i].kind);
    auto& pts = t["points"] = nlohmann::json::array();
    for (const auto& p : tools[i].points) pts.push_back({p.x, p.y});
    t["emissivity"] = tools[i].object.emissivity ? num(*tools[i].object.emissivity)
                      : in.radiometry.mode == Radiometry::Mode::Planck ? num(in.radiometry.emissivity)
                                                                          : num(1.0);
    if (tools[i].object.reflected_temp_k) t["reflected_c"] = c(*tools[i].object.reflected_temp_k);
    t["pixels"] = s.pixels;
    t["min_c"] = num(c(s.min_k));
    t["max_c"] = num(c(s.max_k));
    t["mean_c"] = num(c(s.mean_k));
    t["min_at"] = {s.min_at.x, s.min_at.y};
    t["max_at"] = {s.max_at.x, s.max_at.y};
    if (tools[i].kind == ImageToolKind::Line) {
      auto& prof = t["profile"] = nlohmann::json::array();
      const LineProfile& p = readings[i].profile;
      for (std::size_t k = 0; k < p.temp_k.size(); ++k)
        prof.push_back({{"d_px", p.distance_px[k]}, {"x", p.at[k].x}, {"y", p.at[k].y}, {"c", num(c(p.temp_k[k]))}});
    }
    jt.push_back(t);
  }
  auto& jd = j["delta_t"] = nlohmann::json::array();
  for (auto [x, y] : deltas)
    jd.push_back({{"a", x}, {"b", y}, {"delta_k", num(deltaTK(readings[x - 1], readings[y - 1]))}});

  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return kOk;
  }
  std::cout << a.input << " frame " << a.frame << " (" << in.frame.width << "x" << in.frame.height << ", "
            << j["radiometry"].get<std::string>() << ")\n";
  std::cout.setf(std::ios::fixed);
  std::cout.precision(2);
  for (std::size_t i = 0; i < tools.size(); ++i) {
    const ToolStats& s = readings[i].stats;
    std::cout << i + 1 << " " << imageToolKindName(tools[i].kind) << "  " << s.pixels << " px  min " << c(s.min_k)
              << "  max " << c(s.max_k) << "  mean " << c(s.mean_k) << " C\n";
  }
  for (auto [x, y] : deltas)
    std::cout << "dT " << x << "-" << y << " " << deltaTK(readings[x - 1], readings[y - 1]) << " K\n";
  return kOk;
}

CommandRegistrar reg_measure(75, [](CLI::App& app) {
  auto a = std::make_shared<MeasureArgs>();
  auto* cmd = app.add_subcommand("measure",
                                 "Spot, box, polygon and line (profile) temperatures on one frame, as the thermal view's tools");
  cmd->add_option("input", a->input, "session folder, FLIR file (.fff/.seq/.csq/.jpg) or 16-bit PNG/TIFF")->required();
  cmd->add_option("--frame", a->frame, "frame index (0-based)");
  cmd->add_option("--spot", a->spots, "X,Y[,SIZE] pixel (SIZE odd, default 3: a 3x3 spot)[@e=E][@tr=C]");
  cmd->add_option("--box", a->boxes, "X,Y,W,H pixels[@e=E][@tr=C]");
  cmd->add_option("--polygon", a->polygons, "X1,Y1,X2,Y2,X3,Y3[,...] image coordinates[@e=E][@tr=C]");
  cmd->add_option("--line", a->lines, "X1,Y1,X2,Y2 pixels: the temperature profile[@e=E][@tr=C]");
  cmd->add_option("--delta", a->deltas, "A,B: delta T = mean of tool A - mean of tool B (tools numbered 1..)");
  cmd->add_option("--kelvin-per-count", a->kelvin_per_count,
                  "temperature-linear radiometry (a plain image, or to override the file's)");
  cmd->add_option("--offset-k", a->offset_k, "temperature-linear offset: T_K = counts * K + O");
  cmd->add_flag("--json", a->json, "print the readings as JSON");
  cmd->callback([a]() { guarded("measure", [&] { return measureCommand(*a); }); });
});

}  // namespace
}  // namespace thermomap::cli
