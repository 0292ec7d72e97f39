#pragma once
/** \file planning/ompl/irrt_connect.hpp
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

#include "ccplan/planning/irrt_options.hpp"
#include "ccplan/planning/ompl/adapters.hpp"

namespace ccplan {

/** \brief What the last solve() did, beyond OMPL's status. */
struct IRRTStats {
  double dq = 0.0;             ///< D_q = sum |q_goal^i - q_init^i| (phi along the shorter arc)
  double eps = 0.0;            ///< the step chosen by the step prior
  std::size_t iterations = 0;  ///< loop iterations (one sample each)
  std::size_t rawPathNodes = 0;     ///< waypoints of the path the trees gave
  std::size_t prunedPathNodes = 0;  ///< after pruning (== raw when pruning is off)
  std::size_t refutedEdges = 0;     ///< lazy: deferred edges whose certified check failed
  std::size_t bypassedEdges = 0;    ///< lazy, with pruning: deferred edges of the path a shortcut passed by (never certified)
};

class IRRTConnect : public ompl::geometric::RRTConnect {
 public:
  explicit IRRTConnect(const ompl::base::SpaceInformationPtr& si, const IRRTOptions& options = {});
  ~IRRTConnect() override;

  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void setup() override;
  void clear() override;

  const IRRTOptions& options() const { return options_; }
  void setOptions(const IRRTOptions& s);
  const IRRTStats& stats() const { return stats_; }
  /** \brief The path the trees gave in the last solve(), before pruning. */
  const std::vector<Eigen::VectorXd>& rawPath() const { return rawPath_; }
  /** \brief Seeds the planner's own RNG (the sampler is seeded through the state space). */
  void setSeed(std::uint32_t seed) { rng_.setLocalSeed(seed); }

  void setDelta(double v) { options_.delta = v; }
  double getDelta() const { return options_.delta; }
  void setT1(double v) { options_.t1 = v; }
  double getT1() const { return options_.t1; }
  void setT2(double v) { options_.t2 = v; }
  double getT2() const { return options_.t2; }
  void setStepPrior(bool v) { options_.stepPrior = v; }
  bool getStepPrior() const { return options_.stepPrior; }
  void setGreedyStep(bool v) { options_.greedyStep = v; }
  bool getGreedyStep() const { return options_.greedyStep; }
  void setBalance(bool v) { options_.balance = v; }
  bool getBalance() const { return options_.balance; }
  void setPrune(bool v) { options_.prune = v; }
  bool getPrune() const { return options_.prune; }
  void setGreedyConnect(bool v) { options_.greedyConnect = v; }
  bool getGreedyConnect() const { return options_.greedyConnect; }
  void setLargestFirst(bool v) { options_.largestFirst = v; }
  bool getLargestFirst() const { return options_.largestFirst; }
  void setTryDirect(bool v) { options_.tryDirect = v; }
  bool getTryDirect() const { return options_.tryDirect; }
  void setLazy(bool v) { options_.lazy = v; }
  bool getLazy() const { return options_.lazy; }
  /** \brief Multipliers as text "0.5,1,1.5,2" (for OMPL parameter files). */
  void setMultipliers(std::string text);
  std::string getMultipliers() const;

  /** \brief Pruning (change 4) on any path of states: fixed = first; find the last waypoint
   *  connected to fixed by a valid motion, make it fixed, repeat until the goal.
   *  directRefused: the motion from the first state to the last is known to collide (the
   *  planner tried it first), so it is not checked again. */
  static std::vector<const ompl::base::State*> prunePath(const ompl::base::SpaceInformationPtr& si,
                                                        const std::vector<const ompl::base::State*>& path,
                                                        bool directRefused = false);

 private:
  GrowState growGreedy(TreeData& tree, TreeGrowingInfo& tgi, Motion* rmotion, double eps,
                       const std::vector<double>& multiples);
  enum class Edge { refused, certified, deferred };
  /** \brief Whether the edge from -> to may join the tree: its certified motion check. With
   *  lazy edges the check of a deferred edge follows in certifyPath: with certified_, a short
   *  edge is certified now and a long one only probed (the probe clearances are left in
   *  probes); without, every edge is probed by probedEdge. */
  Edge acceptEdge(bool startTree, const ompl::base::State* from, const ompl::base::State* to, MotionEnds& probes);
  /** \brief lazy, without certified_: the validity test at the end and the eighths of
   *  from -> to. */
  bool probedEdge(const ompl::base::State* from, const ompl::base::State* to);
  /** \brief lazy: certifies the deferred edges on the path through the two meeting motions,
   *  root to leaf; at the first refuted one cuts it and returns false. */
  bool certifyPath(Motion* startMotion, Motion* goalMotion);
  /** \brief lazy: certifies the edge from motion m to its parent if it is deferred (in the
   *  direction acceptEdge checked it); when refuted, cuts m's subtree and returns false. */
  bool certifyEdge(bool startSide, Motion* m);
  /** \brief lazy and prune: prunePath on the path the trees gave, whose edge i is owners[i]'s
   *  to its parent (the first startEdges in the start tree). A shortcut is certified by
   *  checkMotion; a tree edge only if the pruned path keeps it (certifyEdge). Returns false
   *  when a kept edge is refuted (it is cut, and the search goes on). */
  bool prunePathLazy(const std::vector<const ompl::base::State*>& path, const std::vector<Motion*>& owners,
                     std::size_t startEdges, bool directRefused, std::vector<const ompl::base::State*>& out);
  /** \brief Removes m and every motion below it from the tree, and frees them. */
  void cutSubtree(TreeData& tree, Motion* m);

  IRRTOptions options_;
  IRRTStats stats_;
  std::vector<Eigen::VectorXd> rawPath_;
  // Scratch states of solve() (the sample, the greedy step's candidate and best point, and
  // RRTConnect's TreeGrowingInfo state), allocated by the first solve and kept until the
  // planner is destroyed: a reused planner allocates none per solve.
  ompl::base::State* candidate_{nullptr};
  ompl::base::State* best_{nullptr};
  ompl::base::State* sample_{nullptr};
  ompl::base::State* grown_{nullptr};
  ompl::base::State* probe_{nullptr};
  std::vector<double> extendMult_, connectMult_;  ///< solve()'s greedy candidates (change 2)
  /** lazy: a tree motion whose edge is not certified yet, and the clearances its probes gave
   *  (in the direction the edge is checked). */
  struct Deferred {
    const Motion* motion;
    MotionEnds probes;
  };
  /** \brief lazy: m's entry in deferred_, or deferred_.end() when its edge is not deferred. */
  std::vector<Deferred>::iterator deferredOf(const Motion* m);
  /** ccplan's certified motion validator, when the space information has it and its checker's
   *  validity test gives the clearance (setup()): lazy edges are then probed by clearances. */
  const CertifiedMotionValidator* certified_{nullptr};
  // lazy: the deferred edges, and scratch lists of cutSubtree; members, so that a reused
  // planner keeps their storage.
  std::vector<Deferred> deferred_;
  /** The start and goal states whose straight motion this solve tried first and refused. */
  std::pair<const ompl::base::State*, const ompl::base::State*> directRefused_{nullptr, nullptr};
  std::vector<Motion*> chain_, listed_, cut_;
  // lazy and prune: the path's edge owners and the pruned path (members, as above).
  std::vector<Motion*> owners_;
  std::vector<const ompl::base::State*> pruned_;
};

}  // namespace ccplan
