#pragma once
/** \file trajectory/trajectory.hpp
 *  \brief Time scaling of planned C-space paths and the cable-length commands for the motor
 *  controller (docs/method.md, "Trajectory"; the paper's Section 4.5, Eq. 7-8).
 *
 *  A path is a list of configurations joined by straight C-space legs (linear in theta,
 *  along the shorter arc in phi), which the planner certified collision-free. By default each
 *  leg is traversed rest-to-rest with a quintic time scaling, q(t) = q_a + s(t) dq, so the
 *  swept configurations are exactly the certified ones; each leg's duration is the
 *  smallest that respects the joint and cable velocity and acceleration limits. Optionally the
 *  interior waypoints are passed without stopping (blending); blended curves leave the
 *  certified legs, so they are re-certified against a Checker and fall back to
 *  rest-to-rest wherever that fails, and wherever a blended piece would take longer than
 *  stopping at its waypoints (a blended trajectory is never slower than the rest-to-rest one). */

#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/kinematics/robot.hpp"

namespace ccplan {

class Checker;

/** \brief One quintic polynomial q(t) on [t0, tf] with position, velocity and acceleration
 *  fixed at both ends: the paper's Eq. 7-8. With T = tf - t0 and h = qf - q0,
 *      a0 = q0, a1 = v0, a2 = acc0 / 2,
 *      a3 = (20 h - (8 vf + 12 v0) T - (3 acc0 - accf) T^2) / (2 T^3),
 *      a4 = (-30 h + (14 vf + 16 v0) T + (3 acc0 - 2 accf) T^2) / (2 T^4),
 *      a5 = (12 h - 6 (vf + v0) T + (accf - acc0) T^2) / (2 T^5),
 *  q(t) = sum_k a_k (t - t0)^k. It is stored and evaluated in normalised time
 *  tau = (t - t0) / T (coefficients c_k = a_k T^k), and also expanded about tf; evaluating
 *  from the nearer end keeps the boundary values exact to rounding even for short T.
 *  Evaluation outside [t0, tf] extrapolates the polynomial. */
class Quintic {
 public:
  /** \brief The constant 0 on [0, 1]. */
  Quintic() = default;

  /** \brief Throws std::invalid_argument unless tf > t0 and every value is finite. */
  Quintic(double t0, double tf, double q0, double v0, double acc0, double qf, double vf,
          double accf)
      : t0_(t0), duration_(tf - t0) {
    if (!std::isfinite(t0) || !std::isfinite(tf))
      throw std::invalid_argument("Quintic: t0 and tf must be finite");
    if (!(tf > t0)) throw std::invalid_argument("Quintic: tf must be greater than t0");
    if (!std::isfinite(q0) || !std::isfinite(v0) || !std::isfinite(acc0) || !std::isfinite(qf) ||
        !std::isfinite(vf) || !std::isfinite(accf))
      throw std::invalid_argument("Quintic: boundary values must be finite");
    invDuration_ = 1.0 / duration_;
    const double T = duration_;
    // The same polynomial expanded about both ends (in tau and in 1 - tau); evaluate() uses
    // the nearer one, so each end's boundary values come out exact to rounding of the inputs.
    c_ = normalized(q0, v0 * T, acc0 * T * T, qf, vf * T, accf * T * T);
    d_ = normalized(qf, -vf * T, accf * T * T, q0, -v0 * T, acc0 * T * T);
  }

  /** \brief Rest-to-rest: zero velocity and acceleration at both ends, so
   *  q = q0 + (qf - q0) (10 tau^3 - 15 tau^4 + 6 tau^5); peak velocity 15/8 h / T at the
   *  middle, peak acceleration 10 / sqrt(3) h / T^2 at tau = 1/2 -+ sqrt(3)/6. */
  static Quintic restToRest(double t0, double tf, double q0, double qf) {
    return Quintic(t0, tf, q0, 0.0, 0.0, qf, 0.0, 0.0);
  }

