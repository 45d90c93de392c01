// Procedural geometry for the scene files: primitives, rooms, tunnels, a corridor loop, a campus, and the
// hand-held calibration board.
#include <cmath>

#include "internal.h"
#include "thermomap/sim/trajectory.h"

namespace thermomap::sim::detail {

namespace {

constexpr double kDeg = M_PI / 180.0;

Vec3 v2(double x, double y, double z = 0) { return Vec3(x, y, z); }

// Box whose local x runs along `dir` (unit, horizontal), centred at c.
void addOrientedBox(Mesh& m, const Vec3& c, const Vec3& dir, const Vec3& size, int mat) {
  const double yaw = std::atan2(dir.y(), dir.x());
  m.addBox(SE3(SO3::fromRPY(0, 0, yaw), c), size, mat);
}

// A scene element with its own temperature (anomalies_truth.yaml's features): the world box round an
// oriented box T * [-size/2, size/2].
void feature(BuildContext& ctx, const char* kind, const SE3& T, const Vec3& size) {
  const Vec3 half = (T.rotation().cwiseAbs() * size) * 0.5;
  ctx.scene.addFeature({kind, T.translation() - half, T.translation() + half});
}
void feature(BuildContext& ctx, const char* kind, const Vec3& a, const Vec3& b, double pad) {
  ctx.scene.addFeature({kind, a.cwiseMin(b) - Vec3::Constant(pad), a.cwiseMax(b) + Vec3::Constant(pad)});
}
void orientedFeature(BuildContext& ctx, const char* kind, const Vec3& c, const Vec3& dir, const Vec3& size) {
  feature(ctx, kind, SE3(SO3::fromRPY(0, 0, std::atan2(dir.y(), dir.x())), c), size);
}

void buildTunnel(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "shape", "width_m", "height_m", "length_m", "section_m", "wall", "ceiling", "floor", "end",
                     "ribs_every_m", "rib_depth_m", "rib_width_m", "rib", "lamps_every_m", "lamp", "lamp_delta_k",
                     "pipes", "cables", "niches_every_m", "niche"});
  const std::string shape = y.oneOf(s, "shape", p, "square", {"square", "horseshoe"});
  const double w = y.numIn(s, "width_m", p, 2.5, 0.5, 50), h = y.numIn(s, "height_m", p, 2.5, 0.5, 50);
  const double L = y.numIn(s, "length_m", p, 70, 1, 10000);
  const double sec = y.numIn(s, "section_m", p, 1.0, 0.05, 100);
  const int wall = ctx.material(s, "wall", p);
  const int ceiling = y.has(s, "ceiling") ? ctx.material(s, "ceiling", p) : wall;
  const int floor = y.has(s, "floor") ? ctx.material(s, "floor", p) : wall;
  const int end = y.has(s, "end") ? ctx.material(s, "end", p) : wall;

