/** \file kinematics/pcc_lanes.cpp
 *  \brief The out-of-line kernels of BackboneGrid: planarDistanceRangeLanes, compiled once
 *  here for the lane count the annulus checker takes (4), and points (the sdf checker's
 *  centres). They are large and fully inlined (CCPLAN_FLATTEN), and every file that includes
 *  pcc.hpp would otherwise compile them again (minutes per file in the sanitizer builds). */

#include "ccplan/kinematics/pcc.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

/** Inline every call inside the kernel (GCC, Clang): Eigen expressions left out of line pass
 *  their registers through memory, and the kernel exceeds the inliner's budget without it. */
#if defined(__GNUC__)
#define CCPLAN_FLATTEN __attribute__((flatten))
#else
#define CCPLAN_FLATTEN
#endif

namespace ccplan {

namespace {
/** \brief (a, b, c, d) as one 4-lane array, built in registers. Eigen's four-scalar
 *  constructor writes the lanes one by one to memory, and the kernel's first vector read of
 *  them then waits for a store that cannot be forwarded (perf on a Zen 4: an eighth of points'
 *  time on the instruction after that read). */
EIGEN_ALWAYS_INLINE Eigen::Array4d lanes(double a, double b, double c, double d) {
#if defined(__AVX__)
  Eigen::Array4d r;
  _mm256_storeu_pd(r.data(), _mm256_set_pd(d, c, b, a));
  return r;
#else
  return Eigen::Array4d(a, b, c, d);
#endif
}
}  // namespace

template <int N>
CCPLAN_FLATTEN bool BackboneGrid::planarDistanceRangeLanes(const double* const* q, double ox, double oy, double* lo2,
                                                        double* hi2) const {
  using L = Eigen::Array<double, N, 1>;
  if (longestBend_ > 4 * kMaxChainGroups) return false;
  const std::size_t n = bendIntervals_.size();
  // A straight bend takes the single call's other branch, and past 1e5 rad its sinCos takes
  // libm for all its lanes together: the caller's single calls then.
  for (int l = 0; l < N; ++l)
    for (std::size_t i = 0; i < n; ++i)
      if (q[l][2 * i] < kStraightTheta || !(std::abs(q[l][2 * i + 1]) <= 1e5)) return false;
  // Rows x and y of the frame's columns (r0, r1, r2), the position relative to O.
  L r0x = L::Ones(), r0y = L::Zero(), r1x = L::Zero(), r1y = L::Ones(), r2x = L::Zero(), r2y = L::Zero();
  L px = L::Constant(-ox), py = L::Constant(-oy);
  L lo = L::Constant(ox * ox + oy * oy), hi = lo;
  // The trigonometry of the current segment pair (i, k), as planarDistanceRange takes it.
  LaneTrig<N> pair[2];
  for (std::size_t i = 0; i < n; ++i) {
    if (i % 2 == 0) laneTrig<N>(q, i, std::min(i + 1, n - 1), pair);
    const LaneTrig<N>& g = pair[i % 2];
    const Segment& seg = robot_.segments()[i];
    const int nb = bendIntervals_[i];
    const L sp = g.sinPhi, cp = g.cosPhi;
    const L exx = r0x * cp + r1x * sp, exy = r0y * cp + r1y * sp;
    const L eyx = r1x * cp - r0x * sp, eyy = r1y * cp - r0y * sp;
    const L ezx = r2x, ezy = r2y;
    const L s = g.sinHalf, c = g.cosHalf;
    const L twoRadius = L::Constant(2.0 * seg.bendingLength) / g.theta;
    const L ax = twoRadius * exx, ay = twoRadius * exy, bx = twoRadius * ezx, by = twoRadius * ezy;
    const L endx = px + s * (ax * s + bx * c), endy = py + s * (ay * s + by * c);
    const L s1 = g.sinH, c1 = g.cosH;
    const L c2 = 1.0 - 2.0 * s1 * s1, s2 = 2.0 * s1 * c1;
    const L c3 = c2 * c1 - s2 * s1, s3 = s2 * c1 + c2 * s1;
    const L c4 = 1.0 - 2.0 * s2 * s2, s4 = 2.0 * s2 * c2;
    const L u1 = s1 * s1, w1 = s1 * c1, u2 = s2 * s2, w2 = s2 * c2, u3 = s3 * s3, w3 = s3 * c3;
    const L u4 = s4 * s4, w4 = s4 * c4, zero = L::Zero();
    // Points j .. j + 3 (x_m) and j - 4 .. j - 1 (x0_m), from j = 1: the single call's four
    // chains, one register per chain and coordinate.
    L x_0 = px + ax * u1 + bx * w1, y_0 = py + ay * u1 + by * w1;
    L x_1 = px + ax * u2 + bx * w2, y_1 = py + ay * u2 + by * w2;
    L x_2 = px + ax * u3 + bx * w3, y_2 = py + ay * u3 + by * w3;
    L x_3 = px + ax * u4 + bx * w4, y_3 = py + ay * u4 + by * w4;
    L x0_0 = px + ax * u3 + bx * (-w3), y0_0 = py + ay * u3 + by * (-w3);
    L x0_1 = px + ax * u2 + bx * (-w2), y0_1 = py + ay * u2 + by * (-w2);
    L x0_2 = px + ax * u1 + bx * (-w1), y0_2 = py + ay * u1 + by * (-w1);
    L x0_3 = px + ax * zero + bx * zero, y0_3 = py + ay * zero + by * zero;
    const L v = 2.0 * s4 * s4, twoCos = 2.0 * (1.0 - v);
    const L kx = v * (2.0 * px + ax), ky = v * (2.0 * py + ay);
    int j = 1;
    for (; nb - j >= 4; j += 4) {
      addLanes<N>(x_0, y_0, lo, hi);
      addLanes<N>(x_1, y_1, lo, hi);
      addLanes<N>(x_2, y_2, lo, hi);
      addLanes<N>(x_3, y_3, lo, hi);
      stepChain<N>(twoCos, kx, x_0, x0_0);
      stepChain<N>(twoCos, ky, y_0, y0_0);
      stepChain<N>(twoCos, kx, x_1, x0_1);
      stepChain<N>(twoCos, ky, y_1, y0_1);
      stepChain<N>(twoCos, kx, x_2, x0_2);
      stepChain<N>(twoCos, ky, y_2, y0_2);
      stepChain<N>(twoCos, kx, x_3, x0_3);
      stepChain<N>(twoCos, ky, y_3, y0_3);
    }
    const int rest = nb - j + 1;
    addLanes<N>(x_0, y_0, lo, hi);
    if (rest >= 2) addLanes<N>(x_1, y_1, lo, hi);
    if (rest >= 3) addLanes<N>(x_2, y_2, lo, hi);
    if (rest >= 4) addLanes<N>(x_3, y_3, lo, hi);
    // Frame at the end of the bend, rows x and y.
    const L ct = 1.0 - 2.0 * s * s, st = 2.0 * s * c;
    px = endx;
    py = endy;
    const L nxx = exx * ct - ezx * st, nxy = exy * ct - ezy * st;
    const L nzx = exx * st + ezx * ct, nzy = exy * st + ezy * ct;
    r0x = nxx * cp - eyx * sp;
    r0y = nxy * cp - eyy * sp;
    r1x = nxx * sp + eyx * cp;
    r1y = nxy * sp + eyy * cp;
    r2x = nzx;
    r2y = nzy;
    const int nr = rigidIntervals_[i];
    if (nr > 0) {
      const double t = seg.rigidLength / nr;
      for (int jr = 1; jr <= nr; ++jr) addLanes<N>(px + nzx * (t * jr), py + nzy * (t * jr), lo, hi);
      px += nzx * seg.rigidLength;
      py += nzy * seg.rigidLength;
    }
  }
  for (int l = 0; l < N; ++l) {
    lo2[l] = lo[l];
    hi2[l] = hi[l];
  }
  return true;
}

template bool BackboneGrid::planarDistanceRangeLanes<4>(const double* const*, double, double, double*, double*) const;

CCPLAN_FLATTEN void BackboneGrid::points(const Eigen::Ref<const Eigen::VectorXd>& q, double* x, double* y,
                                         double* z) const {
  using Eigen::Array4d;
  using Eigen::Vector3d;
  const auto store = [x, y, z](std::size_t k, const Vector3d& p) {
    x[k] = p.x();
    y[k] = p.y();
    z[k] = p.z();
    return true;
  };
  if (longestBend_ > 4 * kMaxChainGroups) {
    forEachPoint(q, store);
    return;
  }
  SegmentTrig g;
  segmentTrig(q, g);
  // The frame's columns (ex, ey, ez of R) and the position, as planarDistanceRange's with the
  // z row kept.
  Vector3d c0(1.0, 0.0, 0.0), c1(0.0, 1.0, 0.0), c2(0.0, 0.0, 1.0), p = Vector3d::Zero();
  x[0] = y[0] = z[0] = 0.0;
  std::size_t k = 1;
  for (std::size_t i = 0; i < bendIntervals_.size(); ++i) {
    const Segment& seg = robot_.segments()[i];
    const double theta = q[2 * i];
    const int nb = bendIntervals_[i];
    const double sp = g.sinPhi[i], cp = g.cosPhi[i];
    const bool straight = theta < kStraightTheta;
    const double s = straight ? 0.0 : g.sinHalf[i], c = straight ? 1.0 : g.cosHalf[i];
    Vector3d ex, ez;
    bendFrame(c0, c1, c2, sp, cp, s, c, ex, ez);
    const Vector3d& newZ = c2;
    const Vector3d start = p;
    if (straight) {
      const double du = seg.bendingLength / nb;
      for (int j = 1; j <= nb; ++j, ++k) store(k, start + ez * (du * j));
      p = start + ez * seg.bendingLength;
    } else {
      const double twoRadius = 2.0 * seg.bendingLength / theta;
      const Vector3d A = twoRadius * ex, B = twoRadius * ez;
      p = start + s * (A * s + B * c);
      // Point j is start + A u_j + B w_j, u_j = sin^2(j h), w_j = sin(j h) cos(j h); point -j
      // is its mirror (w_j negated), the chains' previous terms.
      const ChainStart h = chainStart(g.sinH[i], g.cosH[i]);
      const Array4d u = lanes(h.u1, h.u2, h.u3, h.u4), w = lanes(h.w1, h.w2, h.w3, h.w4);  // j = 1..4
      const Array4d u0 = lanes(h.u3, h.u2, h.u1, 0.0), w0 = lanes(-h.w3, -h.w2, -h.w1, 0.0);  // j = -3..0
      Array4d px = start.x() + A.x() * u + B.x() * w, py = start.y() + A.y() * u + B.y() * w,
              pz = start.z() + A.z() * u + B.z() * w;
      Array4d px0 = start.x() + A.x() * u0 + B.x() * w0, py0 = start.y() + A.y() * u0 + B.y() * w0,
              pz0 = start.z() + A.z() * u0 + B.z() * w0;
      // 1 - cos(8 h) = 2 sin^2(4 h) without cancellation; 2 C = 2 start + A.
      const double v = h.v;
      const Array4d twoCos4 = Array4d::Constant(2.0 * (1.0 - v)), kx = Array4d::Constant(v * (2.0 * start.x() + A.x())),
                    ky = Array4d::Constant(v * (2.0 * start.y() + A.y())),
                    kz = Array4d::Constant(v * (2.0 * start.z() + A.z()));
      for (int j = 1;; j += 4) {
        // Points j..j+3, all four stored: past the bend's end they are scratch that the next
        // points (or the slack) take.
        Eigen::Map<Array4d>(x + k) = px;
        Eigen::Map<Array4d>(y + k) = py;
        Eigen::Map<Array4d>(z + k) = pz;
        if (nb - j < 4) {
          k += static_cast<std::size_t>(nb - j + 1);
          break;
        }
        k += 4;
        stepChain<4>(twoCos4, kx, px, px0);
        stepChain<4>(twoCos4, ky, py, py0);
        stepChain<4>(twoCos4, kz, pz, pz0);
      }
    }
    const int nr = rigidIntervals_[i];
    if (nr > 0) {
      const double dr = seg.rigidLength / nr;
      for (int j = 1; j <= nr; ++j, ++k) store(k, p + newZ * (dr * j));
      p += newZ * seg.rigidLength;
    }
  }
}

}  // namespace ccplan
