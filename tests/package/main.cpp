// Plans the paper's Example 1 through the installed package; exit 0 when solved.
#include <ccplan/kinematics/pcc.hpp>
#include <ccplan/planning/plan.hpp>
#include <ccplan/version.hpp>

#include <iostream>

int main() {
  ccplan::PlanProblem problem;
  problem.start = Eigen::Vector4d(1.57, 2.36, 1.10, 3.93);
  problem.goal = Eigen::VectorXd(Eigen::Vector4d(1.57, 3.93, 1.10, 2.36));
  const ccplan::PlanResult result = ccplan::plan(problem);
  std::cout << "ccplan " << ccplan::kVersion << ": " << ccplan::toString(result.status) << ", "
            << result.path.size() << " waypoints\n";
  return result.solved() ? 0 : 1;
}
