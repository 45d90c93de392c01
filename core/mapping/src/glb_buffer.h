#pragma once
// The binary buffer, buffer views and accessors of a glTF 2.0 binary (.glb), and the file's two chunks: shared
// by the vertex-coloured and the textured mesh writers (private to tm_mapping).
#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "atomic_file.h"

namespace thermomap::detail {

class GlbBuffer {
 public:
  static constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

  // n bytes at the next 4-byte boundary, as a buffer view (target 0: none, e.g. an image).
  int addView(const void* p, std::size_t n, int target) {
    align4();
    const std::size_t offset = bin_.size();
    const auto* b = static_cast<const std::uint8_t*>(p);
    bin_.insert(bin_.end(), b, b + n);
    nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", n}};
    if (target) v["target"] = target;
    views_.push_back(v);
    return int(views_.size() - 1);
  }
  // An accessor over `count` elements of `type` ("VEC3", "SCALAR", ...) of `component` (5126 float, 5125 uint,
  // 5121 ubyte) stored as one view; `extra` adds fields such as min/max or normalized.
  int addAccessor(const void* p, std::size_t bytes, int target, int component, std::size_t count,
                  const char* type, const nlohmann::json& extra = nlohmann::json::object()) {
    nlohmann::json a = {{"bufferView", addView(p, bytes, target)}, {"componentType", component}, {"count", count},
                        {"type", type}};
    a.update(extra);
    accessors_.push_back(a);
    return int(accessors_.size() - 1);
  }
  // POSITION, with the min/max the specification requires.
  int addPositions(const std::vector<Eigen::Vector3f>& v) {
    Eigen::Vector3f lo = Eigen::Vector3f::Zero(), hi = Eigen::Vector3f::Zero();
    if (!v.empty()) {
      lo = hi = v[0];
      for (const auto& p : v) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
    }
    return addAccessor(v.data(), v.size() * 12, kArrayBuffer, 5126, v.size(), "VEC3",
                       {{"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}});
  }
  // Triangle indices (three uint32 per triangle).
  int addTriangles(const void* p, std::size_t triangles) {
    return addAccessor(p, triangles * 12, kElementArrayBuffer, 5125, triangles * 3, "SCALAR");
  }

  // Completes `doc` with the accessors, views and buffer, and writes header, JSON and BIN chunks atomically.
  void write(const std::string& path, nlohmann::json doc) {
    align4();
    doc["accessors"] = accessors_;
    doc["bufferViews"] = views_;
    doc["buffers"] = {{{"byteLength", bin_.size()}}};
    std::string text = doc.dump();
    while (text.size() % 4) text.push_back(' ');
    AtomicFile f(path);
    const std::uint32_t total = std::uint32_t(12 + 8 + text.size() + 8 + bin_.size());
    f.put<std::uint32_t>(0x46546C67);  // "glTF"
    f.put<std::uint32_t>(2);
    f.put<std::uint32_t>(total);
    f.put<std::uint32_t>(std::uint32_t(text.size()));
    f.put<std::uint32_t>(0x4E4F534A);  // "JSON"
    f.write(text.data(), text.size());
    f.put<std::uint32_t>(std::uint32_t(bin_.size()));
    f.put<std::uint32_t>(0x004E4942);  // "BIN\0"
    f.write(bin_.data(), bin_.size());
    f.commit();
  }

 private:
  void align4() {
    while (bin_.size() % 4) bin_.push_back(0);
  }
  std::vector<std::uint8_t> bin_;
  nlohmann::json views_ = nlohmann::json::array(), accessors_ = nlohmann::json::array();
};

}  // namespace thermomap::detail
