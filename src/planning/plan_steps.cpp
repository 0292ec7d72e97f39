#include "planning/plan_steps.hpp"

#include <cmath>
#include <stdexcept>

#include "ccplan/kinematics/ik.hpp"
#include "ccplan/motion/certified_motion.hpp"
#include "io/format.hpp"

namespace ccplan::detail {

namespace {

/** "sphere 17 (arc 170.0 mm) is 3.2 mm inside the danger zone of the conductor". */
std::string describeContact(const Contact& c) {
  if (c.sphere < 0) return "no contact";
  std::string s = "sphere " + std::to_string(c.sphere) + " (arc " + formatFixed(c.arcLength, 1) + " mm) ";
  if (c.clearance < 0.0)
    s += "is " + formatFixed(-c.clearance, 2) + " mm inside the danger zone of the " + c.obstacle;
  else
    s += "is closest to the " + c.obstacle;
  return s + " (clearance " + formatFixed(c.clearance, 2) + " mm)";
}

/** Checks a configuration given by the user: size and finiteness (InvalidInput), limits
 *  (OutOfBounds). Returns false with the status set when it fails. */
bool checkInput(const Robot& robot, const Eigen::VectorXd& q, const std::string& what, PlanResult& r) {
  if (static_cast<std::size_t>(q.size()) != robot.dof()) {
    r.status = PlanStatus::InvalidInput;
    r.message = what + " has " + std::to_string(q.size()) + " values, expected " + std::to_string(robot.dof());
    return false;
  }
  if (!q.allFinite()) {
    r.status = PlanStatus::InvalidInput;
    r.message = what + " is not finite";
    return false;
  }
  try {
    robot.checkConfig(q);
  } catch (const std::invalid_argument& e) {
    r.status = PlanStatus::OutOfBounds;
    r.message = what + ": " + e.what();
    return false;
  }
  return true;
}

/** The input boundary of phi: every angle wrapped once (accurately at any magnitude), so the
 *  path, FK and the checkers all see the same configuration. In place: a reused planner's
 *  endpoints keep their storage. */
void wrapPhi(Eigen::VectorXd& q) {
  for (Eigen::Index i = 1; i < q.size(); i += 2) q[i] = wrapAngle(q[i]);
}

/** "start" below the motion floor: free by the checker's test but no motion can leave it. */
std::string belowFloor(const std::string& what, double clearance, double floor) {
  return what + " has clearance " + formatFixed(clearance, 3) + " mm, below the certified motion check's floor of " +
         formatFixed(floor, 3) + " mm: no certified motion can leave it";
}

/** A start or goal configuration: valid, and free by the motion check's floor. */
bool checkEndpoint(const Checker& checker, double floor, const Eigen::VectorXd& q, const std::string& what,
                   PlanStatus status, PlanResult& r) {
  if (!checker.isValid(q)) {
    r.status = status;
    r.message = what + " is in collision: " + describeContact(checker.closest(q));
    return false;
  }
  if (!isFree(checker, q, floor)) {
    r.status = status;
    r.message = belowFloor(what, checker.clearance(q), floor);
    return false;
  }
  return true;
}

}  // namespace

std::string timeLimitError(double timeLimit) {
  if (!(timeLimit > 0.0))  // also NaN; infinity is allowed: until solved or interrupted
    return "time limit must be > 0 s (or infinity), got " + formatFixed(timeLimit, 6);
  return "";
}

std::string optionsError(const PlanOptions& options, const std::string& plannerName) {
  if (std::string limit = timeLimitError(options.timeLimit); !limit.empty()) return limit;
  try {
    validateClearanceFloor(options.clearanceFloor);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  if (options.range && (!(*options.range > 0.0) || !std::isfinite(*options.range)))
    return "range must be > 0 (or unset: the planner's default), got " + formatFixed(*options.range, 6);
  if (options.range && plannerName == "irrt")
    return "range is not IRRT-Connect's step: set irrt.delta instead (range is for the other planners)";
  return "";
}

bool resolveEndpoints(const Checker& checker, double floor, const Eigen::VectorXd& start, const Eigen::VectorXd* goal,
                      const Eigen::Vector3d* goalPosition, Endpoints& out, PlanResult& r) {
  const Robot& robot = checker.robot();
  if (!checkInput(robot, start, "start", r)) return false;
  out.start = start;
  wrapPhi(out.start);
  if (!checkEndpoint(checker, floor, out.start, "start", PlanStatus::InvalidStart, r)) return false;

  if (goal && goalPosition) {
    r.status = PlanStatus::InvalidInput;
    r.message = "give the goal as a configuration or as a tool position, not both";
    return false;
  }
  if (goal) {
    if (!checkInput(robot, *goal, "goal", r)) return false;
    out.goals.resize(1);
    out.goals.front() = *goal;
    wrapPhi(out.goals.front());
    return checkEndpoint(checker, floor, out.goals.front(), "goal", PlanStatus::InvalidGoal, r);
  }
  out.goals.clear();
  if (!goalPosition) {
    r.status = PlanStatus::InvalidInput;
    r.message = "no goal given";
    return false;
  }
  // Every free IK2 branch of the tool position is a goal.
  if (!goalPosition->allFinite()) {
    r.status = PlanStatus::InvalidInput;
    r.message = "goal position is not finite";
    return false;
  }
  IkTarget target;
  target.position = *goalPosition;
  const IkResult ik = solveIk(robot, target);
  if (!ik.found) {
    r.status = PlanStatus::UnreachableTarget;
    r.message = "goal position is unreachable: " + ik.message;
    return false;
  }
  std::string why;
  for (const IkSolution& s : ik.solutions) {
    if (isFree(checker, s.q, floor))
      out.goals.push_back(s.q);
    else if (why.empty())
      why = checker.isValid(s.q) ? belowFloor("it", checker.clearance(s.q), floor)
                                 : describeContact(checker.closest(s.q));
  }
  if (out.goals.empty()) {
    r.status = PlanStatus::InvalidGoal;
    r.message = "every IK branch of the goal position (" + std::to_string(ik.solutions.size()) +
                ") is in collision; the best: " + why;
    return false;
  }
  return true;
}

}  // namespace ccplan::detail
