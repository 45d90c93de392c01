#include "thermomap/tracking/direct_aligner.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <cmath>

#include "thermomap/tracking/joint_alignment.h"
#include "thermomap/tracking/robust.h"

namespace thermomap {

const int kPattern[kPatternSize][2] = {{0, -2}, {-1, -1}, {1, -1}, {-2, 0}, {0, 0}, {2, 0}, {-1, 1}, {0, 2}};

namespace {
// Eigenvalues of a symmetric 6x6 (joint_alignment.h's Jacobi solver).
Vec6 symmetricEigenvalues(const Mat6& A) {
  Vec6 values;
  Mat6 vectors;
  symmetricEigen6(A, values, vectors);
  return values;
}

constexpr float kPatternX[kPatternSize] = {0, -1, 1, -2, 0, 2, -1, 0};
constexpr float kPatternY[kPatternSize] = {-2, -1, -1, 0, 0, 0, 1, 2};
constexpr int kMargin = 3;  // pattern radius 2 + one pixel for bilinear
constexpr int kJ = 6 * kPatternSize;

float bilinearAt(const ImageF& img, float x, float y) { return img.bilinear(x, y); }
}  // namespace

FastCamera::FastCamera(const PinholeRadTan& c)
    : fx(float(c.fx)), fy(float(c.fy)), cx(float(c.cx)), cy(float(c.cy)), k1(float(c.k1)), k2(float(c.k2)),
      p1(float(c.p1)), p2(float(c.p2)), k3(float(c.k3)), distorted(c.hasDistortion()) {}

AlignmentReference::AlignmentReference(const Pyramid& pyramid, const PinholeRadTan& camera,
                                       const CameraPoints& points)
    : camera_(camera), points_(points) {
  const int L = int(pyramid.levels.size());
  levels_.resize(std::size_t(L));
  for (int l = 0; l < L; ++l) {
    const ImageF& img = pyramid.levels[std::size_t(l)];
    const ImageF& gx = pyramid.gx[std::size_t(l)];
    const ImageF& gy = pyramid.gy[std::size_t(l)];
    const PinholeRadTan cam = camera.atLevel(l);
    Level& lv = levels_[std::size_t(l)];
    lv.width = img.width;
    lv.height = img.height;
    lv.camera = FastCamera(cam);
    std::vector<char> occupied(l > 0 ? std::size_t(img.width) * img.height : 0, 0);
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3 p = points[i].cast<double>();
      if (p.z() <= 1e-3) continue;
      const auto uv = cam.project(p);
      if (!uv) continue;
      const double u = uv->x(), v = uv->y();
      if (!(u >= kMargin && v >= kMargin && u < img.width - kMargin - 1 && v < img.height - kMargin - 1)) continue;
      if (l > 0) {
        char& o = occupied[std::size_t(int(v + 0.5)) * img.width + int(u + 0.5)];
        if (o) continue;  // coarse levels: one point per pixel is enough
        o = 1;
      }
      const Eigen::Matrix<double, 2, 3> Jpi = cam.projectJacobian(p);
      Eigen::Matrix<double, 3, 6> Jp;
      Jp.leftCols<3>() = -hat(p);
      Jp.rightCols<3>().setIdentity();
      const Eigen::Matrix<double, 2, 6> Juv = Jpi * Jp;
      lv.x.push_back(float(p.x()));
      lv.y.push_back(float(p.y()));
      lv.z.push_back(float(p.z()));
      lv.source.push_back(int(i));
      {
        // Fronto-parallel surface: d(u, v) = Jpi[:, 0:2] d(x, y), so one pixel in u / v is the columns of its inverse.
        Eigen::Matrix2d M = Jpi.leftCols<2>();
        const double det = M.determinant();
        Eigen::Matrix2d Mi = Eigen::Matrix2d::Zero();
        if (std::abs(det) > 1e-12) Mi = M.inverse();
        lv.dpix.push_back(float(Mi(0, 0)));
        lv.dpix.push_back(float(Mi(1, 0)));
        lv.dpix.push_back(0.f);
        lv.dpix.push_back(float(Mi(0, 1)));
        lv.dpix.push_back(float(Mi(1, 1)));
        lv.dpix.push_back(0.f);
      }
      const std::size_t base_v = lv.value.size();
      lv.value.resize(base_v + kPatternSize);
      const std::size_t base_j = lv.jac.size();
      lv.jac.resize(base_j + kJ);
      for (int k = 0; k < kPatternSize; ++k) {
        const float su = float(u) + float(kPattern[k][0]), sv = float(v) + float(kPattern[k][1]);
        lv.value[base_v + std::size_t(k)] = bilinearAt(img, su, sv);
        const double g0 = bilinearAt(gx, su, sv), g1 = bilinearAt(gy, su, sv);
        for (int j = 0; j < 6; ++j)
          lv.jac[base_j + std::size_t(j * kPatternSize + k)] = float(g0 * Juv(0, j) + g1 * Juv(1, j));
      }
      ++lv.n;
    }
    double mean = 0;
    for (float val : lv.value) mean += val;
    lv.mean = lv.value.empty() ? 0.f : float(mean / double(lv.value.size()));
    for (float& val : lv.value) val -= lv.mean;
  }
}