  double startTime() const { return t0_; }
  double endTime() const { return t0_ + duration_; }
  double duration() const { return duration_; }

  /** \brief a_0..a_5 of Eq. 7-8, in powers of (t - t0). */
  std::array<double, 6> coefficients() const {
    std::array<double, 6> a{};
    double s = 1.0;
    for (std::size_t k = 0; k < 6; ++k, s *= invDuration_) a[k] = c_[k] * s;
    return a;
  }
  /** \brief c_0..c_5 in powers of tau = (t - t0) / T (c_k = a_k T^k). */
  const std::array<double, 6>& normalizedCoefficients() const { return c_; }

  /** \brief q, dq/dt and d2q/dt2 at t. No allocation. */
  void evaluate(double t, double& q, double& qd, double& qdd) const {
    const double u = (t - t0_) * invDuration_;
    const bool fromStart = u <= 0.5;
    const std::array<double, 6>& c = fromStart ? c_ : d_;
    const double x = fromStart ? u : 1.0 - u, sign = fromStart ? 1.0 : -1.0;
    q = c[0] + x * (c[1] + x * (c[2] + x * (c[3] + x * (c[4] + x * c[5]))));
    qd = sign * (c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])))) *
         invDuration_;
    qdd = (2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]))) *
          (invDuration_ * invDuration_);
  }
  double position(double t) const {
    double q, qd, qdd;
    evaluate(t, q, qd, qdd);
    return q;
  }
  double velocity(double t) const {
    double q, qd, qdd;
    evaluate(t, q, qd, qdd);
    return qd;
  }
  double acceleration(double t) const {
    double q, qd, qdd;
    evaluate(t, q, qd, qdd);
    return qdd;
  }

 private:
  /** Eq. 8 in normalised time (T = 1): position, velocity and acceleration at both ends. */
  static std::array<double, 6> normalized(double q0, double v0, double a0, double q1, double v1,
                                          double a1) {
    const double h = q1 - q0;
    return {q0,
            v0,
            0.5 * a0,
            0.5 * (20.0 * h - (8.0 * v1 + 12.0 * v0) - (3.0 * a0 - a1)),
            0.5 * (-30.0 * h + (14.0 * v1 + 16.0 * v0) + (3.0 * a0 - 2.0 * a1)),
            0.5 * (12.0 * h - 6.0 * (v1 + v0) + (a1 - a0))};
  }

  std::array<double, 6> c_{};  ///< about tau = 0
  std::array<double, 6> d_{};  ///< about tau = 1, in powers of (1 - tau)
  double t0_ = 0.0;
  double duration_ = 1.0;
  double invDuration_ = 1.0;
};

/** \brief Velocity and acceleration limits of the joints and of the cables.
 *
 *  Defaults for the prototype (micro DC gear motors pulling cables at r = 7.25 mm, commanded
 *  every 50 ms):
 *  - cableVelocity 10 mm/s: a micro gear motor on a small capstan or lead screw runs at a few
 *    tens of mm/s without load; under cable tension about a third of that keeps torque in
 *    reserve, and one 50 ms command then moves a cable 0.5 mm, a step the motor's position
 *    loop follows without overshoot.
 *  - cableAcceleration 20 mm/s^2: full speed in 0.5 s (10 command periods), i.e. a speed
 *    change of 1 mm/s per period, which the 50 ms stream with its up to 35 ms serial delay
 *    renders without jerks and which does not snatch slack out of the cables.
 *  - thetaVelocity 0.5 rad/s, thetaAcceleration 1 rad/s^2: the cables alone would allow
 *    10 / 7.25 = 1.4 rad/s of bending; 0.5 rad/s (29 deg/s, the whole 0..120 deg range in
 *    about 4 s) keeps the tip of the 300 mm body below about 110 mm/s so the inspection
 *    camera's image stays usable and the slender backbone is not set vibrating.
 *  - phiVelocity 1 rad/s, phiAcceleration 2 rad/s^2: turning the bending plane costs cable
 *    in proportion to theta (dl = -r theta cos(psi - phi)), so near the straight pose the
 *    cable limit allows any phi rate; this caps it. At theta = pi/2 (the paper's Example 1)
 *    the cable limit, 10 / (7.25 pi/2) = 0.88 rad/s, is the tighter one.
 *  jointVelocity / jointAcceleration, when non-empty (size dof), replace the theta/phi values
 *  joint by joint, in the order of q. Every limit must be > 0 and finite. */
