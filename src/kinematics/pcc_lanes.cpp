/** \file kinematics/pcc_lanes.cpp
 *  \brief BackboneGrid::planarDistanceRangeLanes, compiled once here for the lane count the
 *  annulus checker takes (4): the kernel is large and fully inlined (CCPLAN_FLATTEN), and
 *  every file that includes pcc.hpp would otherwise compile it again (minutes per file in the
 *  sanitizer builds). */

#include "ccplan/kinematics/pcc.hpp"

/** Inline every call inside the kernel (GCC, Clang): Eigen expressions left out of line pass
 *  their registers through memory, and the kernel exceeds the inliner's budget without it. */
#if defined(__GNUC__)
#define CCPLAN_FLATTEN __attribute__((flatten))
#else
#define CCPLAN_FLATTEN
#endif

namespace ccplan {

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

}  // namespace ccplan