namespace {

struct Buffers {
  std::vector<float> r, it, w;  // w: IRLS weights of the last system built from this buffer
  std::vector<unsigned char> valid;
  std::vector<float> u, v;
  int nvalid = 0;
  void resize(int n) {
    r.resize(std::size_t(n) * kPatternSize);
    it.resize(std::size_t(n) * kPatternSize);
    w.resize(std::size_t(n) * kPatternSize);
    valid.resize(std::size_t(n));
    u.resize(std::size_t(n));
    v.resize(std::size_t(n));
  }
};

struct RefState {
  Buffers buf[2];
  std::vector<float> compact;
  double sigma = -1;
  double a = 1, bc = 0;        // centred affine: I_t ~ a (I_r - mean) + bc
  double a_new = 1, bc_new = 0;
  Mat6 H = Mat6::Zero();       // a^2 sum w J J^T in the reference's IC parameters
  Vec6 g = Vec6::Zero();       // a sum w J r
};

// Residuals of one reference level for T (target <- reference) and centred affine (a, bc).
void evaluate(const AlignmentReference::Level& L, const ImageF& img, const SE3& T, double a, double bc,
              Buffers& B, bool warp) {
  const Eigen::Matrix3f R = T.rotation().cast<float>();
  const Eigen::Vector3f t = T.translation().cast<float>();
  const int W = img.width, Hh = img.height;
  const float* I = img.data.data();
  const float fa = float(a), fb = float(bc);
  int offs[kPatternSize];
  for (int k = 0; k < kPatternSize; ++k) offs[k] = kPattern[k][1] * W + kPattern[k][0];
  int nvalid = 0;
  for (int i = 0; i < L.n; ++i) {
    const float px = L.x[std::size_t(i)], py = L.y[std::size_t(i)], pz = L.z[std::size_t(i)];
    const float qx = R(0, 0) * px + R(0, 1) * py + R(0, 2) * pz + t.x();
    const float qy = R(1, 0) * px + R(1, 1) * py + R(1, 2) * pz + t.y();
    const float qz = R(2, 0) * px + R(2, 1) * py + R(2, 2) * pz + t.z();
    unsigned char ok = 0;
    if (qz > 0.05f) {
      float u, v;
      L.camera.project(qx, qy, qz, u, v);
      B.u[std::size_t(i)] = u;
      B.v[std::size_t(i)] = v;
      if (u >= float(kMargin - 1) && v >= float(kMargin - 1) && u < float(W - kMargin) && v < float(Hh - kMargin)) {
        float* __restrict rr = B.r.data() + std::size_t(i) * kPatternSize;
        float* __restrict tt = B.it.data() + std::size_t(i) * kPatternSize;
        const float* __restrict ref = L.value.data() + std::size_t(i) * kPatternSize;
        // Local affine map of the warp: where one reference pixel step in u and in v lands in the target.
        // Within a tenth of a pixel of the fixed offsets over the pattern, those are used (frames close to
        // their keyframe); beyond it each pattern pixel is interpolated where it lands.
        bool use_fixed = !warp;
        float a00 = 1.f, a10 = 0.f, a01 = 0.f, a11 = 1.f;
        if (warp) {
          const float* d = L.dpix.data() + std::size_t(i) * 6;
          float u1, v1;
          L.camera.project(qx + 2.f * (R(0, 0) * d[0] + R(0, 1) * d[1] + R(0, 2) * d[2]),
                           qy + 2.f * (R(1, 0) * d[0] + R(1, 1) * d[1] + R(1, 2) * d[2]),
                           qz + 2.f * (R(2, 0) * d[0] + R(2, 1) * d[1] + R(2, 2) * d[2]), u1, v1);
          a00 = 0.5f * (u1 - u);
          a10 = 0.5f * (v1 - v);
          L.camera.project(qx + 2.f * (R(0, 0) * d[3] + R(0, 1) * d[4] + R(0, 2) * d[5]),
                           qy + 2.f * (R(1, 0) * d[3] + R(1, 1) * d[4] + R(1, 2) * d[5]),
                           qz + 2.f * (R(2, 0) * d[3] + R(2, 1) * d[4] + R(2, 2) * d[5]), u1, v1);
          a01 = 0.5f * (u1 - u);
          a11 = 0.5f * (v1 - v);
          // Largest displacement of a pattern pixel (radius 2) from its fixed offset.
          const float dev = std::max(std::max(std::abs(a00 - 1.f), std::abs(a11 - 1.f)),
                                     std::max(std::abs(a01), std::abs(a10)));
          use_fixed = 2.f * dev < 0.1f;
        }
        if (use_fixed) {
          const int ix = int(u), iy = int(v);
          const float ax = u - float(ix), ay = v - float(iy);
          const float w00 = (1.f - ax) * (1.f - ay), w01 = ax * (1.f - ay), w10 = (1.f - ax) * ay, w11 = ax * ay;
          const float* base = I + std::size_t(iy) * W + ix;
          for (int k = 0; k < kPatternSize; ++k) {
            const float* s = base + offs[k];
            const float val = w00 * s[0] + w01 * s[1] + w10 * s[W] + w11 * s[W + 1];
            tt[k] = val;
            rr[k] = val - (fa * ref[k] + fb);
          }
          ok = 1;
        } else {
          alignas(32) float su[kPatternSize], sv[kPatternSize];
          bool inside = true;
          for (int k = 0; k < kPatternSize; ++k) {
            su[k] = u + a00 * kPatternX[k] + a01 * kPatternY[k];
            sv[k] = v + a10 * kPatternX[k] + a11 * kPatternY[k];
            inside &= su[k] >= 0.f && sv[k] >= 0.f && su[k] < float(W - 1) && sv[k] < float(Hh - 1);
          }
          if (inside) {
            for (int k = 0; k < kPatternSize; ++k) {
              const int ix = int(su[k]), iy = int(sv[k]);
              const float ax = su[k] - float(ix), ay = sv[k] - float(iy);
              const float* s = I + std::size_t(iy) * W + ix;
              const float top = s[0] + ax * (s[1] - s[0]), bottom = s[W] + ax * (s[W + 1] - s[W]);
              const float val = top + ay * (bottom - top);
              tt[k] = val;
              rr[k] = val - (fa * ref[k] + fb);
            }
            ok = 1;
          }
        }
        nvalid += ok;
      }
    }
    B.valid[std::size_t(i)] = ok;
  }
  B.nvalid = nvalid;
}

double reestimateSigma(const Buffers& B, int n, RefState& S, double nu, int iterations) {
  S.compact.resize(std::size_t(n) * kPatternSize);
  std::size_t m = 0;
  for (int i = 0; i < n; ++i) {
    if (!B.valid[std::size_t(i)]) continue;
    const float* r = B.r.data() + std::size_t(i) * kPatternSize;
    for (int k = 0; k < kPatternSize; ++k) S.compact[m + std::size_t(k)] = r[k] * r[k];
    m += kPatternSize;
  }
  if (m == 0) return S.sigma;
  double s = estimateTScaleSquared(S.compact.data(), m, nu, S.sigma > 0 ? S.sigma : 0.0, iterations);
  return std::max(s, 1e-3);
}

// The IRLS surrogate the Gauss-Newton step minimises: sum w_old r^2 with the weights of the accepted
// state, over the points valid in both states. Adds into (c_old, c_new) so a step is accepted when the new
// residuals do better under the same weights (no log() per residual, no sigma mismatch between states).
void surrogateCosts(const Buffers& old_b, const Buffers& new_b, int n, double& c_old, double& c_new) {
  double co = 0, cn = 0;
  for (int i = 0; i < n; ++i) {
    if (!old_b.valid[std::size_t(i)] || !new_b.valid[std::size_t(i)]) continue;
    const float* __restrict w = old_b.w.data() + std::size_t(i) * kPatternSize;
    const float* __restrict ro = old_b.r.data() + std::size_t(i) * kPatternSize;
    const float* __restrict rn = new_b.r.data() + std::size_t(i) * kPatternSize;
    float a = 0, b = 0;
    for (int k = 0; k < kPatternSize; ++k) {
      a += w[k] * ro[k] * ro[k];
      b += w[k] * rn[k] * rn[k];
    }
    co += a;
    cn += b;
  }
  c_old += co;
  c_new += cn;
}

// Normal equations in the reference's IC parameters and the affine proposal from the same residuals.
void buildSystem(const AlignmentReference::Level& L, Buffers& B, RefState& S, double nu,
                 const AlignmentParams& P) {
  // Vertical accumulators (one lane per pattern pixel): no horizontal sum per point, so the loops vectorise.
  alignas(32) float Hacc[21][kPatternSize] = {};
  alignas(32) float gacc[6][kPatternSize] = {};
  alignas(32) float aw[kPatternSize] = {}, av[kPatternSize] = {}, avv[kPatternSize] = {}, at[kPatternSize] = {},
                    avt[kPatternSize] = {};
  const float sig = float(S.sigma), fnu = float(nu);
  const float inv_s2 = 1.f / (sig * sig);
  for (int i = 0; i < L.n; ++i) {
    if (!B.valid[std::size_t(i)]) continue;
    const float* __restrict rr = B.r.data() + std::size_t(i) * kPatternSize;
    const float* __restrict tt = B.it.data() + std::size_t(i) * kPatternSize;
    const float* __restrict ref = L.value.data() + std::size_t(i) * kPatternSize;
    const float* __restrict J = L.jac.data() + std::size_t(i) * kJ;
    float* __restrict w = B.w.data() + std::size_t(i) * kPatternSize;
    alignas(32) float wr[kPatternSize];
    for (int k = 0; k < kPatternSize; ++k) {
      w[k] = (fnu + 1.f) / (fnu + rr[k] * rr[k] * inv_s2);
      wr[k] = w[k] * rr[k];
      aw[k] += w[k];
      av[k] += w[k] * ref[k];
      avv[k] += w[k] * ref[k] * ref[k];
      at[k] += w[k] * tt[k];
      avt[k] += w[k] * ref[k] * tt[k];
    }
    int h = 0;
    for (int r0 = 0; r0 < 6; ++r0) {
      const float* __restrict Jr = J + r0 * kPatternSize;
      alignas(32) float wj[kPatternSize];
      for (int k = 0; k < kPatternSize; ++k) {
        gacc[r0][k] += Jr[k] * wr[k];
        wj[k] = Jr[k] * w[k];
      }
      for (int c0 = r0; c0 < 6; ++c0, ++h) {
        const float* __restrict Jc = J + c0 * kPatternSize;
        for (int k = 0; k < kPatternSize; ++k) Hacc[h][k] += wj[k] * Jc[k];
      }
    }
  }
  double Hs[21], gs[6];
  for (int h = 0; h < 21; ++h) {
    double a = 0;
    for (int k = 0; k < kPatternSize; ++k) a += Hacc[h][k];
    Hs[h] = a;
  }
  for (int r0 = 0; r0 < 6; ++r0) {
    double a = 0;
    for (int k = 0; k < kPatternSize; ++k) a += gacc[r0][k];
    gs[r0] = a;
  }
  double sw = 0, sv = 0, svv = 0, st = 0, svt = 0;
  for (int k = 0; k < kPatternSize; ++k) {
    sw += aw[k];
    sv += av[k];
    svv += avv[k];
    st += at[k];
    svt += avt[k];
  }
  int h = 0;
  for (int r0 = 0; r0 < 6; ++r0)
    for (int c0 = r0; c0 < 6; ++c0) {
      S.H(r0, c0) = S.H(c0, r0) = S.a * S.a * Hs[h];
      ++h;
    }
  for (int r0 = 0; r0 < 6; ++r0) S.g(r0) = S.a * gs[r0];
  S.a_new = S.a;
  S.bc_new = S.bc;
  if (sw > 0) {
    if (P.affine) {
      const double prior = P.affine_gain_prior * sw;
      Eigen::Matrix2d M;
      M << svv + prior, sv, sv, sw;
      const Eigen::Vector2d rhs(svt + prior, st);
      const Eigen::Vector2d ab = M.ldlt().solve(rhs);
      if (std::isfinite(ab(0)) && std::isfinite(ab(1)) && ab(0) > 0.5 && ab(0) < 2.0) {
        S.a_new = ab(0);
        S.bc_new = ab(1);
      }
    } else {
      S.a_new = 1.0;
      S.bc_new = (st - sv) / sw;  // offset only: keeps the level mean matched
    }
  }
}

}  // namespace

