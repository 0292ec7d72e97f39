#pragma once
/** \file planning/ompl/adapters.hpp
 *  \brief OMPL at the edge: the C-space as an OMPL state space, a StateValidityChecker over
 *  any ccplan::Checker, the certified MotionValidator, and counting wrappers for metrics. */

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateProjections.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/samplers/UniformValidStateSampler.h>

#include "ccplan/collision/checker.hpp"
#include "ccplan/motion/certified_motion.hpp"

namespace ccplan {

/** \brief q = (theta_1, phi_1, ...) as an OMPL state: theta bounded reals, phi periodic
 *  (SO(2), stored in [0, 2 pi)). Distance is Euclidean with phi differences along the
 *  shorter arc; interpolation is linear in theta and along the shorter arc in phi. A
 *  RealVectorStateSpace underneath keeps states a flat array of doubles (fast, and
 *  projections and samplers of OMPL work unchanged). */
class ConfigSpace : public ompl::base::RealVectorStateSpace {
 public:
  explicit ConfigSpace(const Robot& robot)
      : ompl::base::RealVectorStateSpace(static_cast<unsigned>(robot.dof())), robot_(robot) {
    setName("ccplanConfigSpace" + getName());
    ompl::base::RealVectorBounds b(static_cast<unsigned>(robot.dof()));
    for (std::size_t i = 0; i < robot.numSegments(); ++i) {
      b.setLow(static_cast<unsigned>(2 * i), robot.segment(i).thetaMin);
      b.setHigh(static_cast<unsigned>(2 * i), robot.segment(i).thetaMax);
      b.setLow(static_cast<unsigned>(2 * i + 1), 0.0);
      b.setHigh(static_cast<unsigned>(2 * i + 1), kTwoPi);
      setDimensionName(static_cast<unsigned>(2 * i), "theta" + std::to_string(i + 1));
      setDimensionName(static_cast<unsigned>(2 * i + 1), "phi" + std::to_string(i + 1));
    }
    setBounds(b);
  }

  const Robot& robot() const { return robot_; }

  /** \brief The state's values as an Eigen vector (no copy). */
  static Eigen::Map<const Eigen::VectorXd> view(const ompl::base::State* s, std::size_t dof) {
    return {s->as<StateType>()->values, static_cast<Eigen::Index>(dof)};
  }
  Eigen::Map<const Eigen::VectorXd> view(const ompl::base::State* s) const { return view(s, robot_.dof()); }
  void fromEigen(const Eigen::Ref<const Eigen::VectorXd>& q, ompl::base::State* s) const {
    for (std::size_t i = 0; i < robot_.dof(); ++i) s->as<StateType>()->values[i] = q[static_cast<Eigen::Index>(i)];
    enforceBounds(s);
  }

  double distance(const ompl::base::State* a, const ompl::base::State* b) const override {
    return configDistance(view(a), view(b));
  }

  void interpolate(const ompl::base::State* from, const ompl::base::State* to, double t,
                   ompl::base::State* state) const override {
    const double* a = from->as<StateType>()->values;
    const double* b = to->as<StateType>()->values;
    double* out = state->as<StateType>()->values;
    for (std::size_t i = 0; i < robot_.dof(); i += 2) {
      out[i] = a[i] + t * (b[i] - a[i]);
      out[i + 1] = wrapAngle(a[i + 1] + t * angleDiff(a[i + 1], b[i + 1]));
    }
  }

  void enforceBounds(ompl::base::State* state) const override {
    double* v = state->as<StateType>()->values;
    for (std::size_t i = 0; i < robot_.numSegments(); ++i) {
      const Segment& s = robot_.segment(i);
      v[2 * i] = std::min(std::max(v[2 * i], s.thetaMin), s.thetaMax);
      v[2 * i + 1] = wrapAngle(v[2 * i + 1]);
    }
  }

  bool satisfiesBounds(const ompl::base::State* state) const override {
    const double* v = state->as<StateType>()->values;
    for (std::size_t i = 0; i < robot_.numSegments(); ++i) {
      const Segment& s = robot_.segment(i);
      if (!(v[2 * i] >= s.thetaMin - 1e-12 && v[2 * i] <= s.thetaMax + 1e-12)) return false;
      if (!std::isfinite(v[2 * i + 1])) return false;
    }
    return true;
  }

