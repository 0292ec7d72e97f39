#pragma once
/** \file planning/irrt_options.hpp
 *  \brief The options of IRRT-Connect as a plain struct, apart from the planner (which is an
 *  OMPL class, planning/ompl/irrt_connect.hpp), so the planning facade can hold them without OMPL. */

#include <vector>

namespace ccplan {

/** \brief Options of IRRT-Connect; every field is also an OMPL parameter of the planner.
 *  paper() is the paper's algorithm as Table 1 states it (multiples 0.5, 1, 1.5, 2 tried in
 *  increasing order in the extend and the connect step, balance and pruning on); the paper
 *  gives no Delta, T1, T2 (Delta 0.5, T1 5, T2 1 here). The defaults are chosen by
 *  tools/tune_irrt on the fixed problem suite (bench/problem_suite.hpp): among the settings
 *  that solve every run with paths no longer than stock RRTConnect's, the least geometric
 *  mean over the suite's parts of the median solve time relative to RRTConnect at its best
 *  range for that part (docs/planning.md, "Choosing the defaults", has the command and the
 *  table). They take long steps, fall back to one shorter one, test the straight motion
 *  first and defer each tree edge's certification to the paths that join the trees (lazy);
 *  the paper's four changes stay switchable. */
struct IRRTOptions {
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
  /** Defer each long tree edge's certified motion check (not in the paper): an edge joins its
   *  tree when its end and its probes pass (the certified march's own first clearances where
   *  the checker's validity test costs one, else the cheaper validity test), and it is
   *  certified only when it lies on a path joining the trees, and with pruning only when the
   *  pruned path keeps it (a shortcut that passes it by is certified instead); a refuted edge
   *  is cut from its tree with the subtree below it, and the search goes on. The returned path
   *  is certified edge by edge as always. */
  bool lazy = true;

  friend bool operator==(const IRRTOptions& a, const IRRTOptions& b) {
    return a.delta == b.delta && a.t1 == b.t1 && a.t2 == b.t2 && a.multipliers == b.multipliers &&
           a.stepPrior == b.stepPrior && a.greedyStep == b.greedyStep && a.greedyConnect == b.greedyConnect &&
           a.largestFirst == b.largestFirst && a.balance == b.balance && a.prune == b.prune &&
           a.tryDirect == b.tryDirect && a.lazy == b.lazy;
  }
  friend bool operator!=(const IRRTOptions& a, const IRRTOptions& b) { return !(a == b); }

  /** \brief The paper's IRRT-Connect (all four changes as Table 1 states them). */
  static IRRTOptions paper() {
    IRRTOptions s;
    s.delta = 0.5;
    s.t1 = 5.0;
    s.t2 = 1.0;
    s.multipliers = {0.5, 1.0, 1.5, 2.0};
    s.stepPrior = s.greedyStep = s.greedyConnect = s.balance = s.prune = true;
    s.largestFirst = s.tryDirect = s.lazy = false;
    return s;
  }
};
// operator== compares every field (plan() keeps planners keyed by their options): a new field
// must join it, which this reminds of.
static_assert(sizeof(IRRTOptions) == 3 * sizeof(double) + sizeof(std::vector<double>) + 8 * sizeof(bool),
              "IRRTOptions has a new field: compare it in operator==");

}  // namespace ccplan
