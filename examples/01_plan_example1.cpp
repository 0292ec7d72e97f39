/** \file 01_plan_example1.cpp
 *  \brief The paper's Example 1 (Lang et al., Sensors 2025, Table 2): plan the large
 *  configuration change q_init = (1.57, 2.36, 1.10, 3.93) -> q_goal = (1.57, 3.93, 1.10, 2.36)
 *  in the default GIS chamber with IRRT-Connect and RRT-Connect, and print each path with the
 *  tool position and the six cable length changes (IK1) at every waypoint.
 *  Exits 1 if a planner fails, so it doubles as a test. */

#include <cstdio>

#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/planning/plan.hpp"

int main() {
  using namespace ccplan;
  PlanProblem problem;  // prototype robot, default scene, the checker that sees it (annulus)
  const Robot robot = Robot::prototype();
  problem.start = Eigen::Vector4d(1.57, 2.36, 1.10, 3.93);
  problem.goal = Eigen::VectorXd(Eigen::Vector4d(1.57, 3.93, 1.10, 2.36));

  for (const char* planner : {"irrt", "rrtconnect"}) {
    PlanOptions options;
    options.planner = planner;
    options.seed = 0;
    const PlanResult r = plan(problem, options);
    std::printf("%s: %s (%s)\n", planner, toString(r.status).c_str(), r.message.c_str());
    if (!r.solved()) return 1;
    const PlanMetrics& m = r.metrics;
    std::printf("  iterations %llu, tree nodes %llu, leaf nodes %llu, path nodes %llu (raw %llu), %.3f ms\n",
                static_cast<unsigned long long>(m.iterations), static_cast<unsigned long long>(m.treeNodes),
                static_cast<unsigned long long>(m.leafNodes), static_cast<unsigned long long>(m.pathNodes),
                static_cast<unsigned long long>(m.pathNodesRaw), m.planTimeS * 1e3);
    std::printf("  %-3s %7s %7s %7s %7s | %8s %8s %8s | %s\n", "#", "theta1", "phi1", "theta2", "phi2", "x", "y",
                "z", "cable changes dl1_1 .. dl2_3 (mm)");
    for (std::size_t i = 0; i < r.path.size(); ++i) {
      const Eigen::VectorXd& q = r.path[i];
      const Eigen::Vector3d p = toolPose(robot, q).translation();
      const Eigen::VectorXd dl = cableChanges(robot, q);
      std::printf("  %-3zu %7.3f %7.3f %7.3f %7.3f | %8.2f %8.2f %8.2f |", i, q[0], q[1], q[2], q[3], p.x(), p.y(),
                  p.z());
      for (Eigen::Index k = 0; k < dl.size(); ++k) std::printf(" %6.2f", dl[k]);
      std::printf("\n");
    }
  }
  return 0;
}
