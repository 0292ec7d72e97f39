// ccplan fk / ik / cables-to-q: the kinematics maps FK2, IK2 and FK1 (docs/method.md).
#include <iomanip>
#include <memory>

#include "ccplan/kinematics/cables.hpp"
#include "ccplan/kinematics/ik.hpp"
#include "ccplan/kinematics/pcc.hpp"
#include "cli_common.hpp"

namespace ccplan::cli {

void addKinematicsCommands(CLI::App& app, int& exitCode) {
  auto robotFile = std::make_shared<std::string>();

  {
    auto q = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App* fk = app.add_subcommand("fk", "Tool pose and the six cable changes of a configuration");
    fk->add_option("q", *q, "theta1,phi1,theta2,phi2 in rad")->required();
    fk->add_flag("--json", *json, "one JSON object instead of text");
    addRobotOption(fk, *robotFile);
    fk->callback([robotFile, q, json, &exitCode] {
      const Robot robot = robotFromArg(*robotFile).robot;
      const Eigen::VectorXd qv = parseList(*q, robot.dof(), "configuration");
      try {
        robot.checkConfig(qv);
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("configuration: ") + e.what());
      }
      const Pose6 pose = poseVector(toolPose(robot, qv));
      const Eigen::VectorXd dl = cableChanges(robot, qv);
      if (*json) {
        nlohmann::json j{{"q", toJson(qv)},
                         {"position", toJson(pose.head<3>())},
                         {"euler_zyx", toJson(pose.tail<3>())},
                         {"cables", toJson(dl)}};
        std::cout << j.dump() << "\n";
      } else {
        std::cout << "q              " << fmtVec(qv) << " rad\n"
                  << "position       " << fmtVec(pose.head<3>(), 2) << " mm\n"
                  << "euler zyx      " << fmtVec(pose.tail<3>(), 3) << " rad (yaw, pitch, roll)\n"
                  << "cable changes  " << fmtVec(dl, 3) << " mm (dl1_1 .. dl2_3)\n";
      }
      exitCode = kSuccess;
    });
  }
  {
    auto xyz = std::make_shared<std::string>();
    auto axis = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App* ik = app.add_subcommand("ik", "Every configuration found that puts the tool at X,Y,Z");
    ik->add_option("xyz", *xyz, "target position X,Y,Z in mm")->required();
    ik->add_option("--axis", *axis, "also point the tool axis along AX,AY,AZ");
    ik->add_flag("--json", *json, "one JSON object instead of text");
    addRobotOption(ik, *robotFile);
    ik->callback([robotFile, xyz, axis, json, &exitCode] {
      const Robot robot = robotFromArg(*robotFile).robot;
      IkTarget target;
      target.position = parseList(*xyz, 3, "target position");
      if (!axis->empty()) {
        const Eigen::Vector3d a = parseList(*axis, 3, "--axis");
        if (!(a.cwiseAbs().maxCoeff() > 0.0)) throw InputError("--axis: zero vector");
        target.axis = a;
      }
      const IkResult r = solveIk(robot, target);
      if (*json) {
        nlohmann::json sols = nlohmann::json::array();
        for (const IkSolution& s : r.solutions)
          sols.push_back({{"q", toJson(s.q)}, {"residual_mm", s.residual},
                          {"position_error_mm", s.positionErrorMm}, {"axis_error_rad", s.axisErrorRad}});
        nlohmann::json j{{"solutions", sols}, {"best_residual_mm", r.bestResidual}};
        if (!r.found) j["message"] = r.message;
        std::cout << j.dump() << "\n";
      } else if (r.found) {
        std::cout << r.solutions.size() << " solution(s)\n";
        for (const IkSolution& s : r.solutions)
          std::cout << "  q = " << fmtVec(s.q) << "  residual " << std::setprecision(3)
                    << std::scientific << s.residual << std::defaultfloat << " mm\n";
      } else {
        std::cout << r.message << "\n";
      }
      exitCode = r.found ? kSuccess : kNoSolution;
    });
  }
  {
    auto dl = std::make_shared<std::string>();
    auto json = std::make_shared<bool>(false);
    CLI::App* c = app.add_subcommand("cables-to-q", "FK1: the configuration from six cable changes");
    c->add_option("dl", *dl, "D1,...,D6 in mm (dl1_1, dl1_2, dl1_3, dl2_1, dl2_2, dl2_3)")->required();
    c->add_flag("--json", *json, "one JSON object instead of text");
    addRobotOption(c, *robotFile);
    c->callback([robotFile, dl, json, &exitCode] {
      const Robot robot = robotFromArg(*robotFile).robot;
      const CableSolution s = configFromCables(robot, parseList(*dl, robot.numCables(), "cable changes"));
      if (*json) {
        nlohmann::json j{{"q", toJson(s.q)}, {"residual_mm", s.residualMm}};
        if (!s.withinLimits) j["message"] = s.message;
        std::cout << j.dump() << "\n";
      } else {
        std::cout << "q         " << fmtVec(s.q) << " rad\nresidual  " << s.residualMm << " mm\n";
        if (!s.withinLimits) std::cout << s.message << "\n";
      }
      exitCode = s.withinLimits ? kSuccess : kNoSolution;
    });
  }
}

}  // namespace ccplan::cli