  // Cross-section polyline (y, z) from the right floor corner round to the left one; material per segment.
  std::vector<Eigen::Vector2d> prof;
  std::vector<int> seg_mat;
  if (shape == "square") {
    prof = {{-w / 2, 0}, {-w / 2, h * 0.5}, {-w / 2, h}, {0, h}, {w / 2, h}, {w / 2, h * 0.5}, {w / 2, 0}};
    seg_mat = {wall, wall, ceiling, ceiling, wall, wall};
  } else {
    const double r = w / 2, zc = std::max(h - r, 0.1);
    prof = {{-w / 2, 0}, {-w / 2, zc * 0.5}, {-w / 2, zc}};
    const int n = 14;
    for (int i = 1; i <= n; ++i) {
      const double a = M_PI - M_PI * i / n;  // from the right wall (-y) over the top to +y
      prof.emplace_back(r * std::cos(a), zc + (h - zc) * std::sin(a));
    }
    prof.emplace_back(w / 2, zc * 0.5);
    prof.emplace_back(w / 2, 0);
    for (std::size_t i = 0; i + 1 < prof.size(); ++i) {
      const double zm = 0.5 * (prof[i].y() + prof[i + 1].y());
      seg_mat.push_back(zm > zc + 0.6 * (h - zc) ? ceiling : wall);
    }
  }
  Mesh m;
  const int nsec = std::max(1, int(std::ceil(L / sec)));
  for (int k = 0; k < nsec; ++k) {
    const double x0 = L * k / nsec, x1 = L * (k + 1) / nsec;
    for (std::size_t i = 0; i + 1 < prof.size(); ++i) {
      const auto& a = prof[i];
      const auto& b = prof[i + 1];
      m.addQuad(v2(x0, a.x(), a.y()), v2(x1, a.x(), a.y()), v2(x1, b.x(), b.y()), v2(x0, b.x(), b.y()), seg_mat[i]);
    }
    m.addQuad(v2(x0, -w / 2, 0), v2(x1, -w / 2, 0), v2(x1, w / 2, 0), v2(x0, w / 2, 0), floor);
  }
  // End walls a little beyond the ends.
  for (double xe : {-0.5, L + 0.5}) {
    m.addQuad(v2(xe, -w, -0.1), v2(xe, w, -0.1), v2(xe, w, h + 0.5), v2(xe, -w, h + 0.5), end);
  }
  for (double xe : {-0.5, L}) m.addQuad(v2(xe, -w / 2, 0), v2(xe + 0.5, -w / 2, 0), v2(xe + 0.5, w / 2, 0), v2(xe, w / 2, 0), floor);
  // Ribs: a ring of boxes along the section, every ribs_every_m (the repetitive structure of real tunnels).
  const double ribs = y.numIn(s, "ribs_every_m", p, 0, 0, 1000);
  if (ribs > 0) {
    const double depth = y.numIn(s, "rib_depth_m", p, 0.08, 0.005, 2), rw = y.numIn(s, "rib_width_m", p, 0.25, 0.01, 5);
    const int rib = y.has(s, "rib") ? ctx.material(s, "rib", p) : wall;
    for (double x = ribs * 0.5; x < L; x += ribs) {
      for (std::size_t i = 0; i + 1 < prof.size(); ++i) {
        const Eigen::Vector2d a = prof[i], b = prof[i + 1];
        Eigen::Vector2d d = b - a;
        const double len = d.norm();
        d /= len;
        Eigen::Vector2d n(-d.y(), d.x());  // points inward for this winding
        if (n.dot(Eigen::Vector2d(0, h / 2) - 0.5 * (a + b)) < 0) n = -n;
        const Eigen::Vector2d c = 0.5 * (a + b) + n * depth / 2;
        Mat3 R;
        R.col(0) = Vec3::UnitX();
        R.col(1) = Vec3(0, d.x(), d.y());
        R.col(2) = R.col(0).cross(R.col(1));
        m.addBox(SE3(SO3(R), v2(x, c.x(), c.y())), Vec3(rw, len + depth, depth), rib);
        feature(ctx, "arch", SE3(SO3(R), v2(x, c.x(), c.y())), Vec3(rw, len + depth, depth));
      }
    }
  }
  // Lamps on the ceiling: warm boxes with a warm halo.
  const double lamps = y.numIn(s, "lamps_every_m", p, 0, 0, 1000);
  if (lamps > 0) {
    const int lamp = ctx.material(s, "lamp", p);
    const double dk = y.numIn(s, "lamp_delta_k", p, 4.0, -100, 100);
    for (double x = lamps * 0.3; x < L; x += lamps * ctx.uniform(0.85, 1.15)) {
      const double zt = h - 0.06;
      m.addBox(SE3(SO3(), v2(x, 0, zt - 0.04)), Vec3(0.6, 0.15, 0.08), lamp);
      feature(ctx, "lamp", SE3(SO3(), v2(x, 0, zt - 0.04)), Vec3(0.6, 0.15, 0.08));
      ctx.scene.addBlob({v2(x, 0, h), 0.5, dk, -1});
    }
  }
  // Pipes along a wall (cylinders) and cables (thin hot lines painted on the wall).
  if (s["pipes"]) {
    y.requireSeq(s["pipes"], Yaml::join(p, "pipes"));
    for (std::size_t i = 0; i < s["pipes"].size(); ++i) {
      const std::string pp = Yaml::join(p, "pipes") + "[" + std::to_string(i) + "]";
      const YAML::Node q = s["pipes"][i];
      y.allowKeys(q, pp, {"y_m", "z_m", "radius_m", "material", "wall_delta_k"});
      const double py = y.num(q, "y_m", pp, -w / 2 + 0.15), pz = y.num(q, "z_m", pp, h * 0.7);
      const double r = y.numIn(q, "radius_m", pp, 0.05, 0.005, 2);
      m.addCylinder(v2(0, py, pz), v2(L, py, pz), r, ctx.material(q, "material", pp), 10);
      feature(ctx, "pipe", v2(0, py, pz), v2(L, py, pz), r);
      const double wd = y.num(q, "wall_delta_k", pp, 1.5);
      const double wy = py < 0 ? -w / 2 : w / 2;
      ctx.scene.addLine({v2(0, wy, pz), v2(L, wy, pz), 0.12, wd, -1});
    }
  }
  if (s["cables"]) {
    y.requireSeq(s["cables"], Yaml::join(p, "cables"));
    for (std::size_t i = 0; i < s["cables"].size(); ++i) {
      const std::string pp = Yaml::join(p, "cables") + "[" + std::to_string(i) + "]";
      const YAML::Node q = s["cables"][i];
      y.allowKeys(q, pp, {"y_m", "z_m", "radius_m", "delta_k", "sag_m", "span_m"});
      const double py = y.num(q, "y_m", pp, w / 2), pz = y.num(q, "z_m", pp, h * 0.55);
      const double r = y.numIn(q, "radius_m", pp, 0.015, 0.001, 1), dk = y.num(q, "delta_k", pp, 3.0);
      const double sag = y.numIn(q, "sag_m", pp, 0.05, 0, 2), span = y.numIn(q, "span_m", pp, 3.0, 0.2, 100);
      // Sagging between hangers: piecewise segments.
      for (double x = 0; x < L; x += span) {
        const int n = 4;
        for (int k = 0; k < n; ++k) {
          const double u0 = double(k) / n, u1 = double(k + 1) / n;
          auto zs = [&](double u) { return pz - sag * 4 * u * (1 - u); };
          ctx.scene.addLine({v2(x + u0 * span, py, zs(u0)), v2(x + u1 * span, py, zs(u1)), r, dk, -1});
        }
      }
    }
  }
  const double niches = y.numIn(s, "niches_every_m", p, 0, 0, 10000);
  if (niches > 0) {
    const int niche = y.has(s, "niche") ? ctx.material(s, "niche", p) : wall;
    for (double x = niches * 0.6; x < L - 1; x += niches * ctx.uniform(0.7, 1.3)) {
      const double side = ctx.uniform(0, 1) < 0.5 ? -1 : 1;
      m.addBox(SE3(SO3(), v2(x, side * (w / 2 - 0.15), 0.6)), Vec3(0.8, 0.3, 1.2), niche);  // electrical cabinet
      feature(ctx, "cabinet", SE3(SO3(), v2(x, side * (w / 2 - 0.15), 0.6)), Vec3(0.8, 0.3, 1.2));
      ctx.scene.addBlob({v2(x, side * (w / 2 - 0.3), 0.9), 0.25, 2.5, niche});
    }
  }
  ctx.scene.addStatic(m);
}

