#pragma once
// Shared parts of the ccplan command line: argument parsing with one-line errors, exit codes.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "ccplan/collision/make_checker.hpp"
#include "ccplan/kinematics/robot_file.hpp"
#include "ccplan/collision/scene.hpp"
#include "ccplan/trajectory/cable_commands.hpp"
#include "io/format.hpp"

namespace ccplan::cli {

/// Exit codes of every command (README, "Command line").
enum ExitCode : int { kSuccess = 0, kNoSolution = 1, kBadInput = 2 };

/// Bad input: main() prints "ccplan: <what>" on one line and exits with kBadInput (with
/// --json, also {"status": status, "message": what} on stdout).
struct InputError : std::runtime_error {
  explicit InputError(const std::string& what, std::string statusName = "invalid_input")
      : std::runtime_error(what), status(std::move(statusName)) {}
  std::string status;  ///< a plan status string: "invalid_input", "out_of_bounds", ...
};

/// Parses "a,b,c" into exactly `count` finite numbers (count 0: any number >= 1).
inline Eigen::VectorXd parseList(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t"), e = item.find_last_not_of(" \t");
    const std::string t = b == std::string::npos ? std::string() : item.substr(b, e - b + 1);
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size())
      throw InputError(what + ": '" + t + "' is not a number");
    if (!std::isfinite(x)) throw InputError(what + ": '" + t + "' is not a finite number");
    v.push_back(x);
  }
  if (!text.empty() && text.back() == ',') throw InputError(what + ": trailing comma");
  if (count != 0 && v.size() != count)
    throw InputError(what + ": expected " + std::to_string(count) + " comma-separated numbers, got " +
                     std::to_string(v.size()));
  if (v.empty()) throw InputError(what + ": no numbers given");
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

inline nlohmann::json toJson(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

/// "(a, b, ...)", each number as the library writes one with `decimals` digits after the point.
inline std::string fmtVec(const Eigen::Ref<const Eigen::VectorXd>& v, int decimals = 4) {
  std::string s = "(";
  for (Eigen::Index i = 0; i < v.size(); ++i) s += (i ? ", " : "") + ccplan::detail::formatFixed(v[i], decimals);
  return s + ")";
}

/// The scene of --scene FILE (the default GIS scene when empty); a bad file is bad input.
inline Scene sceneFromArg(const std::string& file) {
  if (file.empty()) return Scene::defaultScene();
  try {
    return loadScene(file);
  } catch (const SceneError& e) {
    throw InputError(e.what());
  }
}

/// The checker of --checker NAME on a scene; empty NAME picks the one that sees the whole
/// scene (annulus without 3-D obstacles, fcl with them). "annulus" on a scene with 3-D
/// obstacles is bad input unless --ignore-obstacles was given.
inline CheckerPtr checkerFromArgs(const Scene& scene, const std::string& name, bool ignoreObstacles,
                                  const Robot& robot = Robot::prototype()) {
  try {
    return makeChecker(name, scene, BodyModel(robot), ignoreObstacles);
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("--checker: ") + e.what());
  }
}

/// The --checker and --ignore-obstacles options of every command that checks collisions.
inline void addCheckerOptions(CLI::App* c, std::string& checker, bool& ignoreObstacles) {
  c->add_option("--checker", checker,
                "annulus, fcl, sdf or sdf:CELL_MM (default: the one that sees the whole scene: annulus for a "
                "cavity alone, sdf with 3-D obstacles)");
  c->add_flag("--ignore-obstacles", ignoreObstacles,
              "allow --checker annulus in a scene with 3-D obstacles, which it cannot see (the output says so)");
}

/// A --json output's "obstacles_ignored" (true only when 3-D obstacles went unchecked).
inline bool ignoresObstacles(const Checker& checker, const Scene& scene) {
  return checkerIgnoresObstacles(checker.name(), scene);
}

