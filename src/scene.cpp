#include "ccplan/scene.hpp"

#include <cmath>

namespace ccplan {

void validateCavity(const Cavity& c, const std::string& prefix) {
  auto fail = [&](const std::string& field, const std::string& what) {
    throw SceneError(prefix + "." + field + ": " + what);
  };
  if (!c.center.allFinite()) fail("center", "not finite");
  if (!std::isfinite(c.shellRadius) || !(c.shellRadius > 0.0)) fail("shell_radius", "must be > 0 and finite");
  if (!std::isfinite(c.conductorRadius) || !(c.conductorRadius > 0.0))
    fail("conductor_radius", "must be > 0 and finite");
  if (!std::isfinite(c.dangerThreshold) || c.dangerThreshold < 0.0)
    fail("danger_threshold", "must be >= 0 and finite");
  if (c.conductorRadius + 2.0 * c.dangerThreshold >= c.shellRadius)
    fail("conductor_radius", "conductor (plus twice the danger threshold) is not inside the shell");
}

}  // namespace ccplan