struct TrajectoryLimits {
  double thetaVelocity = 0.5;       ///< rad/s, every theta_i
  double thetaAcceleration = 1.0;   ///< rad/s^2, every theta_i
  double phiVelocity = 1.0;         ///< rad/s, every phi_i
  double phiAcceleration = 2.0;     ///< rad/s^2, every phi_i
  double cableVelocity = 10.0;      ///< mm/s, every cable
  double cableAcceleration = 20.0;  ///< mm/s^2, every cable
  Eigen::VectorXd jointVelocity;      ///< optional per-joint override, rad/s (size dof or empty)
  Eigen::VectorXd jointAcceleration;  ///< optional per-joint override, rad/s^2 (size dof or empty)

  /** \brief The velocity limit of every joint (size dof). Throws like validate(). */
  Eigen::VectorXd jointVelocityLimits(std::size_t dof) const;
  /** \brief The acceleration limit of every joint (size dof). Throws like validate(). */
  Eigen::VectorXd jointAccelerationLimits(std::size_t dof) const;
  /** \brief Throws std::invalid_argument naming the field that is not > 0 and finite, or an
   *  override of the wrong size. */
  void validate(std::size_t dof) const;
};

/** \brief How to time a path. */
struct TrajectoryOptions {
  /** \brief Total duration, s. Unset: the shortest the limits allow. Set: every piece is
   *  stretched by the same factor (the path and the relative timing are kept). Must be > 0
   *  and finite; shorter than the limits allow is an error unless enforceLimits is false. */
  std::optional<double> duration;
  /** \brief Pass interior waypoints without stopping. Per joint, a quintic (Eq. 7-8) per
   *  leg with zero acceleration and, at an interior waypoint, the smaller of the two
   *  adjacent legs' mean velocities when the joint keeps its direction there (else 0);
   *  each run between stops gets one time scale, the smallest within the limits. Every
   *  blended piece is certified against the Checker (theta limits by a Bernstein range
   *  bound, clearance by a Lipschitz walk: pointSpeedGains (motion/certified_motion.hpp)); one that fails falls
   *  back to rest-to-rest and its neighbours are re-timed and re-certified. Needs a Checker
   *  (blended curves leave the planner's certified legs); refused without one. */
  bool blend = false;
  /** \brief Sampling period of sample(), toCsv(), toJson(), s: the prototype's motor command
   *  period. Must be > 0 and finite. */
  double period = 0.05;
  /** \brief When false, a duration shorter than the limits allow is accepted (the limits are
   *  then exceeded by the squared/linear time factor); for simulation only. */
  bool enforceLimits = true;
};

/** \brief One timed piece of a trajectory: the motion from path[fromWaypoint] to
 *  path[toWaypoint], the next waypoint that differs from it (repeats are merged into the
 *  piece, fromWaypoint being the first of them). */
struct TrajectoryPiece {
  std::size_t fromWaypoint = 0;  ///< index into the path given to the constructor
  std::size_t toWaypoint = 0;    ///< index into the path (== fromWaypoint for a pure hold)
  double startTime = 0.0;        ///< s
  double duration = 0.0;         ///< s
  bool blended = false;          ///< false: rest-to-rest along the certified straight leg
};

