// thermomap-cli scan PCAP --index K --out FILE: one LiDAR rotation as .ply (binary), .pcd (binary) or .csv,
// with per-point intensity, ring and time (seconds since the scan's first firing).
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>

#include "commands.h"
#include "thermomap/io/pcap_reader.h"

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "binary PLY/PCD writing assumes a little-endian host"
#endif

namespace thermomap::cli {

namespace {

struct ScanArgs {
  std::string pcap;
  std::int64_t index = 0;
  std::string out;
  std::string model;
  int data_port = kVelodyneDataPort;
  bool capture_clock = false;
};

std::string lowerExtension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  for (auto& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

// Writes to FILE.partial and renames at the end, so a failed export leaves nothing under the target name.
class OutFile {
 public:
  explicit OutFile(const std::string& path) : path_(path), tmp_(path + ".partial") {
    f_ = std::fopen(tmp_.c_str(), "wb");
    if (!f_) throw InputError(path + ": cannot create output file: " + std::strerror(errno));
  }
  ~OutFile() {
    if (f_) {
      std::fclose(f_);
      std::remove(tmp_.c_str());
    }
  }
  void write(const void* p, std::size_t n) {
    if (n && std::fwrite(p, 1, n, f_) != n) throw InputError(path_ + ": write failed: " + std::strerror(errno));
  }
  void print(const std::string& s) { write(s.data(), s.size()); }
  template <typename T>
  void put(T v) {  // host order; the supported platforms are little endian
    write(&v, sizeof v);
  }
  void commit() {
    const bool ok = std::fclose(f_) == 0;
    f_ = nullptr;
    if (!ok || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
      std::remove(tmp_.c_str());
      throw InputError(path_ + ": cannot finish writing: " + std::strerror(errno));
    }
  }

 private:
  std::string path_, tmp_;
  std::FILE* f_ = nullptr;
};

float pointTime(const LidarScan& scan, const LidarPoint& p) { return float(double(p.stamp_ns - scan.stamp_ns) * 1e-9); }

void writePly(const std::string& path, const LidarScan& scan, const std::string& source) {
  OutFile f(path);
  f.print("ply\nformat binary_little_endian 1.0\n");
  f.print("comment ThermoMap scan " + std::to_string(scan.index) + " of " + source + "\n");
  f.print("comment sensor " + scan.sensor + ", stamp_ns " + std::to_string(scan.stamp_ns) +
          ", time = seconds since stamp_ns\n");
  f.print("element vertex " + std::to_string(scan.points.size()) + "\n");
  f.print("property float x\nproperty float y\nproperty float z\nproperty float intensity\n");
  f.print("property ushort ring\nproperty float time\nend_header\n");
  for (const auto& p : scan.points) {
    f.put(p.x), f.put(p.y), f.put(p.z), f.put(p.intensity), f.put(std::uint16_t(p.ring)), f.put(pointTime(scan, p));
  }
  f.commit();
}

void writePcd(const std::string& path, const LidarScan& scan) {
  OutFile f(path);
  const std::string n = std::to_string(scan.points.size());
  f.print("# .PCD v0.7 - ThermoMap scan " + std::to_string(scan.index) + " (" + scan.sensor + "), stamp_ns " +
          std::to_string(scan.stamp_ns) + "\n");
  f.print("VERSION 0.7\nFIELDS x y z intensity ring time\nSIZE 4 4 4 4 2 4\nTYPE F F F F U F\n");
  f.print("COUNT 1 1 1 1 1 1\nWIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\nDATA binary\n");
  for (const auto& p : scan.points) {
    f.put(p.x), f.put(p.y), f.put(p.z), f.put(p.intensity), f.put(std::uint16_t(p.ring)), f.put(pointTime(scan, p));
  }
  f.commit();
}

void writeCsv(const std::string& path, const LidarScan& scan) {
  OutFile f(path);
  f.print("x,y,z,intensity,ring,time,range_m,azimuth_deg,return_index,stamp_ns\n");
  char line[256];
  for (const auto& p : scan.points) {
    std::snprintf(line, sizeof line, "%.5f,%.5f,%.5f,%.0f,%u,%.9f,%.4f,%.4f,%u,%lld\n", p.x, p.y, p.z, p.intensity,
                  unsigned(p.ring), double(pointTime(scan, p)), p.range_m, p.azimuth_deg, unsigned(p.return_index),
                  static_cast<long long>(p.stamp_ns));
    f.print(line);
  }
  f.commit();
}

int runScan(const ScanArgs& a) {
  const std::string ext = lowerExtension(a.out);
  if (ext != ".ply" && ext != ".pcd" && ext != ".csv") {
    std::cerr << "thermomap-cli scan: --out " << a.out << ": unknown extension '" << ext
              << "', expected .ply, .pcd or .csv\n";
    return kUsage;
  }
  if (a.index < 0) {
    std::cerr << "thermomap-cli scan: --index must be >= 0\n";
    return kUsage;
  }
  PcapReadOptions o;
  o.data_port = a.data_port;
  o.anchor_to_capture_clock = a.capture_clock;
  if (!a.model.empty()) o.force_model = parseVelodyneModel(a.model);
  PcapLidarReader reader(a.pcap, o);
  LidarScan scan;
  bool found = false;
  while (reader.nextScan(scan)) {
    if (std::int64_t(scan.index) == a.index) {
      found = true;
      break;
    }
  }
  if (!found) {
    // Reads the rest and throws InputError when the file held no LiDAR data at all.
    const PcapSummary s = summarize(reader);
    std::cerr << "thermomap-cli scan: " << a.pcap << " has " << s.scans << " scans (rotations closed by an azimuth wrap"
              << (s.scans ? ", indices 0.." + std::to_string(s.scans - 1) : std::string()) << "); there is no scan "
              << a.index << "\n";
    return kUsage;
  }
  if (ext == ".ply") writePly(a.out, scan, std::filesystem::path(a.pcap).filename().string());
  else if (ext == ".pcd") writePcd(a.out, scan);
  else writeCsv(a.out, scan);
  std::cout << "wrote scan " << scan.index << " (" << scan.sensor << ", " << scan.points.size() << " points, "
            << double(scan.end_stamp_ns - scan.stamp_ns) * 1e-6 << " ms) to " << a.out << "\n";
  for (const auto& w : reader.warnings()) std::cerr << "thermomap-cli scan: warning: " << w << "\n";
  return kOk;
}

const CommandRegistrar kScan(20, [](CLI::App& app) {
  auto args = std::make_shared<ScanArgs>();
  CLI::App* sub = app.add_subcommand("scan", "Export one LiDAR rotation of a pcap as .ply, .pcd or .csv");
  sub->add_option("pcap", args->pcap, "Velodyne pcap recording")->required();
  sub->add_option("--index,-k", args->index, "Scan index (0 = first rotation, which may be partial)")->required();
  sub->add_option("--out,-o", args->out, "Output file: .ply (binary), .pcd (binary) or .csv")->required();
  sub->add_option("--model", args->model, "Decode as this model whatever the factory byte says (VLP-16, VLP-32C, HDL-32E)")
      ->check(CLI::Validator(
          [](std::string& s) -> std::string {
            return parseVelodyneModel(s) ? std::string() : "unknown LiDAR model '" + s + "'";
          },
          "MODEL", "velodyne model"));
  sub->add_option("--data-port", args->data_port, "UDP port of LiDAR data packets")
      ->capture_default_str()
      ->check(CLI::Range(1, 65535));
  sub->add_flag("--capture-clock", args->capture_clock, "Anchor LiDAR times to the capture clock");
  sub->callback([args] { guarded("scan", [args] { return runScan(*args); }); });
});

}  // namespace

}  // namespace thermomap::cli
