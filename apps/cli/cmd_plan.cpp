// ccplan plan / check-motion: the planning facade and the certified motion check.
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <memory>
#include <map>
#include <optional>
#include <sstream>

#include "ccplan/kinematics/pcc.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "ccplan/planning/plan.hpp"
#include "ccplan/trajectory/trajectory.hpp"
#include "cli_common.hpp"
#include "io/format.hpp"
#include "output_dir.hpp"
#include "cli_view.hpp"

namespace ccplan::cli {
namespace {

// Numbers in messages as the library writes them (six significant digits, a stream's default).
using ccplan::detail::formatNumber;

// The paper's Example 1 (docs/method.md), the default problem of `ccplan plan`.
const char* const kExample1Start = "1.57,2.36,1.10,3.93";
const char* const kExample1Goal = "1.57,3.93,1.10,2.36";

struct PlanArgs {
  std::string scene, checker, start = kExample1Start, goal, goalXyz, planner = "irrt", out;
  std::uint32_t seed = 0;
  double timeLimit = 1.0, period = 0.05;
  std::optional<double> duration;  ///< --duration; unset: the shortest the limits allow
  bool blend = false;
  bool noPrune = false, simplify = false, json = false, ignoreObstacles = false, noView = false;
  bool paper = false;  ///< --paper: IRRTOptions::paper() instead of the defaults
  std::optional<double> range;     ///< --range
  std::vector<std::string> params; ///< --param NAME=VALUE, as given
  std::string robot;               ///< --robot FILE
  TrajectoryLimits limits;         ///< the robot file's, then the limit options'
  std::map<std::string, double> limitOptions;  ///< --cable-velocity ... as given
  std::string stream;              ///< --stream DEVICE: send the trajectory after planning
  StreamCliArgs streamArgs;
};

nlohmann::json pathJson(const std::vector<Eigen::VectorXd>& path) {
  nlohmann::json a = nlohmann::json::array();
  for (const Eigen::VectorXd& q : path) a.push_back(toJson(q));
  return a;
}

nlohmann::json resultJson(const PlanResult& r, const PlanArgs& a) {
  nlohmann::json j;
  forEachResultField(r, [&j](const char* key, const auto& value) { j[key] = value; });
  j["scene"] = a.scene.empty() ? "default" : a.scene;
  j["path"] = pathJson(r.path);
  j["raw_path"] = pathJson(r.rawPath);
  return j;
}

void writePathCsv(const std::string& file, const std::vector<Eigen::VectorXd>& path, std::size_t segments) {
  std::ostringstream os;
  for (std::size_t i = 0; i < segments; ++i)
    os << (i ? "," : "") << "theta" << i + 1 << ",phi" << i + 1;
  os << "\n" << std::setprecision(17);
  for (const Eigen::VectorXd& q : path) {
    for (Eigen::Index i = 0; i < q.size(); ++i) os << (i ? "," : "") << q[i];
    os << "\n";
  }
  writeTextFile(file, os.str());
}

/** The trajectory of a solved path with the command line's options. A --duration shorter
 *  than the limits allow is bad input, reported with the shortest one. */
Trajectory planTrajectory(const PlanResult& r, const PlanArgs& a) {
  TrajectoryOptions to;
  to.period = a.period;
  to.blend = a.blend;
  to.duration = a.duration;
  // Built once; the limit check is ours, so the message can name the option.
  to.enforceLimits = false;
  try {
    Trajectory trajectory = makeTrajectory(r, a.limits, to);
    if (a.duration && *a.duration < trajectory.minimumDuration() * (1.0 - 1e-12))
      throw InputError("--duration " + formatNumber(*a.duration, 6) + " s is shorter than the " +
                       formatNumber(trajectory.minimumDuration(), 6) +
                       " s the joint and cable velocity and acceleration limits allow for this path");
    return trajectory;
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("trajectory: ") + e.what());
  }
}

void printSummary(const PlanResult& r, const PlanProblem& p, const PlanArgs& a) {
  const Robot& robot = *r.robot;
  const Checker& checker = *r.collisionChecker;
  const bool example1 = a.start == kExample1Start && a.goal.empty() && a.goalXyz.empty();
  std::cout << "ccplan plan: " << (example1 ? "the paper's Example 1" : "start -> goal") << " in the "
            << (a.scene.empty() ? "default GIS scene" : "scene " + a.scene) << " (" << checker.name()
            << " checker" << (r.obstaclesIgnored ? ", its 3-D obstacles IGNORED as asked" : "") << "), planner "
            << r.planner << ", seed " << r.seed << (r.reproducible ? "" : " (not reproducible with this planner)")
            << "\n";
  auto toolAt = [&](const Eigen::VectorXd& q) {
    return robot.inBounds(q) ? "  tool at " + fmtVec(toolPose(robot, q).translation(), 2) + " mm" : std::string();
  };
  std::cout << "  start  q = " << fmtVec(p.start) << toolAt(p.start) << "\n";
  if (p.goal)
    std::cout << "  goal   q = " << fmtVec(*p.goal) << toolAt(*p.goal) << "\n";
  else if (p.goalPosition)
    std::cout << "  goal   tool at " << fmtVec(*p.goalPosition, 2) << " mm (IK2)\n";
  std::cout << "  status " << toString(r.status) << ": " << r.message << "\n";
  if (!r.solved()) return;
  const PlanMetrics& m = r.metrics;
  std::cout << "  iterations " << m.iterations << ", tree nodes " << m.treeNodes << " (" << m.leafNodes
            << " leaves), path nodes " << m.pathNodesRaw << " -> " << m.pathNodes << ", validity checks "
            << m.validityChecks << ", motion checks " << m.motionChecks << "\n";
  std::cout << "  plan time " << std::fixed << std::setprecision(3) << m.planTimeS * 1e3 << " ms, path length "
            << m.pathLength << " rad\n";
  std::cout << "  waypoints (theta1, phi1, theta2, phi2) rad, tool position mm, clearance mm:\n";
  for (std::size_t i = 0; i < r.path.size(); ++i)
    std::cout << "    " << std::setw(2) << i << "  " << fmtVec(r.path[i]) << "  "
              << fmtVec(toolPose(robot, r.path[i]).translation(), 1) << "  " << std::setprecision(1)
              << checker.clearance(r.path[i]) << "\n";
  std::cout << std::defaultfloat;
}

}  // namespace

