#pragma once
// Synthetic scenes for the simulator: triangle meshes with one material per triangle, procedural surface
// temperature fields, and rigid moving objects (e.g. the hand-held calibration board). Built from a YAML
// scene description (resources/scenes/*.yaml). Ray casting uses Embree behind a pimpl; no Embree type leaks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "thermomap/geometry/se3.h"

namespace thermomap::sim {

// A localised temperature anomaly on a surface: heat leak, wet patch (delta_k < 0), lamp.
struct TemperatureBlob {
  Vec3 center = Vec3::Zero();  // in the frame of the object it belongs to (world for static geometry)
  double radius_m = 0.5;       // Gaussian sigma
  double delta_k = 2.0;
  int material = -1;           // only on this material; -1 = every material
};

// A thin hot (or cold) line on surfaces near segment a-b: pipes, cables, heating conduits.
struct HotLine {
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();
  double radius_m = 0.03;  // Gaussian sigma of the distance to the segment
  double delta_k = 5.0;
  int material = -1;
};

// A planted anomaly: a sharp-edged patch of constant temperature offset on a surface, with a known shape and
// area, for measuring detection (anomalies_truth.yaml in a simulated session). Applies to surface points
// within thickness_m of its plane whose (u, v) in the plane fall inside the shape.
struct PlantedAnomaly {
  std::string id;                   // "A1", ...
  std::string kind;                 // what it stands for: thermal_bridge, missing_insulation, cable_joint, ...
  std::string shape = "rect";       // rect (size_u x size_v), disc (diameter size_u), frame (rect ring)
  Vec3 center = Vec3::Zero();       // on the surface, world frame
  Vec3 normal = Vec3::UnitX();      // unit surface normal (either side)
  Vec3 axis_u = Vec3::UnitY();      // unit, in the plane: the direction of size_u
  double size_u_m = 0.5, size_v_m = 0.5;
  double frame_width_m = 0.1;       // frame: width of the ring
  double delta_k = 3.0;             // true surface temperature offset inside the shape
  double thickness_m = 0.05;        // half thickness of the slab it applies to
  int material = -1;                // only on this material; -1 = every material
  Vec3 axisV() const { return normal.cross(axis_u).normalized(); }
  double areaM2() const;
  bool contains(const Vec3& p) const;  // inside the shape and the slab
};

// A part of the scene with its own temperature that is not an anomaly (windows, radiators, lamps, pipes, warm
// cars, painted blobs and lines): listed in anomalies_truth.yaml so an evaluation can tell a detection of a
// real scene element from a false alarm. Axis-aligned box in the world frame.
struct SceneFeature {
  std::string kind;
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
};

// A flat surface where anomalies may be planted once the trajectory is known (the campus's road-facing
// facades): the face's lower-left corner, its horizontal direction and size, its window grid.
struct AnomalySite {
  Vec3 corner = Vec3::Zero();   // ground level, world
  Vec3 along = Vec3::UnitX();   // unit, horizontal, along the face
  Vec3 normal = Vec3::UnitY();  // unit, out of the face
  double length_m = 10, height_m = 5;
  int material = -1;
  // Windows: first at window_u0_m along, every window_step_m, window_size_m wide and tall, rows from
  // window_z0_m every storey_m.
  double window_u0_m = 1.5, window_step_m = 3.0, window_size_m = 1.4, window_z0_m = 1.0, storey_m = 3.2;
};

// The joints of a segmental tunnel lining round the x axis, evaluated analytically (a 1 km tunnel has
// tens of thousands of joint segments): a ring joint every ring_m from x0, and `segments` joints along each
// ring between x0 and x1, staggered by half a segment on every other ring, at angles a_start - sweep * (j + 0.5 *
// (ring % 2)) / segments round (centre_y, centre_z). Gaussian profiles of sigma_m across the joint.
struct LiningJoints {
  int material = -1;
  double x0 = 0, x1 = 0, ring_m = 1.5, sigma_m = 0.02, ring_delta_k = -0.5;
  int segments = 0;
  double segment_delta_k = -0.3;
  double centre_y = 0, centre_z = 0, a_start = M_PI, sweep = M_PI;
  double eval(const Vec3& p) const;
};

// A stretch of steam or smoke: an axis-aligned box of obscurant. Along a ray, the fraction w = min(1, length
// inside / fade_m) of the configured amounts applies: the thermal camera sees the surface behind mixed with
// the obscurant's own temperature, contrast_loss * w of it (so image contrast falls to 1 - contrast_loss and
// gradient energy to its square once fade_m of it lies between camera and surface); the LiDAR loses a return
// with probability return_loss * w, and a kept return comes back from inside the cloud (a spurious near return)
// with probability spurious * w.
struct Obscurant {
  std::string kind = "steam";
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();
  double temp_k = 300.0;
  double contrast_loss = 0.6, return_loss = 0.4, spurious = 0.1, fade_m = 1.0;
  // Length of the ray o + s * u (u unit), s in [0, dist], inside the box; *entry_s the distance where it enters.
  double pathInside(const Vec3& o, const Vec3& u, double dist, double* entry_s = nullptr) const;
  double weight(double path_m) const { return fade_m > 0 ? std::min(1.0, path_m / fade_m) : (path_m > 0 ? 1.0 : 0.0); }
};

struct Material {
  std::string name;
  double temp_k = 293.15;            // base surface temperature at time 0
  double drift_k_per_min = 0.0;      // slow drift of this material over time
  Vec3 gradient_k_per_m = Vec3::Zero();  // smooth linear gradient (frame of the owning object)
  Vec3 gradient_origin = Vec3::Zero();
  double texture_k = 0.0;            // amplitude of a smooth procedural (value-noise) texture
  double texture_scale_m = 1.0;      // its feature size
  double emissivity = 0.95;          // thermal: apparent T mixes with the reflected ambient
  double reflectivity = 40.0;        // LiDAR calibrated reflectivity 0..255
};

// One triangle mesh in its own frame; material index per triangle.
struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<int> materials;  // one per triangle

