#include "thermomap/inspect/image_tools.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace thermomap::inspect {

const char* imageToolKindName(ImageToolKind k) {
  switch (k) {
    case ImageToolKind::Spot: return "spot";
    case ImageToolKind::Box: return "box";
    case ImageToolKind::Polygon: return "polygon";
    case ImageToolKind::Line: return "line";
  }
  return "?";
}

ImageTool ImageTool::spot(double x, double y, int size_px) {
  ImageTool t;
  t.kind = ImageToolKind::Spot;
  t.points = {{x, y}};
  t.spot_size_px = size_px;
  return t;
}

ImageTool ImageTool::box(int x, int y, int w, int h) {
  ImageTool t;
  t.kind = ImageToolKind::Box;
  t.points = {{double(x), double(y)}, {double(x + w - 1), double(y + h - 1)}};
  return t;
}

ImageTool ImageTool::polygon(std::vector<ImagePoint> vertices) {
  ImageTool t;
  t.kind = ImageToolKind::Polygon;
  t.points = std::move(vertices);
  return t;
}

ImageTool ImageTool::line(ImagePoint a, ImagePoint b) {
  ImageTool t;
  t.kind = ImageToolKind::Line;
  t.points = {a, b};
  return t;
}

void ImageTool::translate(double dx, double dy) {
  for (auto& p : points) {
    p.x += dx;
    p.y += dy;
  }
}

namespace {

void validate(const ImageTool& t) {
  const std::string name = imageToolKindName(t.kind);
  const std::size_t need = t.kind == ImageToolKind::Spot ? 1 : t.kind == ImageToolKind::Polygon ? 3 : 2;
  if (t.points.size() < need || (t.kind != ImageToolKind::Polygon && t.points.size() != need))
    throw InputError(name + " tool: " + std::to_string(t.points.size()) + " points, expected " +
                     (t.kind == ImageToolKind::Polygon ? "at least 3" : std::to_string(need)));
  for (const auto& p : t.points)
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) throw InputError(name + " tool: a point is not finite");
  if (t.kind == ImageToolKind::Box && (t.points[1].x < t.points[0].x || t.points[1].y < t.points[0].y))
    throw InputError(name + " tool: width and height must be at least 1 pixel");
  if (t.kind == ImageToolKind::Spot && (t.spot_size_px < 1 || t.spot_size_px % 2 == 0))
    throw InputError(name + " tool: size " + std::to_string(t.spot_size_px) + " px, expected an odd number >= 1");
  if (t.object.emissivity && !(*t.object.emissivity > 0.0 && *t.object.emissivity <= 1.0))
    throw InputError(name + " tool: emissivity " + std::to_string(*t.object.emissivity) + ", expected (0, 1]");
  if (t.object.reflected_temp_k && !(*t.object.reflected_temp_k > 0.0))
    throw InputError(name + " tool: reflected temperature " + std::to_string(*t.object.reflected_temp_k) +
                     " K, expected > 0");
}

// Even-odd rule on the pixel centre.
bool insidePolygon(const std::vector<ImagePoint>& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const ImagePoint& a = poly[i];
    const ImagePoint& b = poly[j];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

// Line samples: n = round(length) + 1 (at least 2) evenly spaced points from a to b.
int lineSamples(const ImagePoint& a, const ImagePoint& b) {
  return std::max(2, int(std::lround(std::hypot(b.x - a.x, b.y - a.y))) + 1);
}

}  // namespace