struct WallSeg {
  Vec3 a, b, n;  // floor-level ends and the normal pointing into the corridor
};

void buildCorridorLoop(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "outer_size_m", "corridor_width_m", "height_m", "wall", "inner_wall", "floor", "ceiling",
                     "door", "doors_every_m", "window", "radiator", "windows_every_m", "lamp", "lamps_every_m", "pipe",
                     "cold_pipe"});
  const auto size = y.numbers(s, "outer_size_m", p, 2, {22, 14});
  const double c = y.numIn(s, "corridor_width_m", p, 2.2, 0.8, 20), h = y.numIn(s, "height_m", p, 2.7, 1.8, 20);
  const double Lx = size[0], Ly = size[1];
  if (Lx < 3 * c || Ly < 3 * c) y.failMsg(Yaml::join(p, "outer_size_m"), "must be at least 3 corridor widths");
  const int wall = ctx.material(s, "wall", p);
  const int inner = y.has(s, "inner_wall") ? ctx.material(s, "inner_wall", p) : wall;
  const int floor = ctx.material(s, "floor", p), ceiling = ctx.material(s, "ceiling", p);
  Mesh m;
  const double tile = 2.0;  // tessellation keeps triangles small enough for good BVHs
  for (double x = 0; x < Lx; x += tile)
    for (double yy = 0; yy < Ly; yy += tile) {
      const double x1 = std::min(Lx, x + tile), y1 = std::min(Ly, yy + tile);
      m.addQuad(v2(x, yy, 0), v2(x1, yy, 0), v2(x1, y1, 0), v2(x, y1, 0), floor);
      m.addQuad(v2(x, yy, h), v2(x, y1, h), v2(x1, y1, h), v2(x1, yy, h), ceiling);
    }
  std::vector<WallSeg> outer = {{v2(0, 0), v2(Lx, 0), v2(0, 1)}, {v2(Lx, 0), v2(Lx, Ly), v2(-1, 0)},
                                {v2(Lx, Ly), v2(0, Ly), v2(0, -1)}, {v2(0, Ly), v2(0, 0), v2(1, 0)}};
  std::vector<WallSeg> inn = {{v2(c, c), v2(Lx - c, c), v2(0, -1)}, {v2(Lx - c, c), v2(Lx - c, Ly - c), v2(1, 0)},
                              {v2(Lx - c, Ly - c), v2(c, Ly - c), v2(0, 1)}, {v2(c, Ly - c), v2(c, c), v2(-1, 0)}};
  auto addWall = [&](const WallSeg& wsg, int mat) {
    const double len = (wsg.b - wsg.a).norm();
    const int n = std::max(1, int(len / tile));
    for (int k = 0; k < n; ++k) {
      const Vec3 a = wsg.a + (wsg.b - wsg.a) * (double(k) / n), b = wsg.a + (wsg.b - wsg.a) * (double(k + 1) / n);
      m.addQuad(a, b, b + v2(0, 0, h), a + v2(0, 0, h), mat);
    }
  };
  for (const auto& w : outer) addWall(w, wall);
  for (const auto& w : inn) addWall(w, inner);

  const double doors_every = y.numIn(s, "doors_every_m", p, 6, 0, 1000);
  const int door = ctx.materialOr(s, "door", p, "door");
  const double win_every = y.numIn(s, "windows_every_m", p, 5, 0, 1000);
  const int window = ctx.materialOr(s, "window", p, "glass");
  const int radiator = ctx.materialOr(s, "radiator", p, "radiator");
  const double lamps_every = y.numIn(s, "lamps_every_m", p, 4, 0, 1000);
  const int lamp = ctx.materialOr(s, "lamp", p, "lamp");
  const int pipe = ctx.materialOr(s, "pipe", p, "pipe_hot");
  const int cold_pipe = ctx.materialOr(s, "cold_pipe", p, "pipe_cold");

  auto along = [](const WallSeg& w, double u, double off, double z) -> Vec3 {
    const Vec3 d = (w.b - w.a).normalized();
    return w.a + d * u + w.n * off + v2(0, 0, z);
  };
  // Doors on both walls (protruding frames), windows + radiators on the outer wall.
  for (int side = 0; side < 2; ++side) {
    const auto& walls = side == 0 ? outer : inn;
    for (const auto& w : walls) {
      const double len = (w.b - w.a).norm();
      const Vec3 d = (w.b - w.a).normalized();
      if (doors_every > 0)
        for (double u = c + 1.0 + ctx.uniform(0, doors_every * 0.5); u < len - c - 1.0; u += doors_every * ctx.uniform(0.7, 1.4)) {
          addOrientedBox(m, along(w, u, 0.03, 1.025), d, Vec3(0.95, 0.06, 2.05), door);
          orientedFeature(ctx, "door", along(w, u, 0.03, 1.025), d, Vec3(0.95, 0.06, 2.05));
          if (ctx.uniform(0, 1) < 0.3) ctx.scene.addBlob({along(w, u, 0.06, 0.05), 0.2, 2.0, -1});  // warm air under door
        }
      if (side == 0 && win_every > 0)
        for (double u = c + 2.5; u < len - c - 1.0; u += win_every) {
          const Vec3 a = along(w, u - 0.6, 0.01, 1.0), b = along(w, u + 0.6, 0.01, 1.0);
          m.addQuad(a, b, b + v2(0, 0, 1.2), a + v2(0, 0, 1.2), window);
          addOrientedBox(m, along(w, u, 0.07, 0.45), d, Vec3(1.0, 0.1, 0.6), radiator);
          orientedFeature(ctx, "window", along(w, u, 0.01, 1.6), d, Vec3(1.2, 0.04, 1.2));
          orientedFeature(ctx, "radiator", along(w, u, 0.07, 0.45), d, Vec3(1.0, 0.1, 0.6));
          ctx.scene.addBlob({along(w, u, 0.0, 1.0), 0.45, 3.0, -1});  // wall warmed above the radiator
          ctx.scene.addLine({along(w, u - 0.5, 0.12, 0.75), along(w, u + 0.5, 0.12, 0.75), 0.03, 4.0, radiator});
        }
      // Pipes under the ceiling along every wall: hot on the outer, cold on the inner.
      const Vec3 pa = along(w, 0, 0.12, h - 0.15), pb = along(w, len, 0.12, h - 0.15);
      m.addCylinder(pa, pb, 0.04, side == 0 ? pipe : cold_pipe, 10);
      feature(ctx, "pipe", pa, pb, 0.04);
    }
  }
  // Ceiling lamps along the corridor centre lines.
  if (lamps_every > 0) {
    for (const auto& w : outer) {
      const double len = (w.b - w.a).norm();
      const Vec3 d = (w.b - w.a).normalized();
      for (double u = c; u < len - c; u += lamps_every) {
        addOrientedBox(m, along(w, u, c / 2, h - 0.03), d, Vec3(1.2, 0.3, 0.05), lamp);
        orientedFeature(ctx, "lamp", along(w, u, c / 2, h - 0.03), d, Vec3(1.2, 0.3, 0.05));
        ctx.scene.addBlob({along(w, u, c / 2, h), 0.6, 2.5, ceiling});
      }
    }
  }
  ctx.scene.addStatic(m);
}