  void addTriangle(const Vec3& a, const Vec3& b, const Vec3& c, int material);
  void addQuad(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int material);  // a b c d CCW
  // Axis-aligned in the box frame, placed by T_world_box (centre); all six faces.
  void addBox(const SE3& T_world_box, const Vec3& size, int material);
  // Capped cylinder (segments around) from a to b.
  void addCylinder(const Vec3& a, const Vec3& b, double radius, int material, int segments = 12);
  void addSphere(const Vec3& center, double radius, int material, int subdivisions = 1);
  void append(const Mesh& other);
  std::size_t triangleCount() const { return triangles.size(); }
};

// Piecewise motion of a rigid object: poses at key times, geodesic interpolation, held before/after.
struct KeyframeMotion {
  std::vector<double> times_s;
  std::vector<SE3> poses;  // T_world_object
  SE3 at(double t_s) const;
};

struct RayHit {
  bool hit = false;
  double distance_m = 0;     // along the (unit) ray
  Vec3 point_world = Vec3::Zero();
  Vec3 point_local = Vec3::Zero();  // in the frame of the object hit (== world for static geometry)
  Vec3 normal_world = Vec3::Zero(); // geometric normal, facing the ray origin
  int material = -1;
  int object = -1;           // -1 static geometry, else dynamic object index
};

class Scene {
 public:
  Scene();
  ~Scene();
  Scene(const Scene&);             // shares the (immutable after commit) geometry
  Scene& operator=(const Scene&);
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;

  // Builds a scene from YAML text or a path to a .yaml file (a string without a newline that names an
  // existing file is read as a path). `overrides_yaml` (text) is merged over it (maps merge, other values
  // replace) after the profile's own overrides (`profiles: {night: {...}}` in the scene file). Throws
  // InputError naming the key and what was expected. The returned scene is committed.
  static Scene fromYaml(const std::string& path_or_yaml, const std::string& overrides_yaml = "",
                        const std::string& profile = "day", std::uint64_t seed = 1);

  // Construction (before commit()).
  int addMaterial(const Material& m);                 // returns the material id
  int materialId(const std::string& name) const;      // -1 if unknown
  void addStatic(const Mesh& mesh);
  int addDynamic(const Mesh& mesh_in_object_frame, const KeyframeMotion& motion);  // object index
  void addBlob(const TemperatureBlob& b, int object = -1);
  void addLine(const HotLine& l, int object = -1);
  // Planted anomalies (static geometry). May be added after commit() too; then call reindexAnomalies()
  // before rendering (the BVH is not rebuilt).
  void addPlanted(const PlantedAnomaly& a);
  void reindexAnomalies();
  void addFeature(const SceneFeature& f);
  void addLiningJoints(const LiningJoints& j);  // static geometry
  void addObscurant(const Obscurant& o);
  const std::vector<Obscurant>& obscurants() const;
  void addAnomalySite(const AnomalySite& s);
  const std::vector<AnomalySite>& anomalySites() const;
  void setSky(double temp_k, double horizon_temp_k);  // zenith / horizon apparent temperature
  void setAmbient(double temp_k);                      // reflected apparent temperature (low emissivity)
  void setName(const std::string& name);
  void commit();                                       // builds the BVHs; required before queries

  // Queries (thread-safe after commit()).
  const std::string& name() const;
  const std::vector<Material>& materials() const;
  std::size_t triangleCount() const;
  std::size_t dynamicObjectCount() const;
  SE3 objectPose(int object, double time_s) const;     // T_world_object
  // True surface temperature (kelvin) of `material` at a point given in the frame of `object`.
  double temperatureK(int material, const Vec3& p_local, double time_s, int object = -1) const;
  // What a thermal camera sees there: emissivity-weighted surface + reflected ambient.
  double apparentTemperatureK(int material, const Vec3& p_local, double time_s, int object = -1) const;
  // The smooth texture term of temperatureK alone, and apparentTemperatureK with that term given (for callers
  // that evaluate the texture once for several nearby points).
  double textureK(int material, const Vec3& p_local) const;
  double apparentTemperatureK(int material, const Vec3& p_local, double time_s, int object, double texture_k) const;
  double skyTemperatureK(const Vec3& dir_world) const;
  const std::vector<PlantedAnomaly>& planted() const;
  // Features added explicitly plus one per static blob (3 sigma) and hot line (3 sigma round the segment).
  std::vector<SceneFeature> features() const;
  double ambientTemperatureK() const;
  // Nearest hit along origin + s*dir, s in [tmin, tmax]; dir need not be unit (distance is in units of |dir|
  // normalised: returned distance_m is metric). Moving objects are placed at time_s.
  RayHit intersect(const Vec3& origin, const Vec3& dir, double time_s, double tmin = 0.0,
                   double tmax = 1e4) const;
  // Batch version (Embree stream query); n rays, all at time_s. hits must have n entries.
  void intersect(std::size_t n, const Vec3* origins, const Vec3* dirs, double time_s, RayHit* hits,
                 double tmin = 0.0, double tmax = 1e4) const;

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace thermomap::sim
