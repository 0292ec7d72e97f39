#include "ccplan/kinematics/ik.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Dense>

#include "ccplan/kinematics/pcc.hpp"

namespace ccplan {
namespace {

/** Residual vector: position error (mm), then the axis error scaled to mm (x, y of the
 *  cross product's tangent part are enough: 2 equations for a unit direction). */
struct Residual {
  Eigen::VectorXd e;
  double positionError = 0.0;
  double axisError = 0.0;
};

Residual evaluate(const Robot& robot, const Eigen::VectorXd& q, const IkTarget& target,
                  const Eigen::Vector3d& axis, double w, Eigen::MatrixXd* jacobian) {
  const Eigen::Isometry3d T = toolPose(robot, q);
  const Eigen::Vector3d p = T.translation();
  const Eigen::Vector3d z = T.linear().col(2);
  Residual r;
  const Eigen::Index m = target.axis ? 6 : 3;
  r.e.resize(m);
  r.e.head<3>() = target.position - p;
  r.positionError = r.e.head<3>().norm();
  if (target.axis) {
    // f(q) = w (z x a) vanishes when the tool axis z points along a; e = 0 - f.
    r.e.tail<3>() = -w * z.cross(axis);
    r.axisError = std::atan2(z.cross(axis).norm(), z.dot(axis));
  }
  if (jacobian) {
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = toolJacobian(robot, q);
    jacobian->resize(m, J.cols());
    jacobian->topRows<3>() = J.topRows<3>();
    if (target.axis) {
      Eigen::Matrix3d zx, ax;
      zx << 0, -z.z(), z.y(), z.z(), 0, -z.x(), -z.y(), z.x(), 0;
      ax << 0, -axis.z(), axis.y(), axis.z(), 0, -axis.x(), -axis.y(), axis.x(), 0;
      // d/dt (z x a) = (w x z) x a = -a x (w x z) = -[a]x (-[z]x w) = [a]x [z]x w
      jacobian->bottomRows<3>() = w * (ax * zx) * J.bottomRows<3>();
    }
  }
  return r;
}

void normalise(const Robot& robot, Eigen::VectorXd& q) {
  for (std::size_t i = 0; i < robot.numSegments(); ++i) {
    double& t = q[2 * i];
    double& p = q[2 * i + 1];
    if (t < 0.0) {  // (-theta, phi) is the same shape as (theta, phi + pi)
      t = -t;
      p += kPi;
    }
    const Segment& s = robot.segment(i);
    t = std::min(std::max(t, s.thetaMin), s.thetaMax);
    p = wrapAngle(p);
  }
}

/** Distance between configurations in (theta cos phi, theta sin phi) coordinates: phi is
 *  irrelevant at theta = 0 and periodic elsewhere. */
double shapeDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d2 = 0.0;
  for (Eigen::Index i = 0; i + 1 < a.size(); i += 2) {
    const double dx = a[i] * std::cos(a[i + 1]) - b[i] * std::cos(b[i + 1]);
    const double dy = a[i] * std::sin(a[i + 1]) - b[i] * std::sin(b[i + 1]);
    d2 += dx * dx + dy * dy;
  }
  return std::sqrt(d2);
}

std::vector<Eigen::VectorXd> makeSeeds(const Robot& robot, const IkOptions& o) {
  const std::size_t n = robot.numSegments();
  std::vector<Eigen::VectorXd> seeds;
  const double phis[4] = {0.25 * kPi, 0.75 * kPi, 1.25 * kPi, 1.75 * kPi};
  const double fractions[2] = {0.3, 0.7};
  std::size_t gridSize = 1;
  for (std::size_t i = 0; i < n; ++i) gridSize *= 8;
  if (gridSize <= 512) {
    for (std::size_t idx = 0; idx < gridSize; ++idx) {
      Eigen::VectorXd q(2 * n);
      std::size_t r = idx;
      for (std::size_t i = 0; i < n; ++i) {
        const Segment& s = robot.segment(i);
        const std::size_t c = r % 8;
        r /= 8;
        q[2 * i] = s.thetaMin + fractions[c / 4] * (s.thetaMax - s.thetaMin);
        q[2 * i + 1] = phis[c % 4];
      }
      seeds.push_back(q);
    }
  }
  std::mt19937 rng(o.rngSeed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const int extra = gridSize <= 512 ? o.randomSeeds : std::max(o.randomSeeds, 256);
  for (int k = 0; k < extra; ++k) {
    Eigen::VectorXd q(2 * n), m(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const Segment& s = robot.segment(i);
      q[2 * i] = s.thetaMin + u01(rng) * (s.thetaMax - s.thetaMin);
      q[2 * i + 1] = kTwoPi * u01(rng);
    }
    m = q;  // and its mirror image, to keep the seed set symmetric
    for (std::size_t i = 0; i < n; ++i) m[2 * i + 1] = wrapAngle(-q[2 * i + 1]);
    seeds.push_back(q);
    seeds.push_back(m);
  }
  return seeds;
}

}  // namespace

IkResult solveIk(const Robot& robot, const IkTarget& target, const IkOptions& o) {
  if (!target.position.allFinite()) throw std::invalid_argument("IK target position is not finite");
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  if (target.axis) {
    if (!target.axis->allFinite()) throw std::invalid_argument("IK target axis is not finite");
    // Scaled by its largest component first: the norm of (1e200, 1e200, 0) overflows to
    // infinity and normalized() then gives a zero vector.
    const double scale = target.axis->cwiseAbs().maxCoeff();
    if (!(scale > 0.0)) throw std::invalid_argument("IK target axis has zero length");
    axis = (*target.axis / scale).normalized();
  }
  if (!(o.maxIterations > 0) || !(o.tolerance > 0.0) || !(o.damping >= 0.0))
    throw std::invalid_argument("IK options: maxIterations, tolerance must be > 0, damping >= 0");

  const double w = o.axisWeight;
  const Eigen::Index dof = static_cast<Eigen::Index>(robot.dof());
  IkResult result;
  result.bestResidual = std::numeric_limits<double>::infinity();
  Eigen::MatrixXd J;
  for (Eigen::VectorXd q : makeSeeds(robot, o)) {
    normalise(robot, q);
    Residual r;
    // The last iterations drop the null-space term: the damped projector is not exact, so the
    // least-bending descent leaves a small position error that a pure DLS polish removes.
    const int polish = std::min(40, o.maxIterations / 4);
    bool nullSpacePhase = !target.axis;
    for (int it = 0; it < o.maxIterations; ++it) {
      if (it >= o.maxIterations - polish) nullSpacePhase = false;
      r = evaluate(robot, q, target, axis, w, &J);
      // Damped least squares: dq = J^T (J J^T + lambda^2 I)^-1 e, with an active set for the
      // theta limits: a theta at its limit that the step would push further out is locked
      // (its column removed) and the step recomputed, so targets reached only at a limit
      // converge instead of stalling against the clamp. (thetaMin = 0 is not a limit: a
      // negative theta is the same shape with phi + pi, see normalise.)
      Eigen::VectorXd dq;
      std::vector<bool> locked(static_cast<std::size_t>(dof), false);
      for (Eigen::Index pass = 0; pass <= dof; ++pass) {
        Eigen::MatrixXd Jl = J;
        for (Eigen::Index i = 0; i < dof; ++i)
          if (locked[static_cast<std::size_t>(i)]) Jl.col(i).setZero();
        const Eigen::MatrixXd JJt =
            Jl * Jl.transpose() + o.damping * o.damping * Eigen::MatrixXd::Identity(J.rows(), J.rows());
        const Eigen::LDLT<Eigen::MatrixXd> ldlt(JJt);
        dq = Jl.transpose() * ldlt.solve(r.e);
        if (nullSpacePhase) {
          // Least-bending descent in the null space: (I - J^+ J) (-grad 1/2 sum theta^2).
          Eigen::VectorXd g = Eigen::VectorXd::Zero(dof);
          for (Eigen::Index i = 0; i < dof; i += 2)
            if (!locked[static_cast<std::size_t>(i)]) g[i] = -q[i];
          dq += o.nullSpaceGain * (g - Jl.transpose() * ldlt.solve(Jl * g));
        }
        bool changed = false;
        for (Eigen::Index i = 0; i < dof; i += 2) {
          const Segment& seg = robot.segment(static_cast<std::size_t>(i / 2));
          const bool atMax = q[i] >= seg.thetaMax - 1e-12 && dq[i] > 0.0;
          const bool atMin = seg.thetaMin > 0.0 && q[i] <= seg.thetaMin + 1e-12 && dq[i] < 0.0;
          if ((atMax || atMin) && !locked[static_cast<std::size_t>(i)]) {
            locked[static_cast<std::size_t>(i)] = true;
            changed = true;
          }
        }
        if (!changed) break;
      }
      const double step = dq.cwiseAbs().maxCoeff();
      if (step > o.maxStep) dq *= o.maxStep / step;
      q += dq;
      normalise(robot, q);
      if (step < 1e-10) {
        if (!nullSpacePhase) break;
        nullSpacePhase = false;  // descent settled: polish from here
      }
    }
    r = evaluate(robot, q, target, axis, w, nullptr);
    IkSolution s;
    s.q = q;
    s.positionErrorMm = r.positionError;
    s.axisErrorRad = target.axis ? r.axisError : 0.0;
    s.residual = std::hypot(s.positionErrorMm, w * s.axisErrorRad);
    if (s.residual < result.bestResidual) {
      result.bestResidual = s.residual;
      result.best = s;
    }
    if (s.residual > o.tolerance) continue;
    bool duplicate = false;
    for (IkSolution& other : result.solutions)
      if (shapeDistance(other.q, s.q) < o.distinctTolerance) {
        if (s.residual < other.residual) other = s;
        duplicate = true;
        break;
      }
    if (!duplicate) result.solutions.push_back(s);
  }
  std::sort(result.solutions.begin(), result.solutions.end(),
            [](const IkSolution& a, const IkSolution& b) { return a.residual < b.residual; });
  result.found = !result.solutions.empty();
  if (!result.found)
    result.message = "no solution within the joint limits: best residual " +
                     std::to_string(result.bestResidual) + " mm";
  return result;
}

}  // namespace ccplan