struct Seg2 {
  Eigen::Vector2d a, b;
};
double distToSeg(const Eigen::Vector2d& p, const Seg2& s) {
  const Eigen::Vector2d ab = s.b - s.a;
  const double u = std::clamp((p - s.a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
  return (p - (s.a + u * ab)).norm();
}

void buildCampus(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "roads", "road_width_m", "extent_min", "extent_max", "road", "kerb", "sidewalk", "grass",
                     "facades", "window", "roof", "car_body", "car_glass", "tyre", "trunk", "crown", "lamp_post",
                     "lamp_head", "buildings_per_100m", "cars_per_100m", "trees_per_100m", "lamps_every_m",
                     "warm_window_fraction", "hot_car_fraction"});
  const double rw = y.numIn(s, "road_width_m", p, 8, 2, 50);
  std::vector<Seg2> roads;
  const std::string rp = Yaml::join(p, "roads");
  if (!s["roads"] || !s["roads"].IsSequence() || s["roads"].size() == 0)
    y.fail(rp, "a list of road segments [[x0, y0], [x1, y1]]", s["roads"]);
  for (std::size_t i = 0; i < s["roads"].size(); ++i) {
    const YAML::Node r = s["roads"][i];
    const std::string ip = rp + "[" + std::to_string(i) + "]";
    if (!r.IsSequence() || r.size() != 2 || !r[0].IsSequence() || r[0].size() != 2 || !r[1].IsSequence() ||
        r[1].size() != 2)
      y.fail(ip, "a road segment [[x0, y0], [x1, y1]]", r);
    Seg2 sg;
    sg.a = Eigen::Vector2d(r[0][0].as<double>(), r[0][1].as<double>());
    sg.b = Eigen::Vector2d(r[1][0].as<double>(), r[1][1].as<double>());
    roads.push_back(sg);
  }
  const int road = ctx.material(s, "road", p), kerb = ctx.material(s, "kerb", p);
  const int sidewalk = ctx.material(s, "sidewalk", p), grass = ctx.material(s, "grass", p);
  const int window = ctx.material(s, "window", p), roof = ctx.material(s, "roof", p);
  std::vector<int> facades;
  if (!s["facades"] || !s["facades"].IsSequence() || s["facades"].size() == 0)
    y.fail(Yaml::join(p, "facades"), "a list of material names", s["facades"]);
  for (std::size_t i = 0; i < s["facades"].size(); ++i) {
    YAML::Node wrap;
    wrap["m"] = s["facades"][i];
    facades.push_back(ctx.material(wrap, "m", Yaml::join(p, "facades") + "[" + std::to_string(i) + "]"));
  }
  const int car_body = ctx.material(s, "car_body", p), car_glass = ctx.material(s, "car_glass", p);
  const int tyre = ctx.material(s, "tyre", p), trunk = ctx.material(s, "trunk", p), crown = ctx.material(s, "crown", p);
  const int lamp_post = ctx.material(s, "lamp_post", p), lamp_head = ctx.material(s, "lamp_head", p);
  const double bper = y.numIn(s, "buildings_per_100m", p, 3, 0, 50), cper = y.numIn(s, "cars_per_100m", p, 4, 0, 50);
  const double tper = y.numIn(s, "trees_per_100m", p, 5, 0, 100), lamps_every = y.numIn(s, "lamps_every_m", p, 30, 0, 1e4);
  const double warm_win = y.numIn(s, "warm_window_fraction", p, 0.15, 0, 1);
  const double hot_car = y.numIn(s, "hot_car_fraction", p, 0.3, 0, 1);

  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& r : roads) {
    lo = lo.cwiseMin(r.a).cwiseMin(r.b);
    hi = hi.cwiseMax(r.a).cwiseMax(r.b);
  }
  const Vec3 emin = y.vec3(s, "extent_min", p, Vec3(lo.x() - 60, lo.y() - 60, 0));
  const Vec3 emax = y.vec3(s, "extent_max", p, Vec3(hi.x() + 60, hi.y() + 60, 0));
  Mesh m;
  // Grass ground in 10 m tiles.
  for (double x = emin.x(); x < emax.x(); x += 10)
    for (double yy = emin.y(); yy < emax.y(); yy += 10)
      m.addQuad(v2(x, yy, 0), v2(x + 10, yy, 0), v2(x + 10, yy + 10, 0), v2(x, yy + 10, 0), grass);
  auto nearRoad = [&](const Eigen::Vector2d& q, double margin) {
    for (const auto& r : roads)
      if (distToSeg(q, r) < rw / 2 + margin) return true;
    return false;
  };
  struct Foot {
    Eigen::Vector2d c;
    double r;
  };
  std::vector<Foot> taken;
  auto free = [&](const Eigen::Vector2d& c, double r) {
    for (const auto& f : taken)
      if ((f.c - c).norm() < f.r + r) return false;
    return true;
  };

  for (const auto& r : roads) {
    const Eigen::Vector2d d2 = (r.b - r.a).normalized();
    const Eigen::Vector2d n2(-d2.y(), d2.x());
    const double len = (r.b - r.a).norm();
    const Vec3 d(d2.x(), d2.y(), 0), n(n2.x(), n2.y(), 0);
    auto P = [&](double u, double off, double z) {
      const Eigen::Vector2d q = r.a + d2 * u + n2 * off;
      return Vec3(q.x(), q.y(), z);
    };
    // Asphalt (extended by half a width so crossings are covered), in 10 m pieces.
    for (double u = -rw / 2; u < len + rw / 2; u += 10) {
      const double u1 = std::min(len + rw / 2, u + 10);
      m.addQuad(P(u, -rw / 2, 0.01), P(u1, -rw / 2, 0.01), P(u1, rw / 2, 0.01), P(u, rw / 2, 0.01), road);
    }
    for (int side = -1; side <= 1; side += 2) {
      // Kerb and pavement, interrupted at crossings.
      for (double u = 0; u < len; u += 5) {
        const double u1 = std::min(len, u + 5);
        const Eigen::Vector2d mid = r.a + d2 * (0.5 * (u + u1)) + n2 * (side * (rw / 2 + 0.1));
        bool crossing = false;
        for (const auto& o : roads)
          if (&o != &r && distToSeg(mid, o) < rw / 2 + 0.5) crossing = true;
        if (crossing) continue;
        addOrientedBox(m, P(0.5 * (u + u1), side * (rw / 2 + 0.1), 0.075), d, Vec3(u1 - u, 0.2, 0.15), kerb);
        m.addQuad(P(u, side * (rw / 2 + 0.2), 0.15), P(u1, side * (rw / 2 + 0.2), 0.15),
                  P(u1, side * (rw / 2 + 3.0), 0.15), P(u, side * (rw / 2 + 3.0), 0.15), sidewalk);
      }
      // Buildings set back from the road.
      const int nb = int(std::round(len / 100.0 * bper));
      for (int k = 0; k < nb * 3 && k < 200; ++k) {
        const double bw = ctx.uniform(12, 35), bd = ctx.uniform(10, 22), bh = ctx.uniform(5, 18);
        const double u = ctx.uniform(0, len);
        const double off = side * (rw / 2 + ctx.uniform(7, 14) + bd / 2);
        const Eigen::Vector2d c2 = r.a + d2 * u + n2 * off;
        const double rad = 0.5 * std::hypot(bw, bd);
        if (nearRoad(c2, rad + 2.0) || !free(c2, rad)) continue;
        if (int(taken.size()) > 0 && k >= nb * 3) break;
        taken.push_back({c2, rad});
        const int fac = facades[std::size_t(ctx.uniform(0, facades.size() - 1e-9))];
        const SE3 Tb(SO3::fromRPY(0, 0, std::atan2(d2.y(), d2.x())), Vec3(c2.x(), c2.y(), bh / 2));
        Mesh b;
        // Walls in 3 m tiles (material detail), roof.
        const Vec3 hs(bw / 2, bd / 2, bh / 2);
        const Vec3 corners[4] = {Vec3(-hs.x(), -hs.y(), 0), Vec3(hs.x(), -hs.y(), 0), Vec3(hs.x(), hs.y(), 0),
                                 Vec3(-hs.x(), hs.y(), 0)};
        for (int f = 0; f < 4; ++f) {
          const Vec3 a = corners[f], e = corners[(f + 1) % 4];
          const double fl = (e - a).norm();
          const Vec3 fd = (e - a) / fl;
          const Vec3 out = Vec3(fd.y(), -fd.x(), 0);
          const int nt = std::max(1, int(fl / 3));
          AnomalySite site;
          site.corner = Tb * (a + Vec3(0, 0, -hs.z()));
          site.along = Tb.rotation() * fd;
          site.normal = Tb.rotation() * out;
          site.length_m = fl;
          site.height_m = bh;
          site.material = fac;
          ctx.scene.addAnomalySite(site);
          for (int t = 0; t < nt; ++t) {
            const Vec3 q0 = a + fd * (fl * t / nt), q1 = a + fd * (fl * (t + 1) / nt);
            b.addQuad(Tb * (q0 + Vec3(0, 0, -hs.z())), Tb * (q1 + Vec3(0, 0, -hs.z())), Tb * (q1 + Vec3(0, 0, hs.z())),
                      Tb * (q0 + Vec3(0, 0, hs.z())), fac);
          }
          // Windows: rows per storey, 3 m spacing, slightly proud of the wall.
          for (double z = 1.0; z + 1.4 < bh - 0.5; z += 3.2) {
            for (double u2 = 1.5; u2 + 1.2 < fl - 0.5; u2 += 3.0) {
              const Vec3 w0 = a + fd * u2 + out * 0.02 + Vec3(0, 0, z - hs.z());
              const Vec3 w1 = w0 + fd * 1.4;
              b.addQuad(Tb * w0, Tb * w1, Tb * (w1 + Vec3(0, 0, 1.4)), Tb * (w0 + Vec3(0, 0, 1.4)), window);
              feature(ctx, "window", Tb * w0, Tb * (w1 + Vec3(0, 0, 1.4)), 0.02);
              if (ctx.uniform(0, 1) < warm_win)
                ctx.scene.addBlob({Tb * (w0 + fd * 0.7 + Vec3(0, 0, 1.6)), 0.5, ctx.uniform(1.5, 4.0), fac});
            }
          }
        }
        b.addQuad(Tb * Vec3(-hs.x(), -hs.y(), hs.z()), Tb * Vec3(hs.x(), -hs.y(), hs.z()),
                  Tb * Vec3(hs.x(), hs.y(), hs.z()), Tb * Vec3(-hs.x(), hs.y(), hs.z()), roof);
        m.append(b);
      }
      // Parked cars in the parking lane.
      const int nc = int(std::round(len / 100.0 * cper));
      for (int k = 0; k < nc; ++k) {
        const double u = ctx.uniform(8, std::max(9.0, len - 8));
        const Eigen::Vector2d c2 = r.a + d2 * u + n2 * (side * (rw / 2 - 1.1));
        if (!free(c2, 2.4)) continue;
        bool crossing = false;
        for (const auto& o : roads)
          if (&o != &r && distToSeg(c2, o) < rw / 2 + 4) crossing = true;
        if (crossing) continue;
        taken.push_back({c2, 2.4});
        const double yaw = std::atan2(d2.y(), d2.x()) + (side < 0 ? 0 : M_PI);
        const SE3 Tc(SO3::fromRPY(0, 0, yaw), Vec3(c2.x(), c2.y(), 0));
        m.addBox(Tc * SE3(SO3(), Vec3(0, 0, 0.7)), Vec3(4.4, 1.8, 0.8), car_body);
        feature(ctx, "car", Tc * SE3(SO3(), Vec3(0, 0, 0.8)), Vec3(4.6, 2.0, 1.6));
        m.addBox(Tc * SE3(SO3(), Vec3(-0.3, 0, 1.35)), Vec3(2.4, 1.6, 0.55), car_glass);
        for (int wx = -1; wx <= 1; wx += 2)
          for (int wy = -1; wy <= 1; wy += 2)
            m.addCylinder(Tc * Vec3(wx * 1.35, wy * 0.8, 0.33), Tc * Vec3(wx * 1.35, wy * 0.95, 0.33), 0.33, tyre, 10);
        if (ctx.uniform(0, 1) < hot_car) {
          ctx.scene.addBlob({Tc * Vec3(1.8, 0, 0.9), 0.6, ctx.uniform(8, 20), car_body});  // engine bay
          ctx.scene.addBlob({Tc * Vec3(-2.2, 0.5, 0.35), 0.15, 25, -1});                 // exhaust
        }
      }
      // Trees on the verge and lamp posts at the kerb.
      const int nt = int(std::round(len / 100.0 * tper));
      for (int k = 0; k < nt; ++k) {
        const double u = ctx.uniform(3, std::max(4.0, len - 3));
        const Eigen::Vector2d c2 = r.a + d2 * u + n2 * (side * (rw / 2 + ctx.uniform(4.0, 6.0)));
        const double cr = ctx.uniform(1.3, 2.6);
        if (nearRoad(c2, 1.0) || !free(c2, 0.5)) continue;
        taken.push_back({c2, 0.8});
        const double th = ctx.uniform(2.0, 3.2);
        m.addCylinder(Vec3(c2.x(), c2.y(), 0), Vec3(c2.x(), c2.y(), th + cr * 0.5), ctx.uniform(0.12, 0.25), trunk, 8);
        m.addSphere(Vec3(c2.x(), c2.y(), th + cr), cr, crown, 1);
        feature(ctx, "tree", Vec3(c2.x(), c2.y(), 0), Vec3(c2.x(), c2.y(), th + 2 * cr), cr);
      }
      if (lamps_every > 0)
        for (double u = ctx.uniform(5, lamps_every); u < len - 2; u += lamps_every) {
          const Vec3 base = P(u, side * (rw / 2 + 0.6), 0.15);
          m.addCylinder(base, base + Vec3(0, 0, 6.0), 0.08, lamp_post, 8);
          const Vec3 head = base + Vec3(0, 0, 6.0) - n * side * 1.2;
          m.addCylinder(base + Vec3(0, 0, 5.9), head, 0.05, lamp_post, 6);
          addOrientedBox(m, head - Vec3(0, 0, 0.1), d, Vec3(0.5, 0.25, 0.15), lamp_head);
          feature(ctx, "lamp_post", base, head, 0.3);
        }
    }
  }
  ctx.scene.addStatic(m);
}

