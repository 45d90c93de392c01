// A long uniform lined tunnel (`type: lined_tunnel`): a circular bore over a flat road deck, segmental
// (precast rings with ring and segment joints) or smooth (shotcrete), with the features of a real road or rail
// tunnel at their regular spacings: flush lamps, emergency niches, cross-passages. Every surface of the bore
// is invariant along its axis except at the niches and passages, so a LiDAR's point-to-plane alignment has no
// information along the axis between them; the thermal field of the lining (joints, slow gradient, warm and
// cold patches, moisture along the joints) is what a thermal camera can track on.
#include <algorithm>
#include <cmath>

#include "internal.h"

namespace thermomap::sim::detail {

namespace {

struct Recess {
  double x0, x1;   // along the axis
  int side;        // -1 right (y < 0), +1 left
  double height_m, depth_m;
  int back;        // material of the far wall
  int walls;       // material of the recess walls
};

}  // namespace

void buildLinedTunnel(BuildContext& ctx, const YAML::Node& s, const std::string& p) {
  const Yaml& y = ctx.y;
  y.allowKeys(s, p, {"type", "lining", "radius_m", "centre_height_m", "length_m", "facets", "section_m", "wall", "deck",
                     "end", "ring_width_m", "ring_joint_width_m", "ring_joint_delta_k", "segments_per_ring",
                     "segment_joint_delta_k", "leak_fraction", "leak_delta_k", "leak_width_m", "lamps_every_m", "lamp",
                     "lamp_angle_deg", "lamp_size_m", "lamp_depth_m", "lamp_delta_k", "niches_every_m", "niche",
                     "niche_size_m", "passages_every_m", "passage_size_m", "door", "patches", "lane_marking_delta_k"});
  const bool segmental = y.oneOf(s, "lining", p, "segmental", {"segmental", "smooth"}) == "segmental";
  const double R = y.numIn(s, "radius_m", p, 4.75, 1.0, 30);
  const double zc = y.numIn(s, "centre_height_m", p, 1.6, 0.0, R * 0.9);
  const double L = y.numIn(s, "length_m", p, 1200, 10, 20000);
  const int facets = y.integer(s, "facets", p, 64, 12, 512);
  const double sec = y.numIn(s, "section_m", p, 3.0, 0.1, 100);
  const int wall = ctx.material(s, "wall", p);
  const int deck = y.has(s, "deck") ? ctx.material(s, "deck", p) : wall;
  const int end = y.has(s, "end") ? ctx.material(s, "end", p) : wall;

  // Profile: from the right deck corner (y < 0) over the crown to the left one; angle a from the bore centre.
  const double alpha = std::asin(zc / R);
  const double a_start = M_PI + alpha, sweep = M_PI + 2 * alpha;
  std::vector<Eigen::Vector2d> prof;  // (y, z)
  for (int i = 0; i <= facets; ++i) {
    const double a = a_start - sweep * i / facets;
    prof.emplace_back(R * std::cos(a), i == 0 || i == facets ? 0.0 : zc + R * std::sin(a));
  }
  const double half_deck = std::abs(prof.front().x());
  auto P = [](double x, const Eigen::Vector2d& q) { return Vec3(x, q.x(), q.y()); };
  // Inward unit normal of facet i (towards the bore centre) and its mid point.
  auto facetNormal = [&](int i) {
    const Eigen::Vector2d m = 0.5 * (prof[i] + prof[i + 1]);
    return Vec3(0, -m.x(), zc - m.y()).normalized();
  };

  // Niches and cross-passages: recesses in the side wall from the deck up, at regular spacing.
  std::vector<Recess> recesses;
  const double niches = y.numIn(s, "niches_every_m", p, 150, 0, 10000);
  const double passages = y.numIn(s, "passages_every_m", p, 250, 0, 10000);
  const auto niche_sz = y.numbers(s, "niche_size_m", p, 3, {1.6, 2.2, 0.6});
  const auto pass_sz = y.numbers(s, "passage_size_m", p, 3, {3.0, 3.0, 8.0});
  const int niche_mat = y.has(s, "niche") ? ctx.material(s, "niche", p) : wall;
  const int door = y.has(s, "door") ? ctx.material(s, "door", p) : wall;
  if (passages > 0)
    for (double x = passages; x < L - pass_sz[0]; x += passages)
      recesses.push_back({x - pass_sz[0] / 2, x + pass_sz[0] / 2, +1, pass_sz[1], pass_sz[2], door, wall});
  if (niches > 0)
    for (double x = niches / 2; x < L - niche_sz[0]; x += niches) {
      bool clash = false;
      for (const auto& r : recesses) clash |= std::abs(0.5 * (r.x0 + r.x1) - x) < pass_sz[0] + niche_sz[0];
      if (!clash) recesses.push_back({x - niche_sz[0] / 2, x + niche_sz[0] / 2, -1, niche_sz[1], niche_sz[2], niche_mat, wall});
    }
  // Facets of the profile a recess removes: from the deck corner of its side up to its height.
  auto removedFacets = [&](const Recess& r) {
    std::pair<int, int> range;  // [first, last) facet indices
    if (r.side < 0) {
      int k = 0;
      while (k < facets && prof[k + 1].y() <= r.height_m && prof[k + 1].x() < 0) ++k;
      range = {0, std::max(k, 1)};
    } else {
      int k = facets;
      while (k > 0 && prof[k - 1].y() <= r.height_m && prof[k - 1].x() > 0) --k;
      range = {std::min(k, facets - 1), facets};
    }
    return range;
  };

  // Lining and deck, cut at the recesses.
  std::vector<double> xs;
  for (double x = 0; x < L; x += sec) xs.push_back(x);
  xs.push_back(L);
  for (const auto& r : recesses) {
    xs.push_back(r.x0);
    xs.push_back(r.x1);
  }
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end(), [](double a, double b) { return std::abs(a - b) < 1e-6; }), xs.end());
  Mesh m;
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double x0 = xs[k], x1 = xs[k + 1], xm = 0.5 * (x0 + x1);
    for (int i = 0; i < facets; ++i) {
      bool cut = false;
      for (const auto& r : recesses) {
        if (xm < r.x0 || xm > r.x1) continue;
        const auto [f0, f1] = removedFacets(r);
        cut |= i >= f0 && i < f1;
      }
      if (!cut) m.addQuad(P(x0, prof[i]), P(x1, prof[i]), P(x1, prof[i + 1]), P(x0, prof[i + 1]), wall);
    }
    m.addQuad(P(x0, {-half_deck, 0}), P(x0, {half_deck, 0}), P(x1, {half_deck, 0}), P(x1, {-half_deck, 0}), deck);
  }
  for (const auto& r : recesses) {
    const auto [f0, f1] = removedFacets(r);
    double ymax = 0;
    for (int i = f0; i <= f1; ++i) ymax = std::max(ymax, std::abs(prof[i].x()));
    const double yb = ymax + r.depth_m;
    const int top = r.side < 0 ? f1 : f0;  // profile vertex at the top of the opening
    const double zt = prof[top].y();
    auto back = [&](const Eigen::Vector2d& q) { return Eigen::Vector2d(r.side * yb, q.y()); };
    for (double x : {r.x0, r.x1})
      for (int i = f0; i < f1; ++i) m.addQuad(P(x, prof[i]), P(x, prof[i + 1]), P(x, back(prof[i + 1])), P(x, back(prof[i])), r.walls);
    m.addQuad(P(r.x0, prof[top]), P(r.x1, prof[top]), P(r.x1, back(prof[top])), P(r.x0, back(prof[top])), r.walls);
    const Eigen::Vector2d corner(r.side * half_deck, 0.0);
    m.addQuad(P(r.x0, corner), P(r.x1, corner), P(r.x1, back(corner)), P(r.x0, back(corner)), deck);
    m.addQuad(P(r.x0, {r.side * yb, 0}), P(r.x1, {r.side * yb, 0}), P(r.x1, {r.side * yb, zt}), P(r.x0, {r.side * yb, zt}), r.back);
    const Vec3 c(0.5 * (r.x0 + r.x1), r.side * yb, 0.5 * zt);
    ctx.scene.addFeature({r.depth_m > 2 ? "cross_passage" : "niche", Vec3(r.x0, std::min(r.side * ymax, r.side * yb), 0),
                          Vec3(r.x1, std::max(r.side * ymax, r.side * yb), zt)});
    // Air from the niche's equipment / the other bore warms the opening a little.
    ctx.scene.addBlob({Vec3(c.x(), r.side * ymax, 1.0), 0.8, r.depth_m > 2 ? 1.5 : 2.0, wall});
  }
  // End walls beyond the ends (a VLP-16 reaches 100 m, so the drive should stay that far from them).
  for (double xe : {-0.2, L + 0.2})
    m.addQuad(Vec3(xe, -R - 1, -0.5), Vec3(xe, R + 1, -0.5), Vec3(xe, R + 1, zc + R + 1), Vec3(xe, -R - 1, zc + R + 1), end);

  // Lamps: flush luminaires in the lining at lamp_angle_deg above the horizontal, alternating sides.
  const double lamps = y.numIn(s, "lamps_every_m", p, 25, 0, 10000);
  if (lamps > 0) {
    const int lamp = ctx.material(s, "lamp", p);
    const double la = y.numIn(s, "lamp_angle_deg", p, 40, 0, 89) * M_PI / 180;
    const auto lsz = y.numbers(s, "lamp_size_m", p, 2, {1.2, 0.35});
    const double ld = y.numIn(s, "lamp_depth_m", p, 0.02, 0.001, 0.5);
    const double dk = y.numIn(s, "lamp_delta_k", p, 3.0, -50, 50);
    int side = 1;
    for (double x = lamps / 2; x < L; x += lamps, side = -side) {
      const double a = side > 0 ? la : M_PI - la;
      int best = 0;
      for (int i = 0; i < facets; ++i) {
        const Eigen::Vector2d mid = 0.5 * (prof[i] + prof[i + 1]);
        const Eigen::Vector2d bm = 0.5 * (prof[best] + prof[best + 1]);
        if (std::abs(std::atan2(mid.y() - zc, mid.x()) - a) < std::abs(std::atan2(bm.y() - zc, bm.x()) - a)) best = i;
      }
      const Vec3 n = facetNormal(best);
      const Eigen::Vector2d mid = 0.5 * (prof[best] + prof[best + 1]);
      Mat3 Rb;
      Rb.col(0) = Vec3::UnitX();
      Rb.col(2) = n;
      Rb.col(1) = Rb.col(2).cross(Rb.col(0));
      const SE3 T(SO3(Rb), P(x, mid) + n * (ld / 2));
      m.addBox(T, Vec3(lsz[0], lsz[1], ld), lamp);
      ctx.scene.addFeature({"lamp", P(x - lsz[0] / 2, mid) - Vec3::Constant(0.3), P(x + lsz[0] / 2, mid) + Vec3::Constant(0.3)});
      ctx.scene.addBlob({P(x, mid), 0.6, dk, wall});
    }
  }
  ctx.scene.addStatic(m);

  // Thermal field of the lining. Ring joints (segmental): cold lines round every ring on each facet, segment
  // joints along each ring (staggered ring to ring). Moisture: some joints (or cracks, smooth lining) carry
  // a wet, colder streak from the crown down one side with a wet patch where it ends.
  const double ring = y.numIn(s, "ring_width_m", p, 1.5, 0.2, 10);
  const double jw = y.numIn(s, "ring_joint_width_m", p, 0.02, 0.002, 0.5);
  const double jdk = y.numIn(s, "ring_joint_delta_k", p, -0.5, -20, 20);
  const int nseg = y.integer(s, "segments_per_ring", p, 7, 0, 20);
  const double sdk = y.numIn(s, "segment_joint_delta_k", p, -0.3, -20, 20);
  const double leak_frac = y.numIn(s, "leak_fraction", p, 0.1, 0, 1);
  const double leak_dk = y.numIn(s, "leak_delta_k", p, -1.2, -20, 20);
  const double leak_w = y.numIn(s, "leak_width_m", p, 0.08, 0.005, 2);
  if (segmental) {
    LiningJoints lj;
    lj.material = wall;
    lj.x0 = 0;
    lj.x1 = L;
    lj.ring_m = ring;
    lj.sigma_m = jw;
    lj.ring_delta_k = jdk;
    lj.segments = nseg;
    lj.segment_delta_k = sdk;
    lj.centre_y = 0;
    lj.centre_z = zc;
    lj.a_start = a_start;
    lj.sweep = sweep;
    ctx.scene.addLiningJoints(lj);
  }
  for (double x = ring; x < L; x += ring) {
    if (leak_frac > 0 && ctx.uniform(0, 1) < leak_frac) {
      const double xl = segmental ? x : x + ctx.uniform(-0.5 * ring, 0.5 * ring);
      const bool right = ctx.uniform(0, 1) < 0.5;
      const int crown = facets / 2, stop = right ? int(facets * 0.12) : int(facets * 0.88);
      const double wob = segmental ? 0.0 : 0.15;
      for (int i = crown; i != stop; i += right ? -1 : 1) {
        const int j = right ? i - 1 : i + 1;
        ctx.scene.addLine({P(xl + wob * std::sin(i * 0.7), prof[i]), P(xl + wob * std::sin(j * 0.7), prof[j]), leak_w, leak_dk, wall});
      }
      ctx.scene.addBlob({P(xl, prof[stop]), ctx.uniform(0.3, 0.7), leak_dk * 0.8, wall});
    }
  }
  // Warm and cold patches on the lining: [{count, radius_m: [lo, hi], delta_k: [lo, hi]}].
  if (s["patches"]) {
    y.requireSeq(s["patches"], Yaml::join(p, "patches"));
    for (std::size_t i = 0; i < s["patches"].size(); ++i) {
      const std::string pp = Yaml::join(p, "patches") + "[" + std::to_string(i) + "]";
      const YAML::Node q = s["patches"][i];
      y.requireMap(q, pp);
      y.allowKeys(q, pp, {"count", "radius_m", "delta_k"});
      const int count = y.integer(q, "count", pp, 100, 0, 1000000);
      const auto r = y.numbers(q, "radius_m", pp, 2, {0.3, 1.0});
      const auto d = y.numbers(q, "delta_k", pp, 2, {-1.0, 1.0});
      for (int k = 0; k < count; ++k) {
        const double x = ctx.uniform(0, L), a = a_start - sweep * ctx.uniform(0.03, 0.97);
        const Vec3 c(x, R * std::cos(a), zc + R * std::sin(a));
        ctx.scene.addBlob({c, ctx.uniform(r[0], r[1] + 1e-9), ctx.uniform(d[0], d[1] + 1e-9), wall});
      }
    }
  }
  // Dashed lane markings on the deck (paint has another emissivity: a small apparent offset): 3 m dashes every 12 m
  // on the centre line.
  const double lane_dk = y.numIn(s, "lane_marking_delta_k", p, 0.0, -20, 20);
  if (lane_dk != 0)
    for (double x = 1.0; x + 3 < L; x += 12) ctx.scene.addLine({Vec3(x, 0, 0), Vec3(x + 3, 0, 0), 0.05, lane_dk, deck});
}

}  // namespace thermomap::sim::detail
