#include "thermomap/io/frame_folder.h"

#include <tiffio.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "thermomap/io/pcap_reader.h"
#include "thermomap/io/thermal_image.h"

namespace fs = std::filesystem;

namespace thermomap {

const std::vector<std::string>& frameTimestampFileNames() {
  static const std::vector<std::string> names = {"timestamps.csv", "times.txt", "frames.csv"};
  return names;
}

std::string joinAlternatives(const std::vector<std::string>& items) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) s += i + 1 == items.size() ? " or " : ", ";
    s += items[i];
  }
  return s;
}

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool isImageFile(const fs::path& p) {
  const std::string ext = lower(p.extension().string());
  return ext == ".png" || ext == ".tif" || ext == ".tiff";
}

bool allDigits(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

// Natural order: digit runs compare by value, so 9.png < 10.png.
bool naturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit((unsigned char)a[i]) && std::isdigit((unsigned char)b[j])) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit((unsigned char)a[i2])) ++i2;
      while (j2 < b.size() && std::isdigit((unsigned char)b[j2])) ++j2;
      std::string da = a.substr(i, i2 - i), db = b.substr(j, j2 - j);
      da.erase(0, std::min(da.find_first_not_of('0'), da.size()));
      db.erase(0, std::min(db.find_first_not_of('0'), db.size()));
      if (da.size() != db.size()) return da.size() < db.size();
      if (da != db) return da < db;
      i = i2, j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  if ((a.size() - i) != (b.size() - j)) return (a.size() - i) < (b.size() - j);
  return a < b;
}

std::vector<std::string> listImages(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.' || !isImageFile(e.path())) continue;
    if (!e.is_regular_file(ec)) continue;
    names.push_back(name);
  }
  std::sort(names.begin(), names.end(), naturalLess);
  return names;
}

// ---------- image headers ----------

thread_local std::string g_tiff_error;
void tiffError(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  if (!g_tiff_error.empty()) g_tiff_error += "; ";
  if (module) g_tiff_error += std::string(module) + ": ";
  g_tiff_error += buf;
}

// Width and height of a 16-bit single-channel PNG or TIFF from its header; InputError otherwise.
void probe16(const std::string& path, int& width, int& height) {
  std::ifstream f(path, std::ios::binary);
  unsigned char h[33] = {};
  if (!f) throw InputError(path + ": cannot open");
  f.read(reinterpret_cast<char*>(h), sizeof h);
  const std::streamsize got = f.gcount();
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (got >= 8 && std::equal(kPng, kPng + 8, h)) {
    if (got < 33 || std::string(reinterpret_cast<char*>(h + 12), 4) != "IHDR")
      throw InputError(path + ": truncated PNG (no IHDR header)");
    auto be32 = [&](int o) { return (std::uint32_t(h[o]) << 24) | (std::uint32_t(h[o + 1]) << 16) | (std::uint32_t(h[o + 2]) << 8) | h[o + 3]; };
    width = int(be32(16));
    height = int(be32(20));
    const int depth = h[24], colour = h[25];
    if (depth != 16 || colour != 0) {
      static const char* kColour[] = {"greyscale", "?", "RGB", "palette", "grey+alpha", "?", "RGBA"};
      throw InputError(path + ": " + std::to_string(depth) + "-bit " + (colour <= 6 ? kColour[colour] : "?") +
                       " PNG; expected 16-bit greyscale raw thermal counts (an 8-bit or colour image has lost the "
                       "radiometry)");
    }
    if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
      throw InputError(path + ": implausible PNG size " + std::to_string(width) + "x" + std::to_string(height));
    return;
  }
  const bool tiff = got >= 4 && ((h[0] == 'I' && h[1] == 'I' && h[2] == 42 && h[3] == 0) ||
                                 (h[0] == 'M' && h[1] == 'M' && h[2] == 0 && h[3] == 42));
  if (!tiff) throw InputError(path + ": neither a PNG nor a TIFF (bad signature); expected a 16-bit thermal frame");
  g_tiff_error.clear();
  TIFFErrorHandler prev_e = TIFFSetErrorHandler(tiffError);
  TIFFErrorHandler prev_w = TIFFSetWarningHandler(nullptr);
  TIFF* t = TIFFOpen(path.c_str(), "r");
  TIFFSetErrorHandler(prev_e);
  TIFFSetWarningHandler(prev_w);
  if (!t) throw InputError(path + ": cannot open TIFF" + (g_tiff_error.empty() ? "" : ": " + g_tiff_error));
  std::uint32_t w = 0, hh = 0;
  std::uint16_t bps = 0, spp = 1;
  TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &w);
  TIFFGetField(t, TIFFTAG_IMAGELENGTH, &hh);
  TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bps);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFClose(t);
  if (bps != 16 || spp != 1)
    throw InputError(path + ": " + std::to_string(bps) + "-bit TIFF with " + std::to_string(spp) +
                     " samples per pixel; expected 16-bit single-channel raw thermal counts");
  width = int(w);
  height = int(hh);
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535)
    throw InputError(path + ": implausible TIFF size " + std::to_string(width) + "x" + std::to_string(height));
}

