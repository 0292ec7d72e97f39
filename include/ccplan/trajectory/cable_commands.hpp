#pragma once
/** \file trajectory/cable_commands.hpp
 *  \brief The cable-length command table the motor controller receives: what
 *  Trajectory::toCsv() writes (trajectory.csv), read back, and the checks a command stream must
 *  pass before it goes to the motors. */

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/kinematics/robot.hpp"
#include "ccplan/trajectory/trajectory.hpp"

namespace ccplan {

/** \brief Rows of (time, one length change per cable). */
struct CableCommands {
  std::vector<std::string> cableNames;  ///< "dl1_1", ... in the order of the robot's cables
  Eigen::VectorXd times;                ///< s, strictly increasing, from 0
  Eigen::MatrixXd setpoints;            ///< mm, rows x cables
  std::size_t rows() const { return static_cast<std::size_t>(times.size()); }
  std::size_t cables() const { return static_cast<std::size_t>(setpoints.cols()); }
};

/** \brief A malformed trajectory file: the message names the line and column. */
class CableCommandsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/** \brief Parses the CSV of Trajectory::toCsv(): a header with a "t" column and dlJ_K columns
 *  (the joint columns are ignored), then one row per command. With a robot, the cable
 *  columns must be exactly the robot's (Trajectory::columnNames()). Cells that do not parse as
 *  numbers are errors; "nan" parses (the validation reports it, naming the row). Throws
 *  CableCommandsError "source:line: what". */
CableCommands parseCableCommands(const std::string& text, const std::string& source = "trajectory",
                                 const Robot* robot = nullptr);
/** \brief Reads a trajectory.csv file (see parseCableCommands). */
CableCommands loadCableCommands(const std::string& path, const Robot* robot = nullptr);
/** \brief The commands of a trajectory sampled every period (the rows of Trajectory::sample). */
CableCommands cableCommands(const Trajectory& trajectory, double period);

/** \brief Largest |dl| cable k can reach within the theta limits, mm: a cable ending at segment
 *  j changes by -sum_{i<=j} r_i theta_i cos(psi - phi_i), at most sum_{i<=j} r_i thetaMax_i. */
Eigen::VectorXd cableRanges(const Robot& robot);

/** \brief The first problem found in a command table, if any. */
struct CommandIssue {
  enum class Kind { NotFinite, OutOfRange, Jump, BadTime };
  Kind kind = Kind::NotFinite;
  std::size_t row = 0;    ///< 1-based data row (the header is row 0)
  std::size_t cable = 0;  ///< 0-based cable index
  std::string message;    ///< names the row, the cable and the values
};

/** \brief Tolerance on the one-period jump test, mm: the wire's resolution plus the rounding of
 *  the CSV's 10 significant digits. */
constexpr double kJumpToleranceMm = 2e-3;

/** \brief Checks every row as the streamer will: finite, within cableRanges(), and a change from
 *  the previous row no larger than limits.cableVelocity times the time between the rows (plus
 *  kJumpToleranceMm), times strictly increasing. The first problem or nothing. */
std::optional<CommandIssue> validateCableCommands(const CableCommands& commands, const Robot& robot,
                                                  const TrajectoryLimits& limits);

}  // namespace ccplan