/// Every option that takes a value refuses an empty one (--goal ""): it would otherwise read
/// as "not given" and silently fall back to the default.
inline void rejectEmptyValues(CLI::App& app) {
  const CLI::Validator nonEmpty([](std::string& v) { return v.empty() ? std::string("empty value") : std::string(); },
                                "", "NONEMPTY");
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    for (CLI::Option* o : sub->get_options([](CLI::Option* o) { return o->get_expected_min() > 0; }))
      o->check(nonEmpty);
}

/// Output that cannot be written (a full disk, a closed pipe) is an error, not a success.
inline void checkStdout() {
  std::cout.flush();
  if (!std::cout) throw InputError("cannot write to standard output");
}

/// --robot FILE on a command that uses the robot.
inline void addRobotOption(CLI::App* c, std::string& file) {
  c->add_option("--robot", file, "robot description file (JSON, docs/robot-file.md); default: the paper's prototype");
}

/// The robot and trajectory limits of --robot FILE (the prototype and the default limits when
/// empty); a bad file is bad input.
inline RobotDescription robotFromArg(const std::string& file) {
  if (file.empty()) return RobotDescription{};
  try {
    return loadRobot(file);
  } catch (const RobotFileError& e) {
    throw InputError(e.what());
  }
}

/// limits with the values of --theta-velocity ... (keys without the dashes) over them; a value
/// that is not > 0 and finite is bad input naming the option.
inline TrajectoryLimits limitsWithOptions(TrajectoryLimits limits, const std::map<std::string, double>& options,
                                          std::size_t dof) {
  const std::map<std::string, double TrajectoryLimits::*> fields{
      {"theta-velocity", &TrajectoryLimits::thetaVelocity},   {"theta-acceleration", &TrajectoryLimits::thetaAcceleration},
      {"phi-velocity", &TrajectoryLimits::phiVelocity},       {"phi-acceleration", &TrajectoryLimits::phiAcceleration},
      {"cable-velocity", &TrajectoryLimits::cableVelocity},   {"cable-acceleration", &TrajectoryLimits::cableAcceleration}};
  for (const auto& [name, value] : options) {
    if (!(value > 0.0) || !std::isfinite(value))
      throw InputError("--" + name + " must be > 0 and finite (got " + std::to_string(value) + ")");
    limits.*fields.at(name) = value;
  }
  try {
    limits.validate(dof);
  } catch (const std::invalid_argument& e) {
    throw InputError(e.what());
  }
  return limits;
}

/// Adds --theta-velocity ... --cable-acceleration to c, collected into options.
inline void addLimitOptions(CLI::App* c, std::map<std::string, double>& options) {
  for (const char* name : {"theta-velocity", "theta-acceleration", "phi-velocity", "phi-acceleration", "cable-velocity",
                           "cable-acceleration"})
    c->add_option_function<double>(std::string("--") + name, [&options, name](double v) { options[name] = v; },
                                   std::string("trajectory limit (rad/s, rad/s^2, mm/s, mm/s^2), over the robot file's"));
}

/// What `ccplan stream` and `ccplan plan --stream` share (cmd_stream.cpp).
struct StreamCliArgs {
  std::string device;      ///< serial device, or udp:HOST:PORT
  int baud = 115200;
  std::size_t ackTimeout = 5;
  int rtPriority = 50;     ///< SCHED_FIFO priority of the send loop when permitted (0: off)
  std::string log;
  bool progress = true, json = false;
  bool checkStart = false;  ///< query the controller's positions before row 0
};
/// Streams commands to args.device for robot within limits; prints the outcome. Exit code: 0 all
/// rows sent, 1 a safe stop, 2 bad input (an unusable device).
int streamToDevice(const CableCommands& commands, const Robot& robot, const TrajectoryLimits& limits,
                   double period, const StreamCliArgs& args);

/// Each command module adds its subcommands; the callback it sets stores the exit code.
void addKinematicsCommands(CLI::App& app, int& exitCode);
void addCheckCommands(CLI::App& app, int& exitCode);
void addPlanCommands(CLI::App& app, int& exitCode);
void addStreamCommands(CLI::App& app, int& exitCode);

}  // namespace ccplan::cli
