#pragma once
// Writes a file under FILE.partial and renames it into place on commit(); a failed write leaves no file under
// the target name (private to tm_mapping's writers).
#include <filesystem>
#include <fstream>
#include <string>

#include "thermomap/io/types.h"

namespace thermomap::detail {

namespace fs = std::filesystem;

class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path) : path_(path), tmp_(path + ".partial") {
    std::error_code ec;
    const fs::path parent = fs::path(path).parent_path();
    if (!parent.empty()) fs::create_directories(parent, ec);
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw InputError(path + ": cannot open for writing");
  }
  ~AtomicFile() {
    if (!committed_) {
      out_.close();
      std::error_code ec;
      fs::remove(tmp_, ec);
    }
  }
  std::ofstream& out() { return out_; }
  void write(const void* p, std::size_t n) { out_.write(static_cast<const char*>(p), std::streamsize(n)); }
  template <typename T>
  void put(const T& v) {
    write(&v, sizeof(T));
  }
  void commit() {
    out_.flush();
    if (!out_) throw InputError(path_ + ": write failed (disk full?)");
    out_.close();
    std::error_code ec;
    fs::rename(tmp_, path_, ec);
    if (ec) throw InputError(path_ + ": cannot rename " + tmp_ + " into place: " + ec.message());
    committed_ = true;
  }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace thermomap::detail
