#pragma once
/** \file kinematics/robot_file.hpp
 *  \brief Robot description files: the geometry of the robot (segments, cable holes, theta
 *  limits, body radius) and the motor/cable limits of its trajectories, in one JSON document.
 *
 *  Schema (every key optional unless marked; lengths in mm, angles in degrees (keys ending
 *  in _deg), joint rates in rad/s):
 *      {
 *        "name": "prototype",
 *        "body_radius": 10,
 *        "cables_per_segment": 3,            // 3 or 4; sets default hole angles
 *        "segments": [                       // required, >= 1
 *          {"bending_length": 173,           // required, > 0
 *           "rigid_length": 18,              // >= 0, default 0
 *           "cable_radius": 7.25,            // > 0, default 7.25
 *           "hole_angles_deg": [0, 120, 240], // default: see below
 *           "theta_min_deg": 0, "theta_max_deg": 120},
 *          ...],
 *        "limits": {"theta_velocity": 0.5, "theta_acceleration": 1.0,   // rad/s, rad/s^2
 *                   "phi_velocity": 1.0, "phi_acceleration": 2.0,
 *                   "cable_velocity": 10, "cable_acceleration": 20,     // mm/s, mm/s^2
 *                   "joint_velocity": [...], "joint_acceleration": [...]}  // size 2 N
 *      }
 *  Default hole angles interleave the segments' cables evenly around the body: with n cables
 *  per segment and N segments, cable k of segment i sits at (i + k N) 360 / (n N) degrees,
 *  which is the prototype's 0/120/240 and 60/180/300 for n = 3, N = 2. Unknown keys are
 *  errors (a misspelt limit must not silently fall back to its default). */

#include <stdexcept>
#include <string>

#include "ccplan/kinematics/robot.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan {

/** \brief A malformed robot file: "source: json.path: what is wrong (got value)". */
class RobotFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief What a robot file describes. */
struct RobotDescription {
  std::string name;          ///< "name", or empty
  Robot robot;               ///< the validated geometry
  TrajectoryLimits limits;   ///< the file's limits over the defaults
  RobotDescription() : robot(Robot::prototype()) {}
};

/** \brief Parses robot-file JSON text; source names it in messages. Throws RobotFileError. */
RobotDescription parseRobot(const std::string& text, const std::string& source = "robot");
/** \brief Reads and parses a robot file. Throws RobotFileError (also for an unreadable file). */
RobotDescription loadRobot(const std::string& path);
/** \brief The robot file text of a description (parseRobot(robotToJson(d)) gives d back). */
std::string robotToJson(const RobotDescription& description);

}  // namespace ccplan
