/** \file kinematics/pcc_points.cpp
 *  \brief BackboneGrid::points: the backbone points into coordinate arrays by
 *  planarDistanceRange's recurrences, with z beside x and y (the sdf checker's pass over the
 *  centres). Out of line: one copy of a large kernel, not one per file including pcc.hpp. */

#include "ccplan/kinematics/pcc.hpp"

#if defined(__GNUC__)
#define CCPLAN_FLATTEN __attribute__((flatten))
#else
#define CCPLAN_FLATTEN
#endif

namespace ccplan {

CCPLAN_FLATTEN void BackboneGrid::points(const Eigen::Ref<const Eigen::VectorXd>& q, double* x, double* y,
                                         double* z) const {
  using Eigen::Array4d;
  using Eigen::Vector3d;
  if (longestBend_ > 4 * kMaxChainGroups) {
    forEachPoint(q, [&](std::size_t k, const Vector3d& p) {
      x[k] = p.x();
      y[k] = p.y();
      z[k] = p.z();
      return true;
    });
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
    const Vector3d ex = c0 * cp + c1 * sp, ey = c1 * cp - c0 * sp, ez = c2;
    const bool straight = theta < kStraightTheta;
    const double s = straight ? 0.0 : g.sinHalf[i], c = straight ? 1.0 : g.cosHalf[i];
    const double ct = 1.0 - 2.0 * s * s, st = 2.0 * s * c;
    const Vector3d newX = ex * ct - ez * st, newZ = ex * st + ez * ct;
    c0 = newX * cp - ey * sp;
    c1 = newX * sp + ey * cp;
    c2 = newZ;
    const Vector3d start = p;
    if (straight) {
      const double du = seg.bendingLength / nb;
      for (int j = 1; j <= nb; ++j, ++k) {
        const Vector3d pt = start + ez * (du * j);
        x[k] = pt.x();
        y[k] = pt.y();
        z[k] = pt.z();
      }
      p = start + ez * seg.bendingLength;
    } else {
      const double twoRadius = 2.0 * seg.bendingLength / theta;
      const Vector3d A = twoRadius * ex, B = twoRadius * ez;
      p = start + s * (A * s + B * c);
      // Point j is start + A u_j + B w_j, u_j = sin^2(j h), w_j = sin(j h) cos(j h); point -j
      // is its mirror (w_j negated), the chains' previous terms.
      const double s1 = g.sinH[i], c1h = g.cosH[i];
      const double cc2 = 1.0 - 2.0 * s1 * s1, s2 = 2.0 * s1 * c1h;
      const double c3 = cc2 * c1h - s2 * s1, s3 = s2 * c1h + cc2 * s1;
      const double c4 = 1.0 - 2.0 * s2 * s2, s4 = 2.0 * s2 * cc2;
      const double u1 = s1 * s1, w1 = s1 * c1h, u2 = s2 * s2, w2 = s2 * cc2, u3 = s3 * s3, w3 = s3 * c3;
      const Array4d u(u1, u2, u3, s4 * s4), w(w1, w2, w3, s4 * c4);  // j = 1..4
      const Array4d u0(u3, u2, u1, 0.0), w0(-w3, -w2, -w1, 0.0);    // j = -3..0
      Array4d px = start.x() + A.x() * u + B.x() * w, py = start.y() + A.y() * u + B.y() * w,
              pz = start.z() + A.z() * u + B.z() * w;
      Array4d px0 = start.x() + A.x() * u0 + B.x() * w0, py0 = start.y() + A.y() * u0 + B.y() * w0,
              pz0 = start.z() + A.z() * u0 + B.z() * w0;
      // 1 - cos(8 h) = 2 sin^2(4 h) without cancellation; 2 C = 2 start + A.
      const double v = 2.0 * s4 * s4, twoCos = 2.0 * (1.0 - v);
      const double kx = v * (2.0 * start.x() + A.x()), ky = v * (2.0 * start.y() + A.y()),
                   kz = v * (2.0 * start.z() + A.z());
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
        const Array4d nx = twoCos * px + (kx - px0), ny = twoCos * py + (ky - py0), nz = twoCos * pz + (kz - pz0);
        px0 = px;
        py0 = py;
        pz0 = pz;
        px = nx;
        py = ny;
        pz = nz;
      }
    }
    const int nr = rigidIntervals_[i];
    if (nr > 0) {
      const double dr = seg.rigidLength / nr;
      for (int j = 1; j <= nr; ++j, ++k) {
        const Vector3d pt = p + newZ * (dr * j);
        x[k] = pt.x();
        y[k] = pt.y();
        z[k] = pt.z();
      }
      p += newZ * seg.rigidLength;
    }
  }
}

}  // namespace ccplan