void buildRoom(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "min", "max", "wall", "floor", "ceiling", "tile_m"});
  const Vec3 a = y.vec3(s, "min", p, Vec3(-5, -5, 0)), b = y.vec3(s, "max", p, Vec3(5, 5, 3));
  const int wall = ctx.material(s, "wall", p);
  const int floor = y.has(s, "floor") ? ctx.material(s, "floor", p) : wall;
  const int ceiling = y.has(s, "ceiling") ? ctx.material(s, "ceiling", p) : wall;
  const double t = y.numIn(s, "tile_m", p, 1.0, 0.1, 100);
  Mesh m;
  auto grid = [&](const Vec3& o, const Vec3& u, const Vec3& v, int mat) {
    const int nu = std::max(1, int(std::ceil(u.norm() / t))), nv = std::max(1, int(std::ceil(v.norm() / t)));
    for (int i = 0; i < nu; ++i)
      for (int j = 0; j < nv; ++j) {
        const Vec3 q = o + u * (double(i) / nu) + v * (double(j) / nv);
        m.addQuad(q, q + u / nu, q + u / nu + v / nv, q + v / nv, mat);
      }
  };
  const Vec3 ex(b.x() - a.x(), 0, 0), ey(0, b.y() - a.y(), 0), ez(0, 0, b.z() - a.z());
  grid(a, ex, ey, floor);
  grid(a + ez, ex, ey, ceiling);
  grid(a, ex, ez, wall);
  grid(a + ey, ex, ez, wall);
  grid(a, ey, ez, wall);
  grid(a + ex, ey, ez, wall);
  ctx.scene.addStatic(m);
}