std::vector<std::size_t> toolPixels(const ImageTool& tool, int width, int height) {
  validate(tool);
  std::vector<std::size_t> out;
  auto add = [&](long x, long y) {
    if (x >= 0 && y >= 0 && x < width && y < height) out.push_back(std::size_t(y) * std::size_t(width) + std::size_t(x));
  };
  switch (tool.kind) {
    case ImageToolKind::Spot: {
      const long cx = long(std::floor(tool.points[0].x)), cy = long(std::floor(tool.points[0].y));
      const long half = tool.spot_size_px / 2;
      for (long y = cy - half; y <= cy + half; ++y)
        for (long x = cx - half; x <= cx + half; ++x) add(x, y);
      break;
    }
    case ImageToolKind::Box: {
      const long x0 = std::max(0L, long(std::floor(tool.points[0].x)));
      const long y0 = std::max(0L, long(std::floor(tool.points[0].y)));
      const long x1 = std::min(long(width) - 1, long(std::floor(tool.points[1].x)));
      const long y1 = std::min(long(height) - 1, long(std::floor(tool.points[1].y)));
      for (long y = y0; y <= y1; ++y)
        for (long x = x0; x <= x1; ++x) add(x, y);
      break;
    }
    case ImageToolKind::Polygon: {
      double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
      for (const auto& p : tool.points) {
        xmin = std::min(xmin, p.x);
        xmax = std::max(xmax, p.x);
        ymin = std::min(ymin, p.y);
        ymax = std::max(ymax, p.y);
      }
      const long x0 = std::max(0L, long(std::floor(xmin))), x1 = std::min(long(width) - 1, long(std::ceil(xmax)));
      const long y0 = std::max(0L, long(std::floor(ymin))), y1 = std::min(long(height) - 1, long(std::ceil(ymax)));
      for (long y = y0; y <= y1; ++y)
        for (long x = x0; x <= x1; ++x)
          if (insidePolygon(tool.points, double(x) + 0.5, double(y) + 0.5)) add(x, y);
      break;
    }
    case ImageToolKind::Line: {
      const ImagePoint a = tool.points[0], b = tool.points[1];
      const int n = lineSamples(a, b);
      for (int i = 0; i < n; ++i) {
        const double t = double(i) / (n - 1);
        add(long(std::floor(a.x + (b.x - a.x) * t)), long(std::floor(a.y + (b.y - a.y) * t)));
      }
      break;
    }
  }
  return out;
}

void toolKelvin(const Radiometry& camera, const ToolObject& object, const std::uint16_t* counts, float* kelvin,
                std::size_t n) {
  if (!object.any()) {
    camera.countsToKelvin(counts, kelvin, n);
    return;
  }
  if (camera.mode == Radiometry::Mode::Planck) {
    Radiometry r = camera;  // the camera's own raw-space correction, with this tool's parameters
    if (object.emissivity) r.emissivity = *object.emissivity;
    if (object.reflected_temp_k) r.reflected_temp_k = *object.reflected_temp_k;
    r.countsToKelvin(counts, kelvin, n);
    return;
  }
  camera.countsToKelvin(counts, kelvin, n);
  ObjectParameters o;
  o.emissivity = object.emissivity.value_or(1.0);
  o.reflected_temp_k = object.reflected_temp_k.value_or(o.reflected_temp_k);
  if (!o.active()) return;
  for (std::size_t i = 0; i < n; ++i) kelvin[i] = float(o.objectKelvin(kelvin[i]));
}