struct DirectAligner::Impl {
  std::vector<RefState> states;
};

DirectAligner::DirectAligner() : impl_(std::make_unique<Impl>()) {}
DirectAligner::~DirectAligner() = default;

AlignmentResult DirectAligner::align(const AlignmentReference& ref, const Pyramid& target, const SE3& initial,
                                     const Affine& initial_affine, const AlignmentParams& params,
                                     bool want_pixels) {
  return alignWindow({&ref}, {SE3()}, target, initial, {initial_affine}, params, want_pixels);
}

AlignmentResult DirectAligner::alignWindow(const std::vector<const AlignmentReference*>& refs,
                                           const std::vector<SE3>& T_world_ref, const Pyramid& target,
                                           const SE3& initial_T_cam_world, const std::vector<Affine>& initial_affine,
                                           const AlignmentParams& params, bool want_pixels) {
  AlignmentResult res;
  res.T_cam_world = initial_T_cam_world;
  const std::size_t nref = refs.size();
  res.affine.assign(nref, Affine{});
  if (nref == 0) return res;
  auto& states = impl_->states;
  if (states.size() < nref) states.resize(nref);
  int coarsest = int(target.levels.size()) - 1;
  for (const auto* r : refs) coarsest = std::min(coarsest, r->levels() - 1);
  if (params.coarsest_level >= 0) coarsest = std::min(coarsest, params.coarsest_level);
  const int finest = std::clamp(params.finest_level, 0, std::max(coarsest, 0));
  for (std::size_t i = 0; i < nref; ++i) {
    RefState& S = states[i];
    S.sigma = -1;
    const Affine init = i < initial_affine.size() ? initial_affine[i] : Affine{};
    S.a = init.a;
    // Uncentred b -> centred per level (set at each level below).
    S.bc = 0;
  }
  SE3 X = initial_T_cam_world;
  std::vector<Affine> aff(nref);
  for (std::size_t i = 0; i < nref; ++i) aff[i] = i < initial_affine.size() ? initial_affine[i] : Affine{};
  Mat6 Htot = Mat6::Zero();
  std::vector<SE3> Ti(nref);

  // Stages: coarse to fine, and at the finest level optionally first with a heavier-tailed-free (larger nu)
  // t-distribution: with nu = 5 the weights lock the solution near where the coarse levels left it (the
  // coarse images mix near and far surfaces and come out short in translation); a nearly quadratic pass
  // first lets the fine level pull the solution to its own minimum, then nu = 5 rejects the outliers.
  struct Stage {
    int level;
    double nu;
  };
  std::vector<Stage> stages;
  for (int l = coarsest; l >= finest; --l) {
    if (l == std::min(finest + params.gnc_level, coarsest) && params.finest_gnc_nu > params.nu)
      stages.push_back({l, params.finest_gnc_nu});
    stages.push_back({l, params.nu});
  }
  double prev_nu = params.nu;
  for (std::size_t si = 0; si < stages.size(); ++si) {
    const int l = stages[si].level;
    const double nu = stages[si].nu;
    const bool last_stage = si + 1 == stages.size();
    const bool nu_changed = nu != prev_nu;
    prev_nu = nu;
    const ImageF& img = target.levels[std::size_t(l)];
    int cur = 0;
    auto evalAll = [&](const SE3& Xc, int slot) {
      for (std::size_t i = 0; i < nref; ++i) {
        const auto& L = refs[i]->level(l);
        RefState& S = states[i];
        S.buf[slot].resize(L.n);
        const double a = slot == cur ? S.a : S.a_new;
        const double bc = slot == cur ? S.bc : S.bc_new;
        evaluate(L, img, Xc * T_world_ref[i], a, bc, S.buf[slot], params.warp_pattern);
      }
    };
    // (old, new) surrogate costs of the candidate in `slot` against the accepted state in `cur`.
    auto compare = [&](int slot, double& c_old, double& c_new) {
      c_old = c_new = 0;
      int lost = 0;
      for (std::size_t i = 0; i < nref; ++i) {
        const auto& L = refs[i]->level(l);
        RefState& S = states[i];
        if (S.sigma <= 0) continue;
        surrogateCosts(S.buf[cur], S.buf[slot], L.n, c_old, c_new);
        lost += std::max(0, S.buf[cur].nvalid - S.buf[slot].nvalid);
      }
      return lost;
    };
    auto buildAll = [&](const SE3& Xc) {
      Htot.setZero();
      Vec6 gtot = Vec6::Zero();
      for (std::size_t i = 0; i < nref; ++i) {
        const auto& L = refs[i]->level(l);
        RefState& S = states[i];
        if (S.buf[cur].nvalid == 0 || S.sigma <= 0) continue;
        buildSystem(L, S.buf[cur], S, nu, params);
        const Mat6 A = (Xc * T_world_ref[i]).inverse().adjoint();
        Htot += A.transpose() * S.H * A;
        gtot += A.transpose() * S.g;
      }
      return gtot;
    };
    // The prior in the photometric system's units (sum w r^2, i.e. information * sigma^2), per valid pattern
    // pixel count independent: the t scale of the first reference at this level.
    const Mat6 Lprior = Mat6(params.prior_information.asDiagonal()) + params.prior_matrix;
    auto priorScale = [&]() { return states[0].sigma > 0 ? states[0].sigma * states[0].sigma : 1.0; };
    // Joint alignment: the geometric term's normal equations at the accepted state (information units), and
    // the degeneracy split of this level (each term loses the directions it does not see and the other does).
    GeometricTerm* geo = l <= params.geometry_coarsest_level || params.photometric_weight <= 0 ? params.geometry : nullptr;
    const double wp = geo ? params.photometric_weight : 1.0, wg = params.geometric_weight;
    Mat6 Hg = Mat6::Zero();
    Vec6 gg = Vec6::Zero();
    double cg = 0;
    // The geometric term as the solve uses it: with the rotation covariance of the sweep's move to this frame
    // (GeometricTerm::transportRad) added, H_e = (H^-1 + S)^-1 = H (I + S H)^-1 and g_e = (I + H S)^-1 g: the same
    // step from the term alone, held no tighter than the move is known (JointParams::transport_sigma_degps).
    // The guard (JointParams::transport_guard): in each eigen-direction u of the sweep's rotation information
    // (eigenvalue h), the covariance is scaled by f = min(1, p / (k c)), with p = u' P u the image's rotation
    // information there (in the same units) and c = h / (1 + tr^2 h) the capped sweep's: where the image is blank
    // or weak, the sweep keeps the rotation it holds.
    Mat6 Hge = Mat6::Zero();
    Vec6 gge = Vec6::Zero();
    auto withTransport = [&]() {
      Hge = Hg;
      gge = gg;
      const double tr = geo ? geo->transportRad() : 0.0;
      if (!(tr > 0)) return;
      Mat6 S = Mat6::Zero();
      const double k = geo->params().transport_guard;
      if (k > 0 && wg > 0) {
        const Mat3 Grr = 0.5 * (Hg.topLeftCorner<3, 3>() + Hg.topLeftCorner<3, 3>().transpose());
        const Mat3 Prr = (wp / (wg * priorScale())) * Htot.topLeftCorner<3, 3>();
        const Eigen::SelfAdjointEigenSolver<Mat3> es(Grr);
        Mat3 Srr = Mat3::Zero();
        bool full = true;  // the image at least k times the capped sweep in every direction: the plain cap
        for (int i = 0; i < 3; ++i) {
          const Vec3 u = es.eigenvectors().col(i);
          const double h = std::max(es.eigenvalues()(i), 0.0);
          const double c = h / (1.0 + tr * tr * h);
          const double f = c > 0 ? std::clamp(u.dot(Prr * u) / (k * c), 0.0, 1.0) : 1.0;
          full = full && f >= 1.0;
          Srr += (tr * tr * f) * (u * u.transpose());
        }
        if (full) S.topLeftCorner<3, 3>().diagonal().setConstant(tr * tr);
        else S.topLeftCorner<3, 3>() = Srr;
      } else {
        S.topLeftCorner<3, 3>().diagonal().setConstant(tr * tr);
      }
      const Mat6 A = Mat6::Identity() + S * Hg;
      const Mat6 Ai = A.fullPivLu().inverse();
      const Mat6 He = Hg * Ai;
      Hge = 0.5 * (He + He.transpose());
      gge = Ai.transpose() * gg;
    };
    DegeneracySplit split;
    auto splitNow = [&]() {
      const double s2 = priorScale();
      double length_m = params.degeneracy_length_m;
      if (geo->params().degeneracy_length_from_range) length_m = std::max(length_m, geo->leverArmM());
      split = splitDegenerate(wp * Htot / s2, wg * Hg, length_m, params.degeneracy_ratio);
      if (!params.hand_photometric) {
        split.Pa = Mat6::Identity();
        split.handed_a = 0;
      }
    };
    // Affine state in centred form for this level.
    for (std::size_t i = 0; i < nref; ++i) {
      RefState& S = states[i];
      const double m = refs[i]->level(l).mean;
      S.a = aff[i].a;
      S.bc = aff[i].b + aff[i].a * m;
      S.a_new = S.a;
      S.bc_new = S.bc;
    }
    evalAll(X, cur);
    for (std::size_t i = 0; i < nref; ++i) {
      RefState& S = states[i];
      S.sigma = reestimateSigma(S.buf[cur], refs[i]->level(l).n, S, nu, S.sigma <= 0 ? 30 : (nu_changed ? 5 : 2));
    }
    Vec6 g = buildAll(X);
    if (geo) {
      geo->associate(X);
      geo->linearize(X, Hg, gg, cg, true);
      withTransport();
    }
    if (params.affine) {
      // The brightness first, at the current pose: after a NUC the offset jumps and every residual carries
      // it; a pose step taken from those residuals (weighted nearly quadratically in the first finest-level
      // pass) can run far before the alternation has corrected b.
      const int other = 1 - cur;
      evalAll(X, other);
      double c_old = 0, c_new = 0;
      compare(other, c_old, c_new);
      if (c_new < c_old && std::isfinite(c_new)) {
        cur = other;
        for (std::size_t i = 0; i < nref; ++i) {
          states[i].a = states[i].a_new;
          states[i].bc = states[i].bc_new;
        }
        g = buildAll(X);
      }
    }
    if (geo) splitNow();
    double lambda = params.initial_lambda;
    int rejects = 0;
    const int max_it = nu != params.nu ? std::min(params.max_iterations, params.finest_gnc_iterations) : params.max_iterations;
    for (int it = 0; it < max_it; ++it) {
      ++res.iterations;
      Mat6 Hd = Htot;
      Vec6 gp = g;
      if (geo) {
        const double s2 = priorScale();
        Hd = wp * (split.Pa.transpose() * Htot * split.Pa) + (s2 * wg) * (split.Pb.transpose() * Hge * split.Pb);
        gp = wp * (split.Pa.transpose() * g) + (s2 * wg) * (split.Pb.transpose() * gge);
      }
      {
        const Vec6 dg = Hd.diagonal();
        for (int d = 0; d < 6; ++d) Hd(d, d) += lambda * dg(d) + 1e-9;
      }
      if (params.use_prior) {
        const Vec6 e = (X * params.prior_center.inverse()).log();
        const double s2 = priorScale();
        Hd += s2 * Lprior;
        gp += s2 * (Lprior * e);
      }
      const Vec6 eps = -Hd.ldlt().solve(gp);
      if (!eps.allFinite()) break;
      const SE3 Xn = SE3::exp(eps) * X;
      const int other = 1 - cur;
      evalAll(Xn, other);
      double c_old = 0, c_new = 0;
      const int lost_points = compare(other, c_old, c_new);
      int valid_before = 0;
      for (std::size_t i = 0; i < nref; ++i) valid_before += states[i].buf[cur].nvalid;
      // A step that moves a quarter of the points out of the image "improves" the cost over those that are
      // left: it is a divergence, not a descent.
      if (lost_points * 4 > valid_before && wp > 0) c_new = std::numeric_limits<double>::infinity();
      if (geo) {
        const double s2 = priorScale();
        c_old = wp * c_old + s2 * wg * cg;
        if (geo->transportRad() > 0) {
          // The term with the move's covariance has no residuals of its own: its quadratic model at X.
          c_new = wp * c_new + s2 * wg * (cg + 2.0 * gge.dot(eps) + eps.dot(Hge * eps));
        } else {
          c_new = wp * c_new + s2 * wg * geo->cost(Xn);
        }
      }
      if (params.use_prior) {
        const double s2 = priorScale();
        const Vec6 eo = (X * params.prior_center.inverse()).log(), en = (Xn * params.prior_center.inverse()).log();
        c_old += s2 * eo.dot(Lprior * eo);
        c_new += s2 * en.dot(Lprior * en);
      }
      if (c_new <= c_old && std::isfinite(c_new)) {
        cur = other;
        X = Xn;
        for (std::size_t i = 0; i < nref; ++i) {
          RefState& S = states[i];
          S.a = S.a_new;
          S.bc = S.bc_new;
          S.sigma = reestimateSigma(S.buf[cur], refs[i]->level(l).n, S, nu, 1);  // converges over iterations
        }
        g = buildAll(X);
        if (geo) {
          geo->linearize(X, Hg, gg, cg, true);
          withTransport();
        }
        lambda = std::max(lambda * 0.3, 1e-9);
        rejects = 0;
        if (eps.norm() < params.convergence_eps) {
          if (last_stage) res.converged = true;
          break;
        }
      } else {
        lambda = std::max(lambda * 10.0, 1e-4);
        if (++rejects >= 2)
          for (std::size_t i = 0; i < nref; ++i) {  // the affine proposal may be what fails: keep it fixed
            states[i].a_new = states[i].a;
            states[i].bc_new = states[i].bc;
          }
        if (lambda > 1e3) {
          if (last_stage) res.converged = true;  // no descent left at this level
          break;
        }
      }
    }
    for (std::size_t i = 0; i < nref; ++i) {
      const RefState& S = states[i];
      const double m = refs[i]->level(l).mean;
      aff[i].a = S.a;
      aff[i].b = S.bc - S.a * m;
    }
    if (last_stage) {
      // Final statistics from the accepted state.
      res.points = 0;
      res.valid = 0;
      double r2 = 0;
      std::size_t npix = 0, nin = 0;
      Mat6 info = Mat6::Zero();
      const double scale = double(1 << l);
      for (std::size_t i = 0; i < nref; ++i) {
        const auto& L = refs[i]->level(l);
        const RefState& S = states[i];
        const Buffers& B = S.buf[cur];
        res.points += L.n;
        res.valid += B.nvalid;
        const double thr = params.inlier_threshold > 0 ? params.inlier_threshold : 3.0 * S.sigma;
        for (int p = 0; p < L.n; ++p) {
          if (!B.valid[std::size_t(p)]) continue;
          for (int k = 0; k < kPatternSize; ++k) {
            const double r = B.r[std::size_t(p) * kPatternSize + std::size_t(k)];
            r2 += r * r;
            nin += std::abs(r) < thr;
            ++npix;
          }
          if (want_pixels)
            res.tracked_pixels.emplace_back(float((B.u[std::size_t(p)] + 0.5) * scale - 0.5),
                                            float((B.v[std::size_t(p)] + 0.5) * scale - 0.5));
        }
        if (S.sigma > 0 && B.nvalid > 0) {
          const Mat6 A = (X * T_world_ref[i]).inverse().adjoint();
          info += A.transpose() * S.H * A / (S.sigma * S.sigma);
        }
      }
      res.sigma = states[0].sigma;
      res.rms = npix ? std::sqrt(r2 / double(npix)) : 0;
      res.inlier_ratio = npix ? double(nin) / double(npix) : 0;
      res.valid_ratio = res.points ? double(res.valid) / double(res.points) : 0;
      res.information = info;
      Mat6 Hc = Htot;
      if (geo) {
        splitNow();
        const double s2 = priorScale();
        Hc = wp * Htot + s2 * wg * Hg;
        res.geo_matched = geo->matched();
        res.geo_points = geo->points();
        res.geo_sigma = geo->sigma();
        res.geo_information = wg * Hg;
        res.photo_handed = split.handed_a;
        res.geo_handed = split.handed_b;
        res.photo_degenerate = split.a_degenerate;
        res.geo_degenerate = split.b_degenerate;
        res.photo_weakest = split.weakest_a;
        res.geo_weakest = split.weakest_b;
        const Vec6& u = params.motion_twist;
        // Each term alone along the motion: cost(tau) ~ c + 2 tau g.u + tau^2 u'Hu (photometric in sigma^2
        // units, so its information is H / sigma^2).
        const double hp = u.dot(Htot * u), hg = u.dot(Hge * u);
        if (u.squaredNorm() > 0 && hp > 0 && hg > 0) {
          res.shift_image_s = -g.dot(u) / hp;
          res.shift_sweep_s = -gge.dot(u) / hg;
          res.shift_info_image = wp * hp / s2;
          res.shift_info_sweep = wg * hg;
        }
      }
      const Vec6 d = Hc.diagonal();
      if ((d.array() > 0).all()) {
        const Vec6 s = d.cwiseSqrt().cwiseInverse();
        const Mat6 Hn = s.asDiagonal() * Hc * s.asDiagonal();
        const Vec6 ev = symmetricEigenvalues(Hn);
        const double lo = ev.minCoeff(), hi = ev.maxCoeff();
        res.condition = lo > 0 ? hi / lo : 1e30;
      } else {
        res.condition = 1e30;
      }
    }
  }
  res.T_cam_world = X;
  res.affine = aff;
  res.ok = res.valid >= 12 && X.translation().allFinite() && std::isfinite(res.rms);
  // The geometry alone (photometric weight 0): a pose when enough of the sweep matched the local map.
  if (params.geometry && params.photometric_weight <= 0)
    res.ok = X.translation().allFinite() && res.geo_matched >= params.geometry->params().min_matched;
  return res;
}

}  // namespace thermomap