// ---------- times ----------

// Nanoseconds from "123456789" (ns) or seconds "1699999999.123456789" / "1.7e9" (exact for plain decimals).
bool parseTime(const std::string& v, bool seconds, std::int64_t& ns) {
  if (v.empty() || v[0] == '-' || v[0] == '+') return false;
  if (!seconds) {
    if (!allDigits(v)) return false;
    const auto r = std::from_chars(v.data(), v.data() + v.size(), ns);
    return r.ec == std::errc() && r.ptr == v.data() + v.size();
  }
  if (v.find_first_of("eE") != std::string::npos) {
    char* end = nullptr;
    const double s = std::strtod(v.c_str(), &end);
    if (end != v.c_str() + v.size() || !std::isfinite(s) || s < 0 || s > 9.2e9) return false;
    ns = std::llround(s * 1e9);
    return true;
  }
  const std::size_t dot = v.find('.');
  const std::string ip = v.substr(0, dot), fp = dot == std::string::npos ? "" : v.substr(dot + 1);
  if ((ip.empty() && fp.empty()) || (!ip.empty() && !allDigits(ip)) || (!fp.empty() && !allDigits(fp))) return false;
  std::int64_t whole = 0;
  if (!ip.empty()) {
    const auto r = std::from_chars(ip.data(), ip.data() + ip.size(), whole);
    if (r.ec != std::errc() || whole > 9'200'000'000LL) return false;
  }
  std::string frac = fp.substr(0, 9);
  frac.resize(9, '0');
  ns = whole * 1'000'000'000LL + std::stoll(frac);
  return true;
}

bool looksNumeric(const std::string& v) {
  std::int64_t dummy;
  return parseTime(v, false, dummy) || parseTime(v, true, dummy);
}

std::vector<std::string> splitRow(const std::string& line) {
  std::vector<std::string> out;
  if (line.find(',') != std::string::npos) {
    std::stringstream ss(line);
    std::string f;
    while (std::getline(ss, f, ',')) out.push_back(f);
    if (!line.empty() && line.back() == ',') out.emplace_back();
  } else {
    std::stringstream ss(line);
    std::string f;
    while (ss >> f) out.push_back(f);
  }
  for (auto& f : out) {
    const auto b = f.find_first_not_of(" \t\r\""), e = f.find_last_not_of(" \t\r\"");
    f = b == std::string::npos ? "" : f.substr(b, e - b + 1);
  }
  return out;
}

struct Row {
  std::size_t line = 0;
  std::vector<std::string> fields;
};

enum class Unit { Auto, Ns, S };

// Reads the timestamp file: the time of each image (by name).
std::map<std::string, std::pair<std::int64_t, std::size_t>> readTimestampFile(const std::string& path,
                                                                             const std::vector<std::string>& images) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open");
  std::vector<Row> rows;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto b = line.find_first_not_of(" \t\r");
    if (b == std::string::npos || line[b] == '#') continue;
    rows.push_back({n, splitRow(line)});
  }
  if (rows.empty()) throw InputError(path + ": empty; expected one row per frame (time, or file/index and time)");
  const std::string loc0 = path + ":" + std::to_string(rows[0].line);
  // Header: no field of the first row is a number.
  int file_col = -1, index_col = -1, time_col = -1;
  Unit unit = Unit::Auto;
  std::size_t first = 0;
  std::size_t ncols = rows[0].fields.size();
  bool file_or_index = false;  // headerless 'x,time': x is a file name or else an index
  if (std::none_of(rows[0].fields.begin(), rows[0].fields.end(), looksNumeric)) {
    first = 1;
    for (std::size_t c = 0; c < ncols; ++c) {
      const std::string h = lower(rows[0].fields[c]);
      if (h == "file" || h == "filename" || h == "file_name" || h == "name" || h == "image") file_col = int(c);
      else if (h == "index" || h == "idx" || h == "frame" || h == "i") index_col = int(c);
      else if (h == "stamp_ns" || h == "time_ns" || h == "timestamp_ns" || h == "t_ns" || h == "ns")
        time_col = int(c), unit = Unit::Ns;
      else if (h == "stamp_s" || h == "time_s" || h == "timestamp_s" || h == "t_s" || h == "seconds" || h == "s")
        time_col = int(c), unit = Unit::S;
      else if (h == "time" || h == "timestamp" || h == "stamp" || h == "t")
        time_col = int(c), unit = Unit::Auto;
    }
    if (time_col < 0)
      throw InputError(loc0 + ": header '" + rows[0].fields.back() +
                       "' names no time column; expected one of stamp_ns, time_ns, timestamp_ns (nanoseconds), "
                       "stamp_s, time_s, timestamp_s (seconds) or time, timestamp (unit by the values)");
    if (file_col < 0 && index_col < 0 && ncols != 1)
      throw InputError(loc0 + ": header names no file or index column (file, filename, name, index or frame)");
  } else if (ncols == 1) {
    time_col = 0;
  } else if (ncols == 2) {
    time_col = 1;
    file_col = 0;
    file_or_index = true;
  } else {
    throw InputError(loc0 + ": " + std::to_string(ncols) +
                     " fields and no header; expected 'time' or 'file_or_index,time' per row");
  }
  if (first == rows.size()) throw InputError(path + ": a header and no rows; expected one row per frame");
  if (unit == Unit::Auto) {
    unit = Unit::Ns;
    for (std::size_t r = first; r < rows.size(); ++r)
      if (int(rows[r].fields.size()) > time_col &&
          rows[r].fields[std::size_t(time_col)].find_first_of(".eE") != std::string::npos)
        unit = Unit::S;
  }
  std::map<std::string, std::size_t> image_pos;
  for (std::size_t i = 0; i < images.size(); ++i) image_pos[images[i]] = i;
  const std::size_t data_rows = rows.size() - first;
  if ((file_col < 0 && index_col < 0) && data_rows != images.size())
    throw InputError(path + ": " + std::to_string(data_rows) + " rows of times for " + std::to_string(images.size()) +
                     " image files; with a single time column the k-th row is the k-th image in name order, so the "
                     "counts must match");
  std::map<std::string, std::pair<std::int64_t, std::size_t>> out;  // name -> (stamp, line)
  for (std::size_t r = first; r < rows.size(); ++r) {
    const Row& row = rows[r];
    const std::string loc = path + ":" + std::to_string(row.line);
    if (row.fields.size() != ncols)
      throw InputError(loc + ": " + std::to_string(row.fields.size()) + " fields; expected " + std::to_string(ncols) +
                       " as in the first row");
    const std::string& tv = row.fields[std::size_t(time_col)];
    std::int64_t ns = 0;
    if (!parseTime(tv, unit == Unit::S, ns))
      throw InputError(loc + ": field " + std::to_string(time_col + 1) + " '" + tv + "': expected " +
                       (unit == Unit::S ? "a time in seconds (non-negative decimal, e.g. 1699999999.123456)"
                                        : "a time in nanoseconds (non-negative integer, e.g. 1699999999123456789)"));
    std::string name;
    if (file_col >= 0 && image_pos.count(row.fields[std::size_t(file_col)])) {
      name = row.fields[std::size_t(file_col)];
    } else if (file_col >= 0 && !file_or_index) {
      throw InputError(loc + ": field " + std::to_string(file_col + 1) + " '" + row.fields[std::size_t(file_col)] +
                       "': no such image file in " + fs::path(path).parent_path().string() +
                       "; expected the name of a frame file of the folder");
    } else {
      const int col = file_or_index ? file_col : index_col;
      if (col < 0) {
        name = images[r - first];
      } else {
        const std::string& v = row.fields[std::size_t(col)];
        if (!allDigits(v))
          throw InputError(loc + ": field " + std::to_string(col + 1) + " '" + v + "': no such image file in " +
                           fs::path(path).parent_path().string() + "; expected a frame file name or a 0-based index");
        const std::size_t k = std::size_t(std::stoull(v));
        if (k >= images.size())
          throw InputError(loc + ": field " + std::to_string(col + 1) + " index " + v + " out of range; the folder holds " +
                           std::to_string(images.size()) + " image files (indices 0.." +
                           std::to_string(images.size() - 1) + " in name order)");
        name = images[k];
      }
    }
    if (out.count(name))
      throw InputError(loc + ": " + name + " already has a time (line " + std::to_string(out[name].second) +
                       "); expected one row per frame");
    out[name] = {ns, row.line};
  }
  for (const auto& img : images)
    if (!out.count(img))
      throw InputError(path + ": no row for " + img + "; expected a time for every image file in the folder");
  return out;
}

}  // namespace