void buildBoard(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "inner_corners", "square_m", "size_m", "thickness_m", "substrate", "copper", "views",
                     "move_s", "pause_s", "distance_m", "max_tilt_deg", "max_roll_deg", "hand_blob_delta_k"});
  const auto ic = y.numbers(s, "inner_corners", p, 2, {9, 7});
  const int cols = int(ic[0]), rows = int(ic[1]);
  if (cols < 2 || rows < 2 || cols > 40 || rows > 40 || ic[0] != cols || ic[1] != rows)
    y.fail(Yaml::join(p, "inner_corners"), "two integers [cols, rows] between 2 and 40", s["inner_corners"]);
  const double sq = y.numIn(s, "square_m", p, 0.08, 0.005, 1.0);
  const auto size = y.numbers(s, "size_m", p, 2, {1.0, 0.8});
  if (size[0] < (cols + 1) * sq || size[1] < (rows + 1) * sq)
    y.failMsg(Yaml::join(p, "size_m"), "board smaller than its (inner_corners + 1) * square_m pattern");
  const double th = y.numIn(s, "thickness_m", p, 0.004, 0.0005, 0.1);
  const int substrate = ctx.material(s, "substrate", p), copper = ctx.material(s, "copper", p);
  // Board frame = OpenCV object frame: origin at the first inner corner, x along columns, y along rows, z into
  // the board (the front faces -z).
  const Vec3 centre((cols - 1) * sq / 2, (rows - 1) * sq / 2, 0);
  Mesh m;
  const double W = size[0], H = size[1];
  const Vec3 c0 = centre + Vec3(-W / 2, -H / 2, 0);
  m.addBox(SE3(SO3(), centre + Vec3(0, 0, th / 2)), Vec3(W, H, th), substrate);
  // Copper squares 0.1 mm proud of the front face; (i + j) even are copper, so the corner at the origin is an
  // inner corner of the pattern.
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i <= cols; ++i) {
      if ((i + j) % 2) continue;
      const double x0 = (i - 1) * sq, y0 = (j - 1) * sq, z = -0.0001;
      m.addQuad(Vec3(x0, y0, z), Vec3(x0 + sq, y0, z), Vec3(x0 + sq, y0 + sq, z), Vec3(x0, y0 + sq, z), copper);
    }
  (void)c0;
  // Hand-held motion in front of the static rig.
  const YAML::Node traj = ctx.root["trajectory"];
  const SE3 T_world_rig = traj ? y.pose(traj, "static_pose", "trajectory", SE3()) : SE3();
  const SE3 T_world_cam = T_world_rig * Trajectory::T_rig_cam();
  const double duration = y.num(ctx.root, "duration_s", "", 60);
  const double move = y.numIn(s, "move_s", p, 1.2, 0.1, 60), pause = y.numIn(s, "pause_s", p, 1.0, 0, 60);
  const int views = y.integer(s, "views", p, std::max(2, int(duration / (move + pause)) + 1), 1, 10000);
  const auto dist = y.numbers(s, "distance_m", p, 2, {2.0, 5.0});
  const double max_tilt = y.numIn(s, "max_tilt_deg", p, 60, 0, 85) * kDeg;
  const double max_roll = y.numIn(s, "max_roll_deg", p, 15, 0, 180) * kDeg;
  KeyframeMotion motion;
  double t = 0;
  for (int v = 0; v < views; ++v) {
    const double d = ctx.uniform(dist[0], dist[1]);
    // Keep the board inside a 45 x 37 deg view with a margin.
    const double ax = std::max(0.0, d * std::tan(20 * kDeg) - W * 0.55), ay = std::max(0.0, d * std::tan(16 * kDeg) - H * 0.55);
    const Vec3 pos(ctx.uniform(-ax, ax + 1e-9), ctx.uniform(-ay, ay + 1e-9), d);
    double tx = ctx.uniform(-max_tilt, max_tilt + 1e-12), ty = ctx.uniform(-max_tilt, max_tilt + 1e-12);
    const double tn = std::hypot(tx, ty);
    if (tn > max_tilt) {
      tx *= max_tilt / tn;
      ty *= max_tilt / tn;
    }
    const SO3 R = SO3::fromRPY(tx, ty, ctx.uniform(-max_roll, max_roll + 1e-12));
    const SE3 T_cam_board(R, pos - R * centre);
    const SE3 T = T_world_cam * T_cam_board;
    motion.times_s.push_back(t);
    motion.poses.push_back(T);
    t += pause;
    motion.times_s.push_back(t);
    motion.poses.push_back(T);
    t += move;
  }
  const int obj = ctx.scene.addDynamic(m, motion);
  const double hand = y.num(s, "hand_blob_delta_k", p, 1.5);
  if (hand != 0) ctx.scene.addBlob({centre + Vec3(-W / 2, H * 0.2, 0), 0.12, hand, -1}, obj);
}