  double getMaximumExtent() const override {
    double s = 0.0;
    for (std::size_t i = 0; i < robot_.numSegments(); ++i) {
      const double r = robot_.segment(i).thetaMax - robot_.segment(i).thetaMin;
      s += r * r + kPi * kPi;
    }
    return std::sqrt(s);
  }

  /** \brief The default projection (used by KPIECE, SBL, STRIDE, ...) is onto the bending
   *  angles, with cell sizes from the bounds. OMPL's own default would be a random linear
   *  projection whose cell sizes are inferred from 100 samples: costly in every plan() set-up
   *  and drawn from OMPL's global RNG, which breaks "same seed, same path". */
  void registerProjections() override {
    std::vector<unsigned> thetas;
    for (std::size_t i = 0; i < robot_.numSegments(); ++i) thetas.push_back(static_cast<unsigned>(2 * i));
    registerDefaultProjection(
        std::make_shared<ompl::base::RealVectorOrthogonalProjectionEvaluator>(this, thetas));
  }

  bool equalStates(const ompl::base::State* a, const ompl::base::State* b) const override {
    return distance(a, b) < 1e-12;
  }

 private:
  Robot robot_;
};

/** \brief Shared counters of one planning run (metrics without editing OMPL). */
struct RunCounters {
  std::atomic<std::uint64_t> samples{0};           ///< samples drawn (uniform, near, gaussian): iterations
  std::atomic<std::uint64_t> validityChecks{0};    ///< StateValidityChecker::isValid calls
  std::atomic<std::uint64_t> motionChecks{0};      ///< MotionValidator::checkMotion calls
  std::atomic<std::uint64_t> clearanceEvaluations{0};  ///< clearance() calls inside motion checks
  void reset() {
    samples = 0;
    validityChecks = 0;
    motionChecks = 0;
    clearanceEvaluations = 0;
  }
};

/** \brief The clearances a planning run has evaluated, by configuration: a motion that leaves
 *  a tree node (RRT-Connect extends from the same nearest node many times; pruning checks
 *  many motions from one waypoint) or ends at one need not evaluate it again. A direct-mapped
 *  table hashed on the configuration's bits; an entry is used only when its stored
 *  configuration equals the asked one bit for bit, so a value read is exactly what the checker
 *  would return (a collision overwrites, it never confuses). Allocated once; clear() is O(1)
 *  (a 64-bit generation count, which does not wrap). Not thread-safe: it serves planners that
 *  check in the planning thread only (CertifiedMotionValidator and CheckerValidity take it
 *  only then). */
class ClearanceCache {
 public:
  explicit ClearanceCache(std::size_t dof, unsigned log2Slots = 10)
      : dof_(dof),
        shift_(64u - log2Slots),
        // One record per slot: generation, value, the dof key values; padded to whole cache
        // lines (64 bytes for up to 6 joints), so that a look-up touches one line, not three.
        stride_((dof + 2 + 7) / 8 * 8),
        storage_((std::size_t{1} << log2Slots) * stride_ + 8, 0.0) {
    const auto address = reinterpret_cast<std::uintptr_t>(storage_.data());
    table_ = storage_.data() + ((64 - address % 64) % 64) / sizeof(double);
  }
  ClearanceCache(const ClearanceCache&) = delete;
  ClearanceCache& operator=(const ClearanceCache&) = delete;

  /** \brief Forgets every entry (a new run). */
  void clear() { ++generation_; }
  /** \brief The cached clearance of q, or NaN. */
  double find(const double* q) const {
    const double* r = record(slot(q));
    if (generationOf(r) != generation_ || std::memcmp(r + 2, q, dof_ * sizeof(double)) != 0)
      return std::numeric_limits<double>::quiet_NaN();
    return r[1];
  }
  /** \brief Remembers clearance c of q (a NaN c is not stored). */
  void store(const double* q, double c) {
    if (std::isnan(c)) return;
    double* r = record(slot(q));
    setGeneration(r, generation_);
    r[1] = c;
    std::memcpy(r + 2, q, dof_ * sizeof(double));
  }