// ---------- FrameFolder ----------

struct FrameFolder::Impl {
  std::string dir;
  std::vector<FrameIndexEntry> frames;
  int width = 0, height = 0;
  std::string time_source;
};

FrameFolder::FrameFolder(const std::string& dir) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a folder of thermal frames");
  const std::vector<std::string> images = listImages(dir);
  if (images.empty())
    throw InputError(dir + ": no image files; expected 16-bit greyscale .png or 16-bit .tif/.tiff thermal frames");
  std::string ts_file;
  for (const auto& n : frameTimestampFileNames())
    if (fs::is_regular_file(fs::path(dir) / n, ec)) {
      ts_file = (fs::path(dir) / n).string();
      break;
    }
  std::vector<std::pair<std::int64_t, std::string>> stamped;
  std::map<std::int64_t, std::string> seen;
  if (!ts_file.empty()) {
    d.time_source = ts_file;
    const auto times = readTimestampFile(ts_file, images);
    std::map<std::int64_t, std::size_t> line_of;
    for (const auto& [name, t] : times) {
      if (line_of.count(t.first))
        throw InputError(ts_file + ":" + std::to_string(std::max(t.second, line_of[t.first])) + ": time " +
                         std::to_string(t.first) + " ns repeats line " +
                         std::to_string(std::min(t.second, line_of[t.first])) + "; expected a distinct time per frame");
      line_of[t.first] = t.second;
      stamped.emplace_back(t.first, name);
    }
  } else {
    d.time_source = "file names (nanoseconds)";
    for (const auto& name : images) {
      const std::string stem = fs::path(name).stem().string();
      std::int64_t ns = 0;
      if (!allDigits(stem) || stem.size() < 10 || !parseTime(stem, false, ns))
        throw InputError((fs::path(dir) / name).string() +
                         ": the file name is not a time in nanoseconds (digits only, at least 10, e.g. "
                         "1699999999123456789.png) and the folder has no " +
                         joinAlternatives(frameTimestampFileNames()) + " giving the frame times");
      if (seen.count(ns))
        throw InputError((fs::path(dir) / name).string() + ": time " + std::to_string(ns) + " ns repeats " + seen[ns] +
                         "; expected a distinct time per frame");
      seen[ns] = name;
      stamped.emplace_back(ns, name);
    }
  }
  std::sort(stamped.begin(), stamped.end());
  for (std::size_t i = 0; i < stamped.size(); ++i) {
    const std::string path = (fs::path(dir) / stamped[i].second).string();
    int w = 0, h = 0;
    probe16(path, w, h);
    if (i == 0) {
      d.width = w, d.height = h;
    } else if (w != d.width || h != d.height) {
      throw InputError(path + ": " + std::to_string(w) + "x" + std::to_string(h) + " pixels; expected " +
                       std::to_string(d.width) + "x" + std::to_string(d.height) + " as " +
                       d.frames.front().file + " (one camera, one size)");
    }
    d.frames.push_back({i, stamped[i].first, stamped[i].second});
  }
}

