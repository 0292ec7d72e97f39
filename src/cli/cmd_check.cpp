// ccplan check: is one configuration collision-free, how far from the danger zone, and what is
// closest (issue 3, "Command line"; METHOD.md, "Collision model").
#include <cmath>
#include <iomanip>
#include <memory>

#include "ccplan/checkers.hpp"
#include "ccplan/scene.hpp"
#include "cli_common.hpp"

namespace ccplan::cli {

namespace {

/** The scene of --scene (the default 550 kV chamber without it); a bad file is bad input. */
Scene checkScene(const std::string& file) {
  if (file.empty()) return Scene::defaultScene();
  try {
    return loadScene(file);
  } catch (const SceneError& e) {
    throw InputError(e.what());
  }
}

}  // namespace

void addCheckCommands(CLI::App& app, int& exitCode) {
  auto robotFile = std::make_shared<std::string>();
  auto q = std::make_shared<std::string>();
  auto sceneFile = std::make_shared<std::string>();
  auto checkerName = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  CLI::App* c = app.add_subcommand(
      "check", "Whether a configuration is collision-free, its clearance and the closest obstacle "
               "(exit 0 free, 1 in collision, 2 bad input)");
  c->add_option("q", *q, "theta1,phi1,theta2,phi2 in rad")->required();
  c->add_option("--scene", *sceneFile, "scene JSON file (default: the 550 kV chamber of scenes/gis550.json)");
  c->add_option("--checker", *checkerName,
                "annulus or fcl (default: annulus for a scene without 3-D obstacles, else fcl)");
  c->add_flag("--json", *json, "one JSON object instead of text");
  addRobotOption(c, *robotFile);
  c->callback([robotFile, q, sceneFile, checkerName, json, &exitCode] {
    const Robot robot = robotFromArg(*robotFile).robot;
    const Eigen::VectorXd qv = parseList(*q, robot.dof(), "configuration");
    try {
      robot.checkConfig(qv);
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("configuration: ") + e.what());
    }
    const Scene scene = checkScene(*sceneFile);
    CheckerPtr checker;
    try {
      checker = makeChecker(checkerName->empty() ? defaultCheckerName(scene) : *checkerName, scene, BodyModel(robot));
    } catch (const std::invalid_argument& e) {
      throw InputError(std::string("--checker: ") + e.what());
    }
    const bool valid = checker->isValid(qv);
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
                       {"scene", scene.source}};
      std::cout << j.dump() << "\n";
    } else {
      std::cout << std::fixed << std::setprecision(3) << "valid      " << (valid ? "yes" : "no, in collision") << "\n"
                << "clearance  " << contact.clearance << " mm (" << checker->name() << " checker, scene "
                << scene.source << ")\n"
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
