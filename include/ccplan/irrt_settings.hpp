#pragma once
/** \file irrt_settings.hpp
 *  \brief The settings of IRRT-Connect as a plain struct, apart from the planner (which is an
 *  OMPL class, irrt_connect.hpp), so the planning facade can hold them without OMPL. */

#include <vector>

namespace ccplan {

/** \brief Settings of IRRT-Connect; every field is also an OMPL parameter of the planner.
 *  Delta, T1, T2 (the paper gives no values) were chosen by tools/tune_irrt over random
 *  start/goal pairs in the default and the 3-D scene: least collision work among the
 *  settings that solve every run with a mean path at most 10 % above the shortest, in both
 *  scenes (README, "Choosing Delta, T1, T2"). */
struct IRRTSettings {
  double delta = 0.5;        ///< Delta, rad: base step (C-space distance)
  double t1 = 5.0;           ///< T1, rad: D_q at or above this gives eps = 2 Delta
  double t2 = 1.0;           ///< T2, rad: D_q below this gives eps = Delta
  std::vector<double> multipliers{0.5, 1.0, 1.5, 2.0};  ///< greedy step multiples of eps, increasing
  bool stepPrior = true;
  bool greedyStep = true;
  bool balance = true;
  bool prune = true;
};

}  // namespace ccplan