void buildPrimitive(BuildContext& ctx, const YAML::Node& s, const std::string& p, const std::string& type) {
  const Yaml& y = ctx.y;
  Mesh m;
  if (type == "box") {
    y.allowKeys(s, p, {"type", "center", "size", "rpy_deg", "material"});
    const Vec3 rpy = y.vec3(s, "rpy_deg", p, Vec3::Zero()) * kDeg;
    m.addBox(SE3(SO3::fromRPY(rpy.x(), rpy.y(), rpy.z()), y.vec3(s, "center", p, Vec3::Zero())),
             y.vec3(s, "size", p, Vec3::Ones()), ctx.material(s, "material", p));
  } else if (type == "quad") {
    y.allowKeys(s, p, {"type", "corners", "material"});
    const YAML::Node c = s["corners"];
    if (!c || !c.IsSequence() || c.size() != 4) y.fail(Yaml::join(p, "corners"), "a list of 4 points", c);
    Vec3 q[4];
    for (int i = 0; i < 4; ++i) q[i] = y.vec3(c[i], Yaml::join(p, "corners") + "[" + std::to_string(i) + "]");
    m.addQuad(q[0], q[1], q[2], q[3], ctx.material(s, "material", p));
  } else if (type == "cylinder") {
    y.allowKeys(s, p, {"type", "a", "b", "radius_m", "material", "segments"});
    m.addCylinder(y.vec3(s, "a", p, Vec3::Zero()), y.vec3(s, "b", p, Vec3::UnitZ()), y.numIn(s, "radius_m", p, 0.1, 1e-3, 1e3),
                  ctx.material(s, "material", p), y.integer(s, "segments", p, 12, 3, 256));
  } else if (type == "sphere") {
    y.allowKeys(s, p, {"type", "center", "radius_m", "material", "subdivisions"});
    m.addSphere(y.vec3(s, "center", p, Vec3::Zero()), y.numIn(s, "radius_m", p, 0.5, 1e-3, 1e4), ctx.material(s, "material", p),
                y.integer(s, "subdivisions", p, 1, 0, 4));
  } else if (type == "stairs") {
    // A straight flight along +x from `start` (the foot of the first riser): solid steps down to start.z.
    y.allowKeys(s, p, {"type", "start", "steps", "rise_m", "run_m", "width_m", "material"});
    const Vec3 a = y.vec3(s, "start", p, Vec3::Zero());
    const int n = y.integer(s, "steps", p, 12, 1, 200);
    const double rise = y.numIn(s, "rise_m", p, 0.17, 0.01, 1), run = y.numIn(s, "run_m", p, 0.28, 0.05, 2);
    const double w = y.numIn(s, "width_m", p, 1.2, 0.2, 20);
    const int mat = ctx.material(s, "material", p);
    for (int k = 0; k < n; ++k) {
      const double top = (k + 1) * rise;
      m.addBox(SE3(SO3(), a + Vec3((k + 0.5) * run, 0, top / 2)), Vec3(run, w, top), mat);
    }
  } else if (type == "ground") {
    y.allowKeys(s, p, {"type", "min", "max", "z", "material", "tile_m"});
    const Vec3 a = y.vec3(s, "min", p, Vec3(-50, -50, 0)), b = y.vec3(s, "max", p, Vec3(50, 50, 0));
    const double z = y.num(s, "z", p, 0.0), t = y.numIn(s, "tile_m", p, 5.0, 0.1, 1e4);
    const int mat = ctx.material(s, "material", p);
    for (double x = a.x(); x < b.x(); x += t)
      for (double yy = a.y(); yy < b.y(); yy += t)
        m.addQuad(v2(x, yy, z), v2(std::min(b.x(), x + t), yy, z), v2(std::min(b.x(), x + t), std::min(b.y(), yy + t), z),
                  v2(x, std::min(b.y(), yy + t), z), mat);
  }
  ctx.scene.addStatic(m);
}

}  // namespace

void buildGeometryItem(BuildContext& ctx, const YAML::Node& spec, const std::string& path) {
  ctx.y.requireMap(spec, path);
  const std::string type = ctx.y.oneOf(spec, "type", path, "",
                                       {"box", "quad", "cylinder", "sphere", "ground", "room", "tunnel", "corridor_loop",
                                        "campus", "calibration_board", "lined_tunnel", "stairs"});
  if (type == "tunnel") return buildTunnel(ctx, spec, path);
  if (type == "lined_tunnel") return buildLinedTunnel(ctx, spec, path);
  if (type == "corridor_loop") return buildCorridorLoop(ctx, spec, path);
  if (type == "campus") return buildCampus(ctx, spec, path);
  if (type == "room") return buildRoom(ctx, spec, path);
  if (type == "calibration_board") return buildBoard(ctx, spec, path);
  buildPrimitive(ctx, spec, path, type);
}

}  // namespace thermomap::sim::detail