void addPlanCommands(CLI::App& app, int& exitCode) {
  {
    auto a = std::make_shared<PlanArgs>();
    CLI::App* c = app.add_subcommand(
        "plan", "Plan a collision-free path (no arguments: the paper's Example 1 in the default GIS scene)");
    c->add_option("--scene", a->scene, "scene file (JSON); default: the default GIS scene");
    addCheckerOptions(c, a->checker, a->ignoreObstacles);
    c->add_option("--start", a->start, "start T1,P1,T2,P2 in rad (default: Example 1's)");
    auto* goal = c->add_option("--goal", a->goal, "goal T1,P1,T2,P2 in rad (default: Example 1's)");
    auto* xyz = c->add_option("--goal-xyz", a->goalXyz, "goal tool position X,Y,Z in mm (solved by IK)");
    goal->excludes(xyz);
    c->add_option("--planner", a->planner, "irrt, rrtconnect, or an OMPL geometric planner (RRT, PRM, BITstar, ...)");
    c->add_option("--seed", a->seed,
                  "random seed (same seed, same path; not for PRM, PRMstar, KPIECE1, BKPIECE1, LBKPIECE1, STRIDE "
                  "(threads or random sources OMPL does not expose) nor the anytime RRTstar and BITstar: "
                  "their results say reproducible false)")
        ->capture_default_str();
    c->add_option("--time-limit", a->timeLimit, "seconds, > 0 (inf: until solved or interrupted)")
        ->capture_default_str();
    c->add_flag("--no-prune", a->noPrune, "skip IRRT-Connect's path pruning");
    c->add_flag("--paper", a->paper,
                "IRRT-Connect exactly as the paper states it (its Table 2 settings) instead of the tuned defaults");
    c->add_flag("--simplify", a->simplify, "also run OMPL's path simplifier");
    auto* range = c->add_option("--range",
                  "rad, > 0: the step of rrtconnect and the other planners with a range (default: the planner's "
                  "own, as in OMPL; irrt's step is its Delta)")
                      ->type_name("FLOAT");
    c->add_option("--param", a->params,
                  "NAME=VALUE: any other parameter of the planner by its OMPL name, e.g. --planner RRT --param "
                  "goal_bias=0.1 (repeatable)")
        ->type_name("NAME=VALUE");
    c->add_option("--out", a->out, "write path.csv, trajectory.csv and summary.json into this directory");
    auto* period = c->add_option("--period", a->period, "trajectory.csv sampling period, s (the prototype's motor command period)")
        ->capture_default_str();
    auto* duration = c->add_option("--duration", "total trajectory duration, s, > 0 (default: the shortest the "
                                   "velocity and acceleration limits allow)")
                         ->type_name("FLOAT");
    auto* blend = c->add_flag("--blend", a->blend,
                "pass waypoints without stopping where the blended curve is certified collision-free "
                "(elsewhere rest-to-rest)");
    c->add_flag("--json", a->json, "one JSON object instead of text");
    addRobotOption(c, a->robot);
    addLimitOptions(c, a->limitOptions);
    c->add_option("--stream", a->stream, "after planning, stream the trajectory to this serial device (or udp:HOST:PORT)");
    c->add_option("--baud", a->streamArgs.baud, "--stream: serial baud rate")->capture_default_str();
    c->add_flag("--check-start", a->streamArgs.checkStart, "--stream: first check the cables are at the start");
    c->add_option("--ack-timeout", a->streamArgs.ackTimeout,
                  "--stream: stop when a frame is unacknowledged for this many periods (0: never)")
        ->capture_default_str();
    c->add_flag("--no-view", a->noView, "with --out: do not write view.html (the interactive 3-D view)");
    c->callback([a, duration, range, period, blend, &exitCode] {
      if (duration->count() > 0) a->duration = duration->as<double>();
      if (range->count() > 0) a->range = range->as<double>();
      if (!(a->period > 0.0) || !std::isfinite(a->period))
        throw InputError("--period must be > 0 and finite (got " + formatNumber(a->period, 6) + ")");
      if (a->duration && (!(*a->duration > 0.0) || !std::isfinite(*a->duration)))
        throw InputError("--duration must be > 0 and finite (got " + formatNumber(*a->duration, 6) + ")");
      // The trajectory options shape only the trajectory of --out or --stream: without either
      // they would be ignored.
      if (a->out.empty() && a->stream.empty())
        for (const CLI::Option* o : {duration, period, blend})
          if (o->count() > 0)
            throw InputError(o->get_name() + " shapes the trajectory: it needs --out DIR or --stream DEVICE");
      PlanProblem p;
      const RobotDescription robotFile = robotFromArg(a->robot);
      const Robot robot = robotFile.robot;
      p.robot = robot;
      a->limits = limitsWithOptions(robotFile.limits, a->limitOptions, robot.dof());
      p.scene = sceneFromArg(a->scene);
      p.start = parseList(a->start, robot.dof(), "--start");
      if (!a->goalXyz.empty())
        p.goalPosition = Eigen::Vector3d(parseList(a->goalXyz, 3, "--goal-xyz"));
      else
        p.goal = parseList(a->goal.empty() ? kExample1Goal : a->goal, robot.dof(), "--goal");
      PlanOptions o;
      o.planner = a->planner;
      o.checkerName = a->checker;
      o.ignoreObstacles = a->ignoreObstacles;
      o.seed = a->seed;
      o.timeLimit = a->timeLimit;
      if (a->paper) o.irrt = IRRTOptions::paper();
      o.irrt.prune = !a->noPrune;
      o.simplify = a->simplify;
      o.range = a->range;
      for (const std::string& kv : a->params) {
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos || eq == 0)
          throw InputError("--param '" + kv + "': expected NAME=VALUE", "invalid_input");
        o.plannerParams[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
      const PlanResult r = plan(p, o);
      // Malformed input and a start or goal beyond the joint limits are bad input (exit 2, one
      // line on stderr; with --json the status object on stdout), as for fk and check.
      if (r.status == PlanStatus::InvalidInput || r.status == PlanStatus::OutOfBounds)
        throw InputError(r.message, toString(r.status));
      // Section 4.5: quintic time scaling, then the cable-length commands every period. Built
      // before anything is printed or written, so a bad --duration leaves no partial output.
      std::optional<Trajectory> trajectory;
      if ((!a->out.empty() || !a->stream.empty()) && r.solved()) trajectory = planTrajectory(r, *a);
      nlohmann::json j = resultJson(r, *a);
      // --out: every file is written (and checked) into a temporary directory first; the
      // directory replaces the target's files only after stdout was written too.
      std::optional<OutputDir> out;
      bool wroteView = false;
      if (!a->out.empty()) {
        out.emplace(a->out, std::vector<std::string>{"path.csv", "trajectory.csv", "summary.json", "view.html"});
        writePathCsv(out->file("path.csv"), r.path, robot.numSegments());
        nlohmann::json summary = j;
        if (trajectory) {
          trajectory->writeCsv(out->file("trajectory.csv"), a->period);
          summary["trajectory_duration_s"] = trajectory->duration();
          summary["trajectory_minimum_duration_s"] = trajectory->minimumDuration();
          summary["trajectory_period_s"] = a->period;
          summary["trajectory_pieces"] = trajectory->pieces().size();
          summary["trajectory_blended_pieces"] = trajectory->numBlendedPieces();
          summary["trajectory_blend_fallbacks"] = trajectory->numBlendFallbacks();
        }
        writeTextFile(out->file("summary.json"), summary.dump(2) + "\n");
        if (!a->noView && trajectory) {
          wroteView = writePlanView(out->file("view.html"), a->out + "/view.html", *p.scene, r, trajectory);
          if (!wroteView) out->drop("view.html");
        }
      }
      if (a->json)
        std::cout << j.dump() << "\n";
      else
        printSummary(r, p, *a);
      if (out && !a->json) {
        std::cout << "  wrote " << a->out << "/path.csv, " << (trajectory ? a->out + "/trajectory.csv, " : "")
                  << a->out << "/summary.json\n";
        if (trajectory)
          std::cout << "  trajectory " << std::setprecision(4) << trajectory->duration() << " s, "
                    << trajectory->pieces().size() << " quintic piece(s)"
                    << (a->blend ? ", " + std::to_string(trajectory->numBlendedPieces()) + " blended, " +
                                       std::to_string(trajectory->numBlendFallbacks()) + " fell back to rest-to-rest"
                                 : std::string())
                    << ", sampled every " << a->period << " s\n" << std::defaultfloat;
        if (wroteView) std::cout << "  wrote " << a->out << "/view.html (open it in a browser)\n";
      }
      checkStdout();
      if (out) out->commit();
      exitCode = r.solved() ? kSuccess : kNoSolution;
      if (!a->stream.empty() && trajectory) {
        a->streamArgs.device = a->stream;
        a->streamArgs.progress = !a->json;
        a->streamArgs.json = a->json;
        if (!a->out.empty()) a->streamArgs.log = a->out + "/stream_log.csv";
        exitCode = streamToDevice(cableCommands(*trajectory, a->period), robot, a->limits, a->period, a->streamArgs);
      }
    });
  }
  {
    auto qa = std::make_shared<std::string>(), qb = std::make_shared<std::string>();
    auto scene = std::make_shared<std::string>(), checkerName = std::make_shared<std::string>();
    auto floor = std::make_shared<double>(0.1);
    auto json = std::make_shared<bool>(false), ignore = std::make_shared<bool>(false);
    auto robotFile = std::make_shared<std::string>();
    CLI::App* c = app.add_subcommand("check-motion", "Certified check of the straight C-space motion QA -> QB");
    c->add_option("qa", *qa, "T1,P1,T2,P2 in rad")->required();
    c->add_option("qb", *qb, "T1,P1,T2,P2 in rad")->required();
    c->add_option("--scene", *scene, "scene file (JSON); default: the default GIS scene");
    addCheckerOptions(c, *checkerName, *ignore);
    c->add_option("--floor", *floor, "clearance below this (mm) counts as collision");
    c->add_flag("--json", *json, "one JSON object instead of text");
    addRobotOption(c, *robotFile);
    c->callback([=, &exitCode] {
      const Scene s = sceneFromArg(*scene);
      const CheckerPtr checker = checkerFromArgs(s, *checkerName, *ignore, robotFromArg(*robotFile).robot);
      const Robot& robot = checker->robot();
      const Eigen::VectorXd a = parseList(*qa, robot.dof(), "qa"), b = parseList(*qb, robot.dof(), "qb");
      for (const auto* q : {&a, &b}) {
        try {
          robot.checkConfig(*q);
        } catch (const std::invalid_argument& e) {
          throw InputError(std::string(q == &a ? "qa: " : "qb: ") + e.what());
        }
      }
      try {
        validateClearanceFloor(*floor);
      } catch (const std::invalid_argument& e) {
        throw InputError(std::string("--floor: ") + e.what());
      }
      const MotionCheck m = certifiedMotionCheck(*checker, a, b, *floor);
      if (*json)
        std::cout << nlohmann::json{{"valid", m.valid},
                                    {"last_valid_fraction", m.lastValidFraction},
                                    {"evaluations", m.evaluations},
                                    {"checker", checker->name()},
                                    {"obstacles_ignored", ignoresObstacles(*checker, s)}}
                         .dump()
                  << "\n";
      else
        std::cout << (m.valid ? "valid" : "in collision") << ": certified free up to fraction "
                  << m.lastValidFraction << " (" << m.evaluations << " clearance evaluations, "
                  << checker->name() << " checker)\n";
      exitCode = m.valid ? kSuccess : kNoSolution;
    });
  }
}

}  // namespace ccplan::cli
