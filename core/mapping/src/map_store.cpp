#include "thermomap/mapping/map_store.h"

#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <thread>

#include "thermomap/io/png.h"
#include "thermomap/mapping/map_builder.h"
#include "parallel.h"

namespace thermomap {
namespace fs = std::filesystem;

namespace {

constexpr int kSchemaVersion = 1;
constexpr const char* kFormatName = "thermomap-map";

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS parameters(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS keyframes(
  id INTEGER PRIMARY KEY, stamp_ns INTEGER NOT NULL,
  tx REAL, ty REAL, tz REAL, qx REAL, qy REAL, qz REAL, qw REAL,
  width INTEGER, height INTEGER, frame_index INTEGER, frame_png BLOB,
  n_points INTEGER NOT NULL, points BLOB);
CREATE TABLE IF NOT EXISTS loop_edges(
  id INTEGER PRIMARY KEY AUTOINCREMENT, from_id INTEGER NOT NULL, to_id INTEGER NOT NULL,
  tx REAL, ty REAL, tz REAL, qx REAL, qy REAL, qz REAL, qw REAL, weight REAL);
CREATE TABLE IF NOT EXISTS map_points(
  keyframe_id INTEGER PRIMARY KEY, count INTEGER NOT NULL, xyz BLOB, temp_k BLOB, views BLOB);
CREATE TABLE IF NOT EXISTS trajectory(
  stamp_ns INTEGER PRIMARY KEY, tx REAL, ty REAL, tz REAL, qx REAL, qy REAL, qz REAL, qw REAL);
)sql";

class Stmt {
 public:
  Stmt(sqlite3* db, const char* sql, const std::string& path) : db_(db), path_(path) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw InputError(path + ": SQLite prepare failed: " + sqlite3_errmsg(db));
  }
  ~Stmt() { sqlite3_finalize(s_); }
  Stmt(const Stmt&) = delete;
  Stmt& operator=(const Stmt&) = delete;
  Stmt& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(s_, i, v)); }
  Stmt& bind(int i, double v) { return check(sqlite3_bind_double(s_, i, v)); }
  Stmt& bind(int i, const std::string& v) { return check(sqlite3_bind_text(s_, i, v.c_str(), int(v.size()), SQLITE_TRANSIENT)); }
  Stmt& bindBlob(int i, const void* p, std::size_t n) {
    return check(n ? sqlite3_bind_blob64(s_, i, p, sqlite3_uint64(n), SQLITE_STATIC) : sqlite3_bind_null(s_, i));
  }
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw InputError(path_ + ": SQLite error: " + sqlite3_errmsg(db_));
  }
  void run() {
    step();
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  void reset() {
    sqlite3_reset(s_);
    sqlite3_clear_bindings(s_);
  }
  std::int64_t i64(int c) const { return sqlite3_column_int64(s_, c); }
  double f64(int c) const { return sqlite3_column_double(s_, c); }
  std::string text(int c) const {
    const auto* t = sqlite3_column_text(s_, c);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  const std::uint8_t* blob(int c, std::size_t& n) const {
    const void* p = sqlite3_column_blob(s_, c);
    n = std::size_t(sqlite3_column_bytes(s_, c));
    return static_cast<const std::uint8_t*>(p);
  }

 private:
  Stmt& check(int rc) {
    if (rc != SQLITE_OK) throw InputError(path_ + ": SQLite bind failed: " + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
  std::string path_;
};

void bindPose(Stmt& s, int first, const SE3& T) {
  const Vec3& t = T.translation();
  const Eigen::Quaterniond& q = T.so3().quaternion();
  s.bind(first, t.x()).bind(first + 1, t.y()).bind(first + 2, t.z());
  s.bind(first + 3, q.x()).bind(first + 4, q.y()).bind(first + 5, q.z()).bind(first + 6, q.w());
}
SE3 columnPose(const Stmt& s, int first) {
  const Eigen::Quaterniond q(s.f64(first + 6), s.f64(first + 3), s.f64(first + 4), s.f64(first + 5));
  return SE3(SO3(q), Vec3(s.f64(first), s.f64(first + 1), s.f64(first + 2)));
}

template <typename T>
std::vector<T> blobVector(const Stmt& s, int c, std::size_t expected, const std::string& what) {
  std::size_t n = 0;
  const std::uint8_t* p = s.blob(c, n);
  if (n != expected * sizeof(T))
    throw InputError(what + ": blob of " + std::to_string(n) + " bytes, expected " +
                     std::to_string(expected * sizeof(T)));
  std::vector<T> v(expected);
  if (n) std::memcpy(v.data(), p, n);
  return v;
}

std::vector<Eigen::Vector3f> toPoints(const std::vector<float>& f) {
  std::vector<Eigen::Vector3f> v(f.size() / 3);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Eigen::Vector3f(f[3 * i], f[3 * i + 1], f[3 * i + 2]);
  return v;
}

// Calibration as "key value" lines (full double precision), independent of the YAML code in io.
std::string serialiseCalibration(const RigCalibration& c) {
  std::ostringstream o;
  o << std::setprecision(17);
  const auto& k = c.camera;
  o << "camera " << k.width << ' ' << k.height << ' ' << k.fx << ' ' << k.fy << ' ' << k.cx << ' ' << k.cy << ' '
    << k.k1 << ' ' << k.k2 << ' ' << k.p1 << ' ' << k.p2 << ' ' << k.k3 << '\n';
  const auto& r = c.radiometry;
  o << "radiometry " << (r.mode == Radiometry::Mode::Planck ? 1 : 0) << ' ' << r.kelvin_per_count << ' '
    << r.offset_k << ' ' << r.planck.R1 << ' ' << r.planck.B << ' ' << r.planck.F << ' ' << r.planck.O << ' '
    << r.planck.R2 << ' ' << r.emissivity << ' ' << r.reflected_temp_k << '\n';
  auto pose = [&o](const char* name, const SE3& T) {
    const Eigen::Quaterniond& q = T.so3().quaternion();
    o << name << ' ' << T.translation().x() << ' ' << T.translation().y() << ' ' << T.translation().z() << ' '
      << q.x() << ' ' << q.y() << ' ' << q.z() << ' ' << q.w() << '\n';
  };
  pose("T_cam_lidar", c.T_cam_lidar);
  o << "has_nominal " << (c.has_nominal ? 1 : 0) << '\n';
  pose("T_cam_lidar_nominal", c.T_cam_lidar_nominal);
  o << "time_offset_s " << c.time_offset_s << '\n';
  if (!c.radiometric) o << "radiometric 0\n";  // absent (older stores): radiometric
  if (c.camera_time_constant_s >= 0) o << "camera_time_constant_s " << c.camera_time_constant_s << '\n';
  return o.str();
}

RigCalibration parseCalibration(const std::string& text, const std::string& what) {
  RigCalibration c;
  std::istringstream in(text);
  std::string line;
  auto readPose = [&what](std::istringstream& ls, const std::string& key) {
    double x, y, z, qx, qy, qz, qw;
    if (!(ls >> x >> y >> z >> qx >> qy >> qz >> qw)) throw InputError(what + ": calibration field " + key + " malformed");
    return SE3(SO3(Eigen::Quaterniond(qw, qx, qy, qz)), Vec3(x, y, z));
  };
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string key;
    if (!(ls >> key)) continue;
    bool ok = true;
    if (key == "camera") {
      auto& k = c.camera;
      ok = bool(ls >> k.width >> k.height >> k.fx >> k.fy >> k.cx >> k.cy >> k.k1 >> k.k2 >> k.p1 >> k.p2 >> k.k3);
    } else if (key == "radiometry") {
      auto& r = c.radiometry;
      int mode = 0;
      ok = bool(ls >> mode >> r.kelvin_per_count >> r.offset_k >> r.planck.R1 >> r.planck.B >> r.planck.F >>
                r.planck.O >> r.planck.R2 >> r.emissivity >> r.reflected_temp_k);
      r.mode = mode ? Radiometry::Mode::Planck : Radiometry::Mode::TemperatureLinear;
    } else if (key == "T_cam_lidar") {
      c.T_cam_lidar = readPose(ls, key);
    } else if (key == "T_cam_lidar_nominal") {
      c.T_cam_lidar_nominal = readPose(ls, key);
    } else if (key == "has_nominal") {
      int v = 0;
      ok = bool(ls >> v);
      c.has_nominal = v != 0;
    } else if (key == "time_offset_s") {
      ok = bool(ls >> c.time_offset_s);
    } else if (key == "camera_time_constant_s") {
      ok = bool(ls >> c.camera_time_constant_s);
    } else if (key == "radiometric") {
      int v = 1;
      ok = bool(ls >> v);
      c.radiometric = v != 0;
    }
    if (!ok) throw InputError(what + ": calibration field " + key + " malformed");
  }
  return c;
}

}  // namespace

struct MapStore::Impl {
  std::string path;
  sqlite3* db = nullptr;
  int schema = kSchemaVersion;

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }
  void exec(const char* sql) {
    char* err = nullptr;
    if (sqlite3_exec(db, sql, nullptr, nullptr, &err) != SQLITE_OK) {
      std::string msg = err ? err : "unknown";
      sqlite3_free(err);
      throw InputError(path + ": SQLite: " + msg);
    }
  }
  // RAII transaction: rolls back unless committed.
  struct Tx {
    Impl& s;
    bool done = false;
    explicit Tx(Impl& st) : s(st) { s.exec("BEGIN IMMEDIATE"); }
    void commit() {
      s.exec("COMMIT");
      done = true;
    }
    ~Tx() {
      if (!done) sqlite3_exec(s.db, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  };
  void setMeta(const std::string& key, const std::string& value) {
    Stmt s(db, "INSERT OR REPLACE INTO meta(key, value) VALUES(?, ?)", path);
    s.bind(1, key).bind(2, value).run();
  }
  std::optional<std::string> meta(const std::string& key) const {
    Stmt s(db, "SELECT value FROM meta WHERE key = ?", path);
    s.bind(1, key);
    if (!s.step()) return std::nullopt;
    return s.text(0);
  }
};

MapStore::MapStore(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
MapStore::MapStore(MapStore&&) noexcept = default;
MapStore& MapStore::operator=(MapStore&&) noexcept = default;
MapStore::~MapStore() = default;

std::string MapStore::pathIn(const std::string& result_dir) { return (fs::path(result_dir) / "map.tmdb").string(); }

MapStore MapStore::create(const std::string& path) {
  std::error_code ec;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path + suffix, ec);
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  if (sqlite3_open_v2(path.c_str(), &impl->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK)
    throw InputError(path + ": cannot create map store: " + (impl->db ? sqlite3_errmsg(impl->db) : "out of memory"));
  sqlite3_busy_timeout(impl->db, 10000);
  impl->exec("PRAGMA journal_mode=WAL");
  impl->exec("PRAGMA synchronous=NORMAL");
  {
    Impl::Tx tx(*impl);
    impl->exec(kSchema);
    impl->setMeta("format", kFormatName);
    impl->setMeta("schema_version", std::to_string(kSchemaVersion));
    tx.commit();
  }
  return MapStore(std::move(impl));
}

MapStore MapStore::open(const std::string& path, bool writable) {
  if (!fs::exists(path)) throw InputError(path + ": map store not found");
  auto impl = std::make_unique<Impl>();
  impl->path = path;
  // A read-only open still needs write access to the folder for the WAL index; fall back to
  // immutable reading when the folder is read-only (e.g. an archived result).
  const int flags = writable ? SQLITE_OPEN_READWRITE : SQLITE_OPEN_READONLY;
  if (sqlite3_open_v2(path.c_str(), &impl->db, flags, nullptr) != SQLITE_OK)
    throw InputError(path + ": cannot open map store: " + (impl->db ? sqlite3_errmsg(impl->db) : "out of memory"));
  sqlite3_busy_timeout(impl->db, 10000);
  if (writable) impl->exec("PRAGMA synchronous=NORMAL");
  std::optional<std::string> format;
  try {
    format = impl->meta("format");
  } catch (const InputError&) {
    throw InputError(path + ": not a ThermoMap map store (no meta table; expected a file written by thermomap)");
  }
  if (!format || *format != kFormatName)
    throw InputError(path + ": not a ThermoMap map store (meta.format is '" + format.value_or("") + "', expected '" +
                     kFormatName + "')");
  const std::string version = impl->meta("schema_version").value_or("0");
  impl->schema = std::atoi(version.c_str());
  if (impl->schema < 1 || impl->schema > kSchemaVersion)
    throw InputError(path + ": map store schema_version " + version + ", this build reads 1.." +
                     std::to_string(kSchemaVersion));
  return MapStore(std::move(impl));
}

const std::string& MapStore::path() const { return impl_->path; }
int MapStore::schemaVersion() const { return impl_->schema; }

void MapStore::setSession(const std::string& session_ref) { impl_->setMeta("session", session_ref); }
std::string MapStore::session() const { return impl_->meta("session").value_or(""); }

void MapStore::setCalibration(const RigCalibration& calib) { impl_->setMeta("calibration", serialiseCalibration(calib)); }
std::optional<RigCalibration> MapStore::calibration() const {
  auto text = impl_->meta("calibration");
  if (!text) return std::nullopt;
  return parseCalibration(*text, impl_->path);
}

void MapStore::setParameter(const std::string& key, const std::string& value) { setParameters({{key, value}}); }
void MapStore::setParameters(const std::map<std::string, std::string>& kv) {
  Impl::Tx tx(*impl_);
  Stmt s(impl_->db, "INSERT OR REPLACE INTO parameters(key, value) VALUES(?, ?)", impl_->path);
  for (const auto& [k, v] : kv) s.bind(1, k).bind(2, v).run();
  tx.commit();
}
std::map<std::string, std::string> MapStore::parameters() const {
  std::map<std::string, std::string> out;
  Stmt s(impl_->db, "SELECT key, value FROM parameters", impl_->path);
  while (s.step()) out[s.text(0)] = s.text(1);
  return out;
}
std::optional<std::string> MapStore::parameter(const std::string& key) const {
  Stmt s(impl_->db, "SELECT value FROM parameters WHERE key = ?", impl_->path);
  s.bind(1, key);
  if (!s.step()) return std::nullopt;
  return s.text(0);
}

void MapStore::writeKeyframe(const KeyframeData& kf) {
  std::vector<std::uint8_t> png;
  if (!kf.frame.empty()) {
    if (kf.frame.counts.size() != std::size_t(kf.frame.width) * kf.frame.height)
      throw std::invalid_argument("writeKeyframe: frame size does not match width * height");
    png = encodePng16(kf.frame.counts.data(), kf.frame.width, kf.frame.height);
  }
  Impl::Tx tx(*impl_);
  Stmt s(impl_->db,
         "INSERT OR REPLACE INTO keyframes(id, stamp_ns, tx, ty, tz, qx, qy, qz, qw, width, height, frame_index, "
         "frame_png, n_points, points) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
         impl_->path);
  s.bind(1, kf.id).bind(2, kf.stamp_ns);
  bindPose(s, 3, kf.T_world_cam);
  s.bind(10, std::int64_t(kf.frame.width)).bind(11, std::int64_t(kf.frame.height));
  s.bind(12, std::int64_t(kf.frame.index));
  s.bindBlob(13, png.data(), png.size());
  s.bind(14, std::int64_t(kf.points_cam.size()));
  s.bindBlob(15, kf.points_cam.data(), kf.points_cam.size() * sizeof(Eigen::Vector3f));
  s.run();
  tx.commit();
}

void MapStore::updateKeyframePoses(const std::vector<std::pair<std::int64_t, SE3>>& poses) {
  Impl::Tx tx(*impl_);
  Stmt s(impl_->db, "UPDATE keyframes SET tx=?, ty=?, tz=?, qx=?, qy=?, qz=?, qw=? WHERE id=?", impl_->path);
  for (const auto& [id, T] : poses) {
    bindPose(s, 1, T);
    s.bind(8, id);
    s.run();
  }
  tx.commit();
}

void MapStore::writeLoopEdge(const LoopEdge& e) {
  Impl::Tx tx(*impl_);
  Stmt s(impl_->db, "INSERT INTO loop_edges(from_id, to_id, tx, ty, tz, qx, qy, qz, qw, weight) VALUES(?,?,?,?,?,?,?,?,?,?)",
         impl_->path);
  s.bind(1, e.from_id).bind(2, e.to_id);
  bindPose(s, 3, e.T_from_to);
  s.bind(10, e.weight);
  s.run();
  tx.commit();
}

void MapStore::writeMapPoints(const AnchoredPoints& p) {
  const std::size_t n = p.xyz_cam.size();
  if (p.temp_k.size() != n || (!p.views.empty() && p.views.size() != n))
    throw std::invalid_argument("writeMapPoints: arrays differ in length");
  std::vector<std::uint16_t> views = p.views;
  views.resize(n, 0);
  Impl::Tx tx(*impl_);
  Stmt s(impl_->db, "INSERT OR REPLACE INTO map_points(keyframe_id, count, xyz, temp_k, views) VALUES(?,?,?,?,?)",
         impl_->path);
  s.bind(1, p.keyframe_id).bind(2, std::int64_t(n));
  s.bindBlob(3, p.xyz_cam.data(), n * 12).bindBlob(4, p.temp_k.data(), n * 4).bindBlob(5, views.data(), n * 2);
  s.run();
  tx.commit();
}

void MapStore::writeTrajectory(const std::vector<TimedPose>& poses) {
  Impl::Tx tx(*impl_);
  impl_->exec("DELETE FROM trajectory");
  Stmt s(impl_->db, "INSERT OR REPLACE INTO trajectory(stamp_ns, tx, ty, tz, qx, qy, qz, qw) VALUES(?,?,?,?,?,?,?,?)",
         impl_->path);
  for (const auto& p : poses) {
    s.bind(1, p.stamp_ns);
    bindPose(s, 2, p.T_world_cam);
    s.run();
  }
  tx.commit();
}

std::size_t MapStore::keyframeCount() const {
  Stmt s(impl_->db, "SELECT COUNT(*) FROM keyframes", impl_->path);
  s.step();
  return std::size_t(s.i64(0));
}

std::vector<std::int64_t> MapStore::keyframeIds() const {
  std::vector<std::int64_t> ids;
  Stmt s(impl_->db, "SELECT id FROM keyframes ORDER BY id", impl_->path);
  while (s.step()) ids.push_back(s.i64(0));
  return ids;
}

namespace {

// One keyframe's row; with png, the frame's PNG bytes are copied out for decodeFrame (not decoded here).
KeyframeData keyframeRow(sqlite3* db, const std::string& path, std::int64_t id, bool with_frame,
                         std::vector<std::uint8_t>* png) {
  const std::string what = path + ": keyframe " + std::to_string(id);
  Stmt s(db,
         with_frame ? "SELECT stamp_ns, tx, ty, tz, qx, qy, qz, qw, width, height, frame_index, n_points, points, "
                      "frame_png FROM keyframes WHERE id = ?"
                    : "SELECT stamp_ns, tx, ty, tz, qx, qy, qz, qw, width, height, frame_index, n_points, points "
                      "FROM keyframes WHERE id = ?",
         path);
  s.bind(1, id);
  if (!s.step()) throw InputError(what + " not found");
  KeyframeData kf;
  kf.id = id;
  kf.stamp_ns = s.i64(0);
  kf.T_world_cam = columnPose(s, 1);
  const std::int64_t n = s.i64(11);
  if (n < 0) throw InputError(what + ": negative point count");
  kf.points_cam = toPoints(blobVector<float>(s, 12, std::size_t(n) * 3, what + " points"));
  kf.frame.width = int(s.i64(8));
  kf.frame.height = int(s.i64(9));
  kf.frame.index = std::uint64_t(s.i64(10));
  kf.frame.stamp_ns = kf.stamp_ns;
  if (with_frame && png) {
    std::size_t bytes = 0;
    const std::uint8_t* b = s.blob(13, bytes);
    png->assign(b, b + bytes);
  }
  return kf;
}

void decodeFrame(KeyframeData& kf, const std::vector<std::uint8_t>& png, const std::string& path) {
  if (png.empty()) return;
  const std::string what = path + ": keyframe " + std::to_string(kf.id);
  int w = 0, h = 0;
  decodePng16(png.data(), png.size(), what + " frame", w, h, kf.frame.counts);
  if (w != kf.frame.width || h != kf.frame.height)
    throw InputError(what + ": frame PNG is " + std::to_string(w) + "x" + std::to_string(h) + ", row says " +
                     std::to_string(kf.frame.width) + "x" + std::to_string(kf.frame.height));
}

}  // namespace

KeyframeData MapStore::readKeyframe(std::int64_t id, bool with_frame) const {
  std::vector<std::uint8_t> png;
  KeyframeData kf = keyframeRow(impl_->db, impl_->path, id, with_frame, &png);
  decodeFrame(kf, png, impl_->path);
  return kf;
}

std::vector<KeyframeData> MapStore::readKeyframes(const std::vector<std::int64_t>& ids, bool with_frame,
                                                  int threads) const {
  // The rows one after another (one database connection), the PNG decoding on worker threads.
  std::vector<KeyframeData> out(ids.size());
  std::vector<std::vector<std::uint8_t>> png(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) out[k] = keyframeRow(impl_->db, impl_->path, ids[k], with_frame, &png[k]);
  const int workers = mapping_detail::workerCount(threads, ids.size());
  std::vector<std::exception_ptr> error(ids.size());
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < ids.size();) {
      try {
        decodeFrame(out[k], png[k], impl_->path);
      } catch (...) {
        error[k] = std::current_exception();
      }
      std::vector<std::uint8_t>().swap(png[k]);
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  for (const auto& e : error)
    if (e) std::rethrow_exception(e);  // the first keyframe in id order that failed
  return out;
}

std::vector<TimedPose> MapStore::keyframePoses() const {
  std::vector<TimedPose> out;
  Stmt s(impl_->db, "SELECT stamp_ns, tx, ty, tz, qx, qy, qz, qw FROM keyframes ORDER BY id", impl_->path);
  while (s.step()) out.push_back({s.i64(0), columnPose(s, 1)});
  return out;
}

std::vector<LoopEdge> MapStore::loopEdges() const {
  std::vector<LoopEdge> out;
  Stmt s(impl_->db, "SELECT from_id, to_id, tx, ty, tz, qx, qy, qz, qw, weight FROM loop_edges ORDER BY id", impl_->path);
  while (s.step()) out.push_back({s.i64(0), s.i64(1), columnPose(s, 2), s.f64(9)});
  return out;
}

std::vector<AnchoredPoints> MapStore::mapPoints() const {
  std::vector<AnchoredPoints> out;
  Stmt s(impl_->db, "SELECT keyframe_id, count, xyz, temp_k, views FROM map_points ORDER BY keyframe_id", impl_->path);
  while (s.step()) {
    AnchoredPoints p;
    p.keyframe_id = s.i64(0);
    const std::size_t n = std::size_t(std::max<std::int64_t>(0, s.i64(1)));
    const std::string what = impl_->path + ": map points of keyframe " + std::to_string(p.keyframe_id);
    p.xyz_cam = toPoints(blobVector<float>(s, 2, n * 3, what));
    p.temp_k = blobVector<float>(s, 3, n, what);
    p.views = blobVector<std::uint16_t>(s, 4, n, what);
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<TimedPose> MapStore::trajectory() const {
  std::vector<TimedPose> out;
  Stmt s(impl_->db, "SELECT stamp_ns, tx, ty, tz, qx, qy, qz, qw FROM trajectory ORDER BY stamp_ns", impl_->path);
  while (s.step()) out.push_back({s.i64(0), columnPose(s, 1)});
  return out;
}

}  // namespace thermomap

namespace thermomap {

void writeMapStore(const std::string& result_dir, const std::string& session_ref, const RigCalibration& calib,
                   const std::vector<KeyframeData>& keyframes, const std::vector<TimedPose>& trajectory,
                   const std::map<std::string, std::string>& parameters, const std::vector<LoopEdge>& loop_edges,
                   bool with_map_points) {
  MapStore s = MapStore::create(MapStore::pathIn(result_dir));
  s.setSession(session_ref);
  s.setCalibration(calib);
  if (!parameters.empty()) s.setParameters(parameters);
  for (const auto& kf : keyframes) s.writeKeyframe(kf);
  for (const auto& e : loop_edges) s.writeLoopEdge(e);
  if (!trajectory.empty()) s.writeTrajectory(trajectory);
  if (with_map_points && !keyframes.empty()) {
    MapParams mp;
    auto it = parameters.find("mapping.voxel_m");
    if (it != parameters.end()) mp.voxel_m = std::stod(it->second);
    MapBuilder builder(calib, mp);
    for (const auto& kf : keyframes) builder.addKeyframe(kf);
    for (const auto& ap : builder.buildAnchored())
      if (!ap.xyz_cam.empty()) s.writeMapPoints(ap);
  }
}

}  // namespace thermomap