ToolReading measureTool(const ThermalFrame& frame, const Radiometry& camera, const ImageTool& tool) {
  if (frame.empty() || frame.width <= 0 || frame.height <= 0) throw InputError("measure: empty thermal frame");
  const std::vector<std::size_t> px = toolPixels(tool, frame.width, frame.height);
  std::vector<std::uint16_t> counts(px.size());
  for (std::size_t i = 0; i < px.size(); ++i) counts[i] = frame.counts[px[i]];
  std::vector<float> k(px.size());
  toolKelvin(camera, tool.object, counts.data(), k.data(), k.size());

  ToolReading r;
  ToolStats& s = r.stats;
  double sum = 0, lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto centre = [&frame](std::size_t i) {
    return ImagePoint{double(i % std::size_t(frame.width)) + 0.5, double(i / std::size_t(frame.width)) + 0.5};
  };
  for (std::size_t i = 0; i < px.size(); ++i) {
    const double v = k[i];
    if (!std::isfinite(v)) continue;
    sum += v;
    ++s.pixels;
    if (v < lo) {
      lo = v;
      s.min_at = centre(px[i]);
    }
    if (v > hi) {
      hi = v;
      s.max_at = centre(px[i]);
    }
  }
  if (s.pixels > 0) {
    s.min_k = lo;
    s.max_k = hi;
    s.mean_k = sum / s.pixels;
  } else {
    s.min_k = s.max_k = s.mean_k = std::numeric_limits<double>::quiet_NaN();
  }
  if (tool.kind == ImageToolKind::Line) {
    const ImagePoint a = tool.points[0], b = tool.points[1];
    const int n = lineSamples(a, b);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    std::size_t j = 0;  // px holds the samples inside the frame, in order
    for (int i = 0; i < n; ++i) {
      const double t = double(i) / (n - 1);
      const long x = long(std::floor(a.x + (b.x - a.x) * t)), y = long(std::floor(a.y + (b.y - a.y) * t));
      r.profile.distance_px.push_back(len * t);
      r.profile.at.push_back({double(x) + 0.5, double(y) + 0.5});
      if (x >= 0 && y >= 0 && x < frame.width && y < frame.height) {
        r.profile.temp_k.push_back(k[j++]);
      } else {
        r.profile.temp_k.push_back(std::numeric_limits<double>::quiet_NaN());
      }
    }
  }
  return r;
}

double deltaTK(const ToolReading& a, const ToolReading& b) { return a.stats.mean_k - b.stats.mean_k; }

std::vector<int> temperatureHistogram(const float* temp_k, std::size_t n, double lo_k, double hi_k, int bins) {
  std::vector<int> h(std::size_t(std::max(1, bins)), 0);
  if (!(hi_k > lo_k)) return h;
  const double scale = double(h.size()) / (hi_k - lo_k);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = temp_k[i];
    if (!(v >= lo_k && v <= hi_k)) continue;  // also NaN
    const std::size_t b = std::min(h.size() - 1, std::size_t((v - lo_k) * scale));
    ++h[b];
  }
  return h;
}

ImageTool parseImageTool(ImageToolKind kind, std::string_view text, const std::string& what) {
  std::vector<double> v;
  std::string item;
  std::stringstream ss{std::string(text)};
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw InputError(what + " '" + std::string(text) + "': '" + item + "' is not a number");
    }
  }
  auto bad = [&](const char* expected) {
    return InputError(what + " '" + std::string(text) + "': " + std::to_string(v.size()) + " numbers, expected " +
                      expected);
  };
  ImageTool t;
  switch (kind) {
    case ImageToolKind::Spot:
      if (v.size() != 2 && v.size() != 3) throw bad("x,y[,size]");
      t = ImageTool::spot(v[0] + 0.5, v[1] + 0.5, v.size() == 3 ? int(v[2]) : 3);  // pixel indices -> centre
      break;
    case ImageToolKind::Box:
      if (v.size() != 4) throw bad("x,y,w,h");
      if (v[2] < 1 || v[3] < 1) throw InputError(what + " '" + std::string(text) + "': w and h must be >= 1");
      t = ImageTool::box(int(v[0]), int(v[1]), int(v[2]), int(v[3]));
      break;
    case ImageToolKind::Polygon: {
      if (v.size() < 6 || v.size() % 2) throw bad("x1,y1,x2,y2,x3,y3[,...]");
      std::vector<ImagePoint> pts;
      for (std::size_t i = 0; i < v.size(); i += 2) pts.push_back({v[i], v[i + 1]});
      t = ImageTool::polygon(std::move(pts));
      break;
    }
    case ImageToolKind::Line:
      if (v.size() != 4) throw bad("x1,y1,x2,y2");
      t = ImageTool::line({v[0] + 0.5, v[1] + 0.5}, {v[2] + 0.5, v[3] + 0.5});  // through pixel centres
      break;
  }
  try {
    validate(t);
  } catch (const InputError& e) {
    throw InputError(what + " '" + std::string(text) + "': " + e.what());
  }
  return t;
}

}  // namespace thermomap::inspect