FrameFolder::~FrameFolder() = default;
const std::string& FrameFolder::dir() const { return impl_->dir; }
const std::vector<FrameIndexEntry>& FrameFolder::frames() const { return impl_->frames; }
int FrameFolder::width() const { return impl_->width; }
int FrameFolder::height() const { return impl_->height; }
const std::string& FrameFolder::timeSource() const { return impl_->time_source; }

ThermalFrame FrameFolder::readFrame(std::size_t i) const {
  const Impl& d = *impl_;
  if (i >= d.frames.size())
    throw InputError(d.dir + ": frame " + std::to_string(i) + " out of range (" + std::to_string(d.frames.size()) +
                     " frames)");
  const std::string path = (fs::path(d.dir) / d.frames[i].file).string();
  ThermalFrame f = readThermalImage(path);
  if (f.width != d.width || f.height != d.height)
    throw InputError(path + ": " + std::to_string(f.width) + "x" + std::to_string(f.height) + " pixels; expected " +
                     std::to_string(d.width) + "x" + std::to_string(d.height));
  f.stamp_ns = d.frames[i].stamp_ns;
  f.index = d.frames[i].index;
  return f;
}

// ---------- layout ----------

PcapFramesLayout locatePcapFrames(const std::string& pcap, const std::string& frames_dir,
                                  const std::string& calibration) {
  PcapFramesLayout l;
  l.pcap = pcap;
  const fs::path p(pcap);
  const fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!frames_dir.empty()) {
    l.frames_dirs_tried.push_back(frames_dir);
    l.frames_dir = frames_dir;
  } else {
    for (const fs::path& cand : {dir / p.stem(), dir / "thermal", dir / "frames"}) {
      l.frames_dirs_tried.push_back(cand.string() + "/");
      if (!fs::is_directory(cand, ec)) continue;
      if (listImages(cand).empty()) {
        l.notes.push_back(cand.string() + ": holds no .png/.tif/.tiff files, not used as the frames folder");
        continue;
      }
      l.frames_dir = cand.string();
      break;
    }
  }
  if (!calibration.empty()) {
    l.calibrations_tried.push_back(calibration);
    l.calibration = calibration;
    return l;
  }
  std::vector<fs::path> cands;
  if (!l.frames_dir.empty()) cands.push_back(fs::path(l.frames_dir) / "calibration.yaml");
  cands.push_back(fs::path(pcap + ".calibration.yaml"));
  cands.push_back(dir / (p.stem().string() + ".calibration.yaml"));
  cands.push_back(dir / "calibration.yaml");
  for (const auto& c : cands) {
    l.calibrations_tried.push_back(c.string());
    if (l.calibration.empty() && fs::is_regular_file(c, ec)) l.calibration = c.string();
  }
  return l;
}

