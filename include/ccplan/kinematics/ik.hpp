#pragma once
/** \file kinematics/ik.hpp
 *  \brief IK2: tool position (and optionally tool-axis direction) -> q, numerically
 *  (docs/method.md, "IK2"). Four joints cannot reach an arbitrary 6-D pose, so two target kinds:
 *  - position only (3 equations, 2N unknowns): the solutions form a family; each seed is
 *    driven onto it by damped least squares and then, in the null space, to the least-bending
 *    point (min sum theta_i^2) of its branch, so distinct solutions are distinct branches;
 *  - position + tool axis (5 equations): isolated solutions, least squares when inconsistent. */

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ccplan/kinematics/robot.hpp"

namespace ccplan {

/** \brief What the tool should reach. */
struct IkTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< mm, base frame
  std::optional<Eigen::Vector3d> axis;                 ///< tool z axis direction (normalised inside)
};

/** \brief Solver settings (plain struct, defaults suit the prototype). */
struct IkOptions {
  int maxIterations = 400;           ///< per seed
  double tolerance = 1e-4;           ///< mm: a seed's result is a solution when residual <= this
  double axisWeight = 100.0;         ///< mm per rad: weight of the axis error in the residual
  double damping = 0.5;              ///< mm: DLS damping lambda
  double maxStep = 0.3;              ///< rad: largest joint change per iteration
  double nullSpaceGain = 0.2;        ///< step of the least-bending descent (position targets)
  double distinctTolerance = 1e-3;   ///< rad: solutions closer than this are the same
  int randomSeeds = 0;               ///< random seeds added to the structured grid
  unsigned rngSeed = 1;              ///< for the random seeds (deterministic)
};

/** \brief One solution. */
struct IkSolution {
  Eigen::VectorXd q;            ///< phi wrapped to [0, 2 pi)
  double positionErrorMm = 0.0; ///< || p(q) - target ||
  double axisErrorRad = 0.0;    ///< angle between the tool axis and the target axis (0 without axis)
  double residual = 0.0;        ///< sqrt(pos^2 + (axisWeight * axis)^2), mm
};

/** \brief Every distinct solution found, best first. found == false means no seed reached the
 *  tolerance; bestResidual and best then tell how close it came (an unreachable target). */
struct IkResult {
  bool found = false;
  std::vector<IkSolution> solutions;
  IkSolution best;
  double bestResidual = 0.0;
  std::string message;
};

/** \brief Solves IK2 from a deterministic set of seeds (a grid symmetric under the mirror
 *  phi -> -phi, so mirrored targets give mirrored solutions). Throws std::invalid_argument only
 *  for malformed input (non-finite target, zero axis); never for an unreachable target. */
IkResult solveIk(const Robot& robot, const IkTarget& target, const IkOptions& options = {});

}  // namespace ccplan