 private:
  double* record(std::size_t i) { return table_ + i * stride_; }
  const double* record(std::size_t i) const { return table_ + i * stride_; }
  static std::uint64_t generationOf(const double* r) {
    std::uint64_t g;
    std::memcpy(&g, r, sizeof g);
    return g;
  }
  static void setGeneration(double* r, std::uint64_t g) { std::memcpy(r, &g, sizeof g); }
  std::size_t slot(const double* q) const {
    std::uint64_t h = 0;
    for (std::size_t j = 0; j < dof_; ++j) {
      std::uint64_t bits;
      std::memcpy(&bits, &q[j], sizeof bits);
      h = (h ^ bits) * 0x9E3779B97F4A7C15ull;  // Fibonacci hashing: the top bits mix every input bit
    }
    return static_cast<std::size_t>(h >> shift_);
  }

  std::size_t dof_;
  unsigned shift_;
  std::size_t stride_;
  std::vector<double> storage_;
  double* table_ = nullptr;
  std::uint64_t generation_ = 1;
};

/** \brief OMPL validity over a ccplan Checker; clearance() is the checker's signed mm. */
class CheckerValidity : public ompl::base::StateValidityChecker {
 public:
  CheckerValidity(const ompl::base::SpaceInformationPtr& si, CheckerPtr checker,
                  std::shared_ptr<RunCounters> counters = nullptr)
      : ompl::base::StateValidityChecker(si), checker_(std::move(checker)), counters_(std::move(counters)) {
    specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
  }
  bool isValid(const ompl::base::State* s) const override {
    if (counters_) ++counters_->validityChecks;
    const auto q = ConfigSpace::view(s, checker_->robot().dof());
    if (!cache_) return checker_->isValid(q);
    double c;
    const bool valid = checker_->isValidWithClearance(q, c);
    cache_->store(q.data(), c);
    return valid;
  }
  double clearance(const ompl::base::State* s) const override {
    return checker_->clearance(ConfigSpace::view(s, checker_->robot().dof()));
  }
  const CheckerPtr& checker() const { return checker_; }
  /** \brief Stores the clearances the checker's isValidWithClearance gives into cache (null:
   *  none). Only for planners that check in the planning thread (see ClearanceCache). */
  void setCache(std::shared_ptr<ClearanceCache> cache) { cache_ = std::move(cache); }

 private:
  CheckerPtr checker_;
  std::shared_ptr<RunCounters> counters_;
  std::shared_ptr<ClearanceCache> cache_;
};

/** \brief The certified MotionValidator (motion/certified_motion.hpp): accepted motions are free for the
 *  continuous body. Implements both checkMotion overloads and counts valid_ / invalid_. */
class CertifiedMotionValidator : public ompl::base::MotionValidator {
 public:
  CertifiedMotionValidator(const ompl::base::SpaceInformationPtr& si, CheckerPtr checker, double floor = 0.1,
                           std::shared_ptr<RunCounters> counters = nullptr)
      : ompl::base::MotionValidator(si), checker_(std::move(checker)), floor_(floor), counters_(std::move(counters)) {
    validateClearanceFloor(floor);
  }

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override {
    const MotionCheck m = run(s1, s2);
    return m.valid;
  }

  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override {
    const MotionCheck m = run(s1, s2);
    if (!m.valid) {
      lastValid.second = m.lastValidFraction;
      if (lastValid.first) si_->getStateSpace()->interpolate(s1, s2, m.lastValidFraction, lastValid.first);
    }
    return m.valid;
  }

  /** \brief The certified check of s1 -> s2 to the given depth, with the probe clearances
   *  in ends (in and out; its start and end come from the cache): what a lazy planner uses to
   *  probe a long edge now and certify it later without evaluating its probes again. */
  MotionCheck checkMotion(const ompl::base::State* s1, const ompl::base::State* s2, MotionEnds& ends,
                          MotionDepth depth) const {
    return run(s1, s2, ends, depth);
  }

  double floor() const { return floor_; }
  const CheckerPtr& checker() const { return checker_; }
  /** \brief Reads and stores the clearances at motion ends in cache (null: none). Only for
   *  planners that check in the planning thread (see ClearanceCache). */
  void setCache(std::shared_ptr<ClearanceCache> cache) { cache_ = std::move(cache); }

