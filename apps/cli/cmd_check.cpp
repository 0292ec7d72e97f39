// ccplan check: is one configuration collision-free, how far from the danger zone, and what is
// closest (the paper's Fig. 7 test or the 3-D model).
#include <cmath>
#include <iomanip>
#include <memory>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/collision/scene.hpp"
#include "cli_common.hpp"

namespace ccplan::cli {

void addCheckCommands(CLI::App& app, int& exitCode) {
  auto robotFile = std::make_shared<std::string>();
  auto q = std::make_shared<std::string>();
  auto sceneFile = std::make_shared<std::string>();
  auto checkerName = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false), ignore = std::make_shared<bool>(false);
  auto floor = std::make_shared<double>(0.1);
  CLI::App* c = app.add_subcommand(
      "check", "Whether a configuration is collision-free, its clearance and the closest obstacle "
               "(exit 0 free, 1 in collision, 2 bad input)");
  c->add_option("q", *q, "theta1,phi1,theta2,phi2 in rad")->required();
  c->add_option("--scene", *sceneFile, "scene JSON file (default: the 550 kV chamber of scenes/gis550.json)");
  addCheckerOptions(c, *checkerName, *ignore);
  c->add_option("--floor", *floor, "free needs at least this clearance, mm: the planner's certified motion floor")
      ->capture_default_str();
  c->add_flag("--json", *json, "one JSON object instead of text");
  addRobotOption(c, *robotFile);
  c->callback([robotFile, q, sceneFile, checkerName, json, ignore, floor, &exitCode] {
    const Robot robot = robotFromArg(*robotFile).robot;
    try {
      validateClearanceFloor(*floor);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--floor: ") + e.what());
    }
    const Eigen::VectorXd qv = parseList(*q, robot.dof(), "configuration");
    try {
      robot.checkConfig(qv);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("configuration: ") + e.what());
    }
    const Scene scene = sceneFromArg(*sceneFile);
    const CheckerPtr checker = checkerFromArgs(scene, *checkerName, *ignore, robot);
    // The planner's definition: clearance at least the motion floor (below it no certified
    // motion can leave q), so check and plan agree on every start and goal.
    const bool inCollision = !checker->isValid(qv);
    const bool valid = !inCollision && isFree(*checker, qv, *floor);
    const Contact contact = checker->closest(qv);
    const std::string closest = contact.obstacle.empty() ? "none" : contact.obstacle;
    if (*json) {
      // clearance_mm is null when nothing is in the scene (infinite clearance).
      nlohmann::ordered_json j{{"valid", valid},
                       {"clearance_mm", std::isfinite(contact.clearance) ? nlohmann::ordered_json(contact.clearance)
                                                                          : nlohmann::ordered_json(nullptr)},
                       {"checker", checker->name()},
                       {"closest", closest},
                       {"sphere", contact.sphere},
                       {"arc_length_mm", contact.arcLength},
                       {"representation_error_mm", checker->representationError()},
                       {"floor_mm", *floor},
                       {"scene", scene.source},
                       {"obstacles_ignored", ignoresObstacles(*checker, scene)}};
      std::cout << j.dump() << "\n";
    } else {
      std::cout << std::fixed << std::setprecision(3) << "valid      "
                << (valid ? "yes" : inCollision ? "no, in collision" : "no, clearance below the motion floor") << "\n"
                << "clearance  " << contact.clearance << " mm (" << checker->name() << " checker, scene "
                << scene.source << ", floor " << *floor << " mm"
                << (ignoresObstacles(*checker, scene) ? ", its 3-D obstacles ignored as asked" : "") << ")\n"
                << "closest    " << closest;
      if (contact.sphere >= 0)
        std::cout << " (sphere " << contact.sphere << " at arc length " << std::setprecision(1) << contact.arcLength
                  << " mm)";
      std::cout << "\n";
    }
    exitCode = valid ? kSuccess : kNoSolution;  // 1: in collision
  });
}

}  // namespace ccplan::cli
