#pragma once
/** \file irrt_connect.hpp
 *  \brief IRRT-Connect (the paper's Table 1, Sections 4.2-4.3): RRT-Connect with
 *  1. a step prior: eps from the start-goal distance D_q (2 Delta if D_q >= T1, 1.6 Delta if
 *     T2 <= D_q < T1, Delta otherwise);
 *  2. a greedy step: try multiples (0.5, 1, 1.5, 2) of eps towards the sample and keep the
 *     farthest collision-free one, in the extend and in the connect step;
 *  3. balance: always grow the smaller tree;
 *  4. pruning of the found path (keep the farthest waypoint visible from the last kept one).
 *  Each change can be switched off (ablation). OMPL 1.5's growTree is not virtual, so solve()
 *  is written here on RRTConnect's protected members. */

#include <string>
#include <vector>

#include <Eigen/Core>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

namespace ccplan {

/** \brief Settings of IRRT-Connect; every field is also an OMPL parameter of the planner.
 *  paper() is the paper's algorithm as Table 1 states it (multiples 0.5, 1, 1.5, 2 tried in
 *  increasing order in the extend and the connect step, balance and pruning on); the paper
 *  gives no Delta, T1, T2 (Delta 0.5, T1 5, T2 1 here). The defaults are chosen by
 *  tools/tune_irrt on the fixed problem suite (bench/problem_suite.hpp): among the settings
 *  that solve every run with paths no longer than stock RRTConnect's, the least geometric
 *  mean over the suite's parts of the median solve time relative to RRTConnect at its best
 *  range for that part (docs/planning.md, "Choosing the defaults", has the command and the
 *  table). They take long steps, fall back to one shorter one, and test the straight motion
 *  first; the paper's four changes stay switchable. */
struct IRRTSettings {
  double delta = 3.0;        ///< Delta, rad: base step (C-space distance)
  double t1 = 5.0;           ///< T1, rad: D_q at or above this gives eps = 2 Delta
  double t2 = 1.0;           ///< T2, rad: D_q below this gives eps = Delta
  std::vector<double> multipliers{1.0, 2.0};  ///< greedy step multiples of eps, increasing
  bool stepPrior = true;     ///< change 1
  bool greedyStep = true;    ///< change 2, in the extend step
  /** Change 2 in the connect step too (the paper); false: the connect step advances by the
   *  largest multiple of eps at a time, as RRTConnect does by its range. */
  bool greedyConnect = false;
  /** Order of the greedy step's candidates. false (the paper): increasing, each tested from
   *  the last accepted one, keep the farthest free; true: largest first, keep the first
   *  whose whole motion from the tree is free. */
  bool largestFirst = true;
  bool balance = true;       ///< change 3
  bool prune = true;         ///< change 4
  /** Before growing any tree, test the straight motion start -> goal and return it when it is
   *  free (what pruning would reduce any path to; not in the paper). */
  bool tryDirect = true;

  /** \brief The paper's IRRT-Connect (all four changes as Table 1 states them). */
  static IRRTSettings paper() {
    IRRTSettings s;
    s.delta = 0.5;
    s.t1 = 5.0;
    s.t2 = 1.0;
    s.multipliers = {0.5, 1.0, 1.5, 2.0};
    s.stepPrior = s.greedyStep = s.greedyConnect = s.balance = s.prune = true;
    s.largestFirst = s.tryDirect = false;
    return s;
  }
};

/** \brief What the last solve() did, beyond OMPL's status. */
struct IRRTStats {
  double dq = 0.0;             ///< D_q = sum |q_goal^i - q_init^i| (phi along the shorter arc)
  double eps = 0.0;            ///< the step chosen by the step prior
  std::size_t iterations = 0;  ///< loop iterations (one sample each)
  std::size_t rawPathNodes = 0;     ///< waypoints of the path the trees gave
  std::size_t prunedPathNodes = 0;  ///< after pruning (== raw when pruning is off)
};

class IRRTConnect : public ompl::geometric::RRTConnect {
 public:
  explicit IRRTConnect(const ompl::base::SpaceInformationPtr& si, const IRRTSettings& settings = {});
  ~IRRTConnect() override;

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void setup() override;
  void clear() override;

  const IRRTSettings& settings() const { return settings_; }
  void setSettings(const IRRTSettings& s);
  const IRRTStats& stats() const { return stats_; }
  /** \brief The path the trees gave in the last solve(), before pruning. */
  const std::vector<Eigen::VectorXd>& rawPath() const { return rawPath_; }
  /** \brief Seeds the planner's own RNG (the sampler is seeded through the state space). */
  void setSeed(std::uint32_t seed) { rng_.setLocalSeed(seed); }

  void setDelta(double v) { settings_.delta = v; }
  double getDelta() const { return settings_.delta; }
  void setT1(double v) { settings_.t1 = v; }
  double getT1() const { return settings_.t1; }
  void setT2(double v) { settings_.t2 = v; }
  double getT2() const { return settings_.t2; }
  void setStepPrior(bool v) { settings_.stepPrior = v; }
  bool getStepPrior() const { return settings_.stepPrior; }
  void setGreedyStep(bool v) { settings_.greedyStep = v; }
  bool getGreedyStep() const { return settings_.greedyStep; }
  void setBalance(bool v) { settings_.balance = v; }
  bool getBalance() const { return settings_.balance; }
  void setPrune(bool v) { settings_.prune = v; }
  bool getPrune() const { return settings_.prune; }
  void setGreedyConnect(bool v) { settings_.greedyConnect = v; }
  bool getGreedyConnect() const { return settings_.greedyConnect; }
  void setLargestFirst(bool v) { settings_.largestFirst = v; }
  bool getLargestFirst() const { return settings_.largestFirst; }
  void setTryDirect(bool v) { settings_.tryDirect = v; }
  bool getTryDirect() const { return settings_.tryDirect; }
  /** \brief Multipliers as text "0.5,1,1.5,2" (for OMPL parameter files). */
  void setMultipliers(std::string text);
  std::string getMultipliers() const;

  /** \brief Pruning (change 4) on any path of states: fixed = first; find the last waypoint
   *  connected to fixed by a valid motion, make it fixed, repeat until the goal. */
  static std::vector<const ompl::base::State*> prunePath(const ompl::base::SpaceInformationPtr& si,
                                                        const std::vector<const ompl::base::State*>& path);

 private:
  GrowState growGreedy(TreeData& tree, TreeGrowingInfo& tgi, Motion* rmotion, double eps,
                       const std::vector<double>& multiples);
  bool validEdge(bool startTree, const ompl::base::State* from, const ompl::base::State* to) const;

  IRRTSettings settings_;
  IRRTStats stats_;
  std::vector<Eigen::VectorXd> rawPath_;
  ompl::base::State* candidate_{nullptr};  ///< scratch for the greedy step, allocated in solve
  ompl::base::State* best_{nullptr};
};

}  // namespace ccplan