 private:
  MotionCheck run(const ompl::base::State* s1, const ompl::base::State* s2) const {
    MotionEnds ends;
    return run(s1, s2, ends, MotionDepth::certify);
  }
  MotionCheck run(const ompl::base::State* s1, const ompl::base::State* s2, MotionEnds& ends,
                  MotionDepth depth) const {
    const std::size_t dof = checker_->robot().dof();
    const auto a = ConfigSpace::view(s1, dof), b = ConfigSpace::view(s2, dof);
    if (cache_) {
      if (std::isnan(ends.start)) ends.start = cache_->find(a.data());
      if (std::isnan(ends.end)) ends.end = cache_->find(b.data());
    }
    const MotionCheck m = certifiedMotionCheck(*checker_, a, b, floor_, ends, depth);
    if (cache_) {
      cache_->store(a.data(), ends.start);
      cache_->store(b.data(), ends.end);
    }
    if (counters_) {
      ++counters_->motionChecks;
      counters_->clearanceEvaluations += m.evaluations;
    }
    if (m.valid)
      ++valid_;
    else if (!m.probedOnly)  // neither yet: its certification counts
      ++invalid_;
    return m;
  }

  CheckerPtr checker_;
  double floor_;
  std::shared_ptr<RunCounters> counters_;
  std::shared_ptr<ClearanceCache> cache_;
};

namespace detail {

/** \brief std::mt19937's sequence (the same seeding, the same outputs) with its state
 *  regenerated in blocks as it is drawn, instead of all 624 words at the first draw after
 *  each seeding: a short plan draws a few hundred words, and a reused planner seeds once per
 *  solve. Seeded again with the seed it has while still in the first generation (a
 *  controller's planner solving short problems with one seed), it only rewinds: its state is
 *  that seed's seeding with the first ready_ words regenerated, which is what the sequence
 *  needs from its start. That skips the seeding's 624 dependent steps and the regeneration
 *  (4 % of a reused Example 1 solve). A UniformRandomBitGenerator, so the standard
 *  distributions draw from it as from std::mt19937. */
class Mt19937 {
 public:
  using result_type = std::uint_fast32_t;  // std::mt19937's
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return 0xffffffffu; }
  explicit Mt19937(std::uint32_t seed = 5489u) { this->seed(seed); }
  void seed(std::uint32_t seed);
  result_type operator()() {
    if (next_ == kN) {  // the next generation
      next_ = ready_ = 0;
      firstGeneration_ = false;
    }
    if (next_ == ready_) regenerate();
    std::uint32_t z = x_[next_++];
    z ^= z >> 11;
    z ^= (z << 7) & 0x9d2c5680u;
    z ^= (z << 15) & 0xefc60000u;
    return z ^ (z >> 18);
  }

 private:
  static constexpr std::size_t kN = 624, kM = 397, kBlock = 32;
  void regenerate();
  std::uint32_t x_[kN];
  std::size_t next_ = 0;   ///< the next word to return
  std::size_t ready_ = 0;  ///< words [0, ready_) belong to the generation being returned
  std::uint32_t seed_ = 0;
  bool firstGeneration_ = false;  ///< x_ is seed_'s seeding with its first ready_ words regenerated
};

}  // namespace detail

/** \brief Uniform sampler that counts its samples (the "iterations" metric of any planner)
 *  and draws from its own seeded generator, so a run is reproducible from its seed. The
 *  draws are those of OMPL's RealVectorStateSampler seeded with the same seed (its formulas
 *  over std::mt19937's sequence), from a generator seeded at the first draw (a plan whose
 *  straight motion is free draws nothing) that regenerates its state only as far as drawn. */
class CountingSampler : public ompl::base::RealVectorStateSampler {
 public:
  CountingSampler(const ompl::base::StateSpace* space, std::shared_ptr<RunCounters> counters, std::uint32_t seed)
      : ompl::base::RealVectorStateSampler(space), counters_(std::move(counters)), pendingSeed_(seed) {}
  /** \brief Gives the sampler the state of a new one made with seed (its generator and the
   *  normal distribution's saved value are its only state). */
  void reseed(std::uint32_t seed) {
    pendingSeed_ = seed;
    seedPending_ = true;
  }
  void sampleUniform(ompl::base::State* state) override;
  // KPIECE, EST and others sample near existing states instead: those count too.
  void sampleUniformNear(ompl::base::State* state, const ompl::base::State* near, double distance) override;
  void sampleGaussian(ompl::base::State* state, const ompl::base::State* mean, double stdDev) override;

 private:
  void beforeDraw();
  double uniformReal(double low, double high);

  std::shared_ptr<RunCounters> counters_;
  std::uint32_t pendingSeed_;
  bool seedPending_ = true;
  detail::Mt19937 generator_;
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace ccplan