/** \brief The full state at one instant (allocating convenience; see Trajectory::evaluate). */
struct TrajectoryState {
  double time = 0.0;              ///< s, after clamping to [0, duration]
  Eigen::VectorXd position;       ///< q, rad, phi wrapped to [0, 2 pi)
  Eigen::VectorXd velocity;       ///< rad/s
  Eigen::VectorXd acceleration;   ///< rad/s^2
  Eigen::VectorXd cables;         ///< IK1(q), mm
  Eigen::VectorXd cableVelocity;  ///< mm/s
  Eigen::VectorXd cableAcceleration;  ///< mm/s^2
};

namespace detail {

/** \brief IK1's geometry flattened for the real-time loop: cos and sin of every hole angle,
 *  so cos(psi - phi) = cos psi cos phi + sin psi sin phi costs one sincos per segment instead
 *  of one per cable and segment. Cables are ordered segment by segment (kinematics/cables.hpp). */
struct CableTable {
  explicit CableTable(const Robot& robot);
  std::vector<double> cosPsi, sinPsi;  ///< per cable
  std::vector<std::size_t> first;      ///< index of segment i's first cable; size N + 1
  std::vector<double> radius;          ///< r_i per segment, mm
};

}  // namespace detail

/** \brief A timed path: joint and cable trajectories, evaluable at any t without heap
 *  allocation, sampled at the motor period and exported as CSV / JSON.
 *
 *  Path semantics: consecutive waypoints are joined by the straight C-space leg (linear in
 *  theta, shorter arc in phi, as the planner's motion validator checks it); waypoints that do
 *  not differ (also modulo 2 pi in phi) are merged. A single waypoint is a valid trajectory of
 *  duration 0 (or a hold of TrajectoryOptions::duration if that is set). */
class Trajectory {
 public:
  /** \brief Times path for robot. checker is needed only when options.blend is set; it must
   *  model the same robot (else std::invalid_argument) and is not stored. For a plan's path use
   *  makeTrajectory(const PlanResult&, ...) (planning/plan.hpp): it takes the plan's robot and checker. Throws std::invalid_argument naming the
   *  problem: empty path, a waypoint of the wrong size, not finite or outside the theta
   *  limits, a bad limit or option, blend without a checker, or a duration shorter than the
   *  limits allow. */
  Trajectory(const Robot& robot, const std::vector<Eigen::VectorXd>& path,
             const TrajectoryLimits& limits = TrajectoryLimits{},
             const TrajectoryOptions& options = TrajectoryOptions{},
             const Checker* checker = nullptr);

  /** \brief Same as the constructor. */
  static Trajectory fromPath(const Robot& robot, const std::vector<Eigen::VectorXd>& path,
                             const TrajectoryLimits& limits = TrajectoryLimits{},
                             const TrajectoryOptions& options = TrajectoryOptions{},
                             const Checker* checker = nullptr) {
    return Trajectory(robot, path, limits, options, checker);
  }

  const Robot& robot() const { return robot_; }
  std::size_t dof() const { return robot_.dof(); }
  std::size_t numCables() const { return robot_.numCables(); }
  const TrajectoryLimits& limits() const { return limits_; }
  const TrajectoryOptions& options() const { return options_; }

  /** \brief Total duration, s (options.duration when that was given). */
  double duration() const { return duration_; }
  /** \brief The shortest total duration the limits allow for this path (and blend), s. */
  double minimumDuration() const { return minimumDuration_; }
  const std::vector<TrajectoryPiece>& pieces() const { return pieces_; }
  /** \brief Number of pieces that pass a waypoint without stopping. */
  std::size_t numBlendedPieces() const;
  /** \brief Number of pieces whose blend failed certification and that fell back to
   *  rest-to-rest (0 without blending). */
  std::size_t numBlendFallbacks() const { return blendFallbacks_; }
  /** \brief Clearance evaluations spent certifying blends. */
  std::size_t numBlendChecks() const { return blendChecks_; }

