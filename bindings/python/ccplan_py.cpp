/** \file ccplan_py.cpp
 *  \brief The Python module ccplan._ccplan: thin pybind11 bindings of the C++ library, one
 *  source per part of it (ccplan_py.hpp lists them).
 *
 *  Naming: C++ is camelCase (OMPL style), Python is snake_case (PEP 8); every docstring
 *  names the C++ function it wraps. numpy arrays go in and out through pybind11/eigen.h.
 *  Errors: std::invalid_argument -> ValueError, SceneError -> ccplan.SceneError (a
 *  ValueError), other std::runtime_error -> RuntimeError, with the C++ message. */

#include <pybind11/pybind11.h>

#include "ccplan/kinematics/robot.hpp"
#include "ccplan/version.hpp"
#include "ccplan_py.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_ccplan, m) {
  m.doc() =
      "ccplan: C-space motion planning for cable-driven continuum manipulators in GIS chambers\n"
      "(Lang et al., Sensors 2025, 25, 3081). Compiled core; import it as `ccplan`.";
  m.attr("__version__") = CCPLAN_VERSION;
  m.attr("PI") = ccplan::kPi;

  // Types before the functions and methods whose signatures name them (ccplan_py.hpp).
  bindKinematics(m);
  bindCollision(m);
  bindTrajectory(m);
  bindPlan(m);
  bindSdf(m);
  bindBatch(m);
  bindStream(m);
  bindViz(m);
  bindPlanner(m);
}
