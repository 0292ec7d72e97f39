"""ccplan: C-space motion planning for cable-driven continuum manipulators in GIS chambers.

After Lang et al., "Obstacle-Avoidance Planning in C-Space for Continuum Manipulator Based on
IRRT-Connect", Sensors 2025, 25, 3081. The compiled core is ``ccplan._ccplan`` (pybind11);
everything is re-exported here.

Conventions: lengths in mm, angles in rad; q = (theta1, phi1, theta2, phi2) per segment
(bending angle, bending-plane angle); batches of configurations are (N, dof) numpy arrays,
points are (M, 3). Python names are the C++ names in snake_case (``solveIk`` ->
``solve_ik``, ``Scene::defaultScene`` -> ``Scene.default_scene``; docs/python.md lists what
is more than a rename). Every function that takes ``robot=None`` uses the paper's prototype
robot.

    >>> import ccplan
    >>> r = ccplan.plan([1.57, 2.36, 1.10, 3.93], [1.57, 3.93, 1.10, 2.36], seed=1)
    >>> r.status, r.path.shape[1]
    ('solved', 4)
"""

from . import _ccplan
from ._ccplan import *  # noqa: F401,F403
from ._ccplan import __version__
from ._robot_arg import wrap_robot_functions as _wrap_robot_functions
from .batch import plan_many

_wrap_robot_functions(globals(), _ccplan)  # robot= also takes a robot file path or a dict

__all__ = [name for name in dir(_ccplan) if not name.startswith("_")] + ["__version__", "plan_many"]