  /** \brief State at t (clamped to [0, duration()]) into caller-owned vectors: q (phi wrapped
   *  to [0, 2 pi)), qdot, qddot (size dof), the cable changes IK1(q) and their rates (size
   *  numCables). No heap allocation: this is what the controller's real-time loop calls every
   *  period. Throws std::invalid_argument for a NaN t or a buffer of the wrong size. */
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::VectorXd> dl,
                Eigen::Ref<Eigen::VectorXd> dlDot) const;
  /** \brief As above, also the cable accelerations, mm/s^2. No heap allocation. */
  void evaluate(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                Eigen::Ref<Eigen::VectorXd> qdd, Eigen::Ref<Eigen::VectorXd> dl,
                Eigen::Ref<Eigen::VectorXd> dlDot, Eigen::Ref<Eigen::VectorXd> dlDdot) const;
  /** \brief Joints only. No heap allocation. */
  void evaluateJoints(double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd,
                      Eigen::Ref<Eigen::VectorXd> qdd) const;
  /** \brief The state at t in freshly allocated vectors (not for real-time loops). */
  TrajectoryState state(double t) const;

  /** \brief Sample times k * period for k = 0, 1, ... up to duration(), plus duration()
   *  itself when it is not on that grid (so the last command is the goal). */
  std::vector<double> sampleTimes(double period) const;
  /** \brief The table behind the CSV: one row per sample time, columns columnNames(): t (s),
   *  q (rad, phi wrapped), the cable changes (mm). Throws std::invalid_argument for a period
   *  not > 0 and finite, more than 1e8 samples, or (here, in toCsv and toJson) a table that
   *  would need more than 1 GiB of memory. */
  Eigen::MatrixXd sample(double period) const;
  Eigen::MatrixXd sample() const { return sample(options_.period); }
  /** \brief t, theta1, phi1, ..., thetaN, phiN, dl1_1, ..., dlN_m (dlj_k: the k-th cable that
   *  ends at segment j, in the order of Segment::holeAngles). */
  std::vector<std::string> columnNames() const;
  /** \brief The column names joined by commas, e.g.
   *  "t,theta1,phi1,theta2,phi2,dl1_1,dl1_2,dl1_3,dl2_1,dl2_2,dl2_3" for the prototype. */
  std::string csvHeader() const;
  /** \brief CSV text: csvHeader() and one line per sample, '\n' line ends. */
  std::string toCsv(double period) const;
  std::string toCsv() const { return toCsv(options_.period); }
  /** \brief Writes toCsv()'s text to a file row by row (no table in memory); throws
   *  std::runtime_error if any write, the flush or the close fails. */
  void writeCsv(const std::string& path, double period) const;
  void writeCsv(const std::string& path) const { writeCsv(path, options_.period); }
  /** \brief JSON: duration, limits, pieces, waypoints, columns and the samples (rows). */
  std::string toJson(double period) const;
  std::string toJson() const { return toJson(options_.period); }

 private:
  std::size_t pieceAt(double t) const;
  void cableState(const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& qd,
                  const Eigen::Ref<const Eigen::VectorXd>& qdd, Eigen::Ref<Eigen::VectorXd> dl,
                  Eigen::Ref<Eigen::VectorXd> dlDot, double* dlDdot) const;

  Robot robot_;
  detail::CableTable cables_;
  TrajectoryLimits limits_;
  TrajectoryOptions options_;
  std::vector<Eigen::VectorXd> waypoints_;
  Eigen::VectorXd hold_;                     ///< q when there is no piece (phi wrapped)
  std::vector<double> breaks_;               ///< piece start times and, last, duration()
  std::vector<Quintic> quintics_;            ///< piece k, joint j at k * dof + j
  std::vector<TrajectoryPiece> pieces_;
  double duration_ = 0.0;
  double minimumDuration_ = 0.0;
  std::size_t blendFallbacks_ = 0;
  std::size_t blendChecks_ = 0;
};

}  // namespace ccplan