// ---------- merged stream ----------

struct PcapFramesReader::Impl {
  FrameFolder frames;
  std::unique_ptr<PcapLidarReader> pcap;
  std::shared_ptr<LidarScan> next_scan;
  std::size_t frame_i = 0;
  std::int64_t offset_ns = 0;
  explicit Impl(const std::string& dir) : frames(dir) {}
  void advance() {
    next_scan.reset();
    if (!pcap) return;
    auto s = std::make_shared<LidarScan>();
    if (pcap->nextScan(*s)) next_scan = s;
    else pcap.reset();
  }
};

PcapFramesReader::PcapFramesReader(const std::string& pcap, const std::string& frames_dir, double time_offset_s)
    : impl_(std::make_unique<Impl>(frames_dir)) {
  impl_->offset_ns = std::int64_t(std::llround(time_offset_s * 1e9));
  impl_->pcap = std::make_unique<PcapLidarReader>(pcap);
  impl_->advance();
}

PcapFramesReader::~PcapFramesReader() = default;
const FrameFolder& PcapFramesReader::frames() const { return impl_->frames; }

bool PcapFramesReader::next(ThermalFramePtr& frame, LidarScanPtr& scan) {
  Impl& d = *impl_;
  frame.reset();
  scan.reset();
  const bool have_frame = d.frame_i < d.frames.frames().size();
  if (!have_frame && !d.next_scan) return false;
  const std::int64_t frame_t = have_frame ? d.frames.frames()[d.frame_i].stamp_ns : INT64_MAX;
  const std::int64_t scan_t = d.next_scan ? d.next_scan->end_stamp_ns - d.offset_ns : INT64_MAX;
  if (d.next_scan && scan_t <= frame_t) {
    scan = std::move(d.next_scan);
    d.advance();
  } else {
    frame = std::make_shared<ThermalFrame>(d.frames.readFrame(d.frame_i++));
  }
  return true;
}

}  // namespace thermomap
