"""``robot=`` as a path, a dict or a Robot: the module-level functions of the compiled core take a
Robot; these wrappers turn a robot file's path (str or os.PathLike) or its parsed JSON (dict) into
one first (ccplan.load_robot / ccplan.parse_robot)."""

import functools
import os


def as_robot(robot, core):
    """The Robot that ``robot`` names: None and Robot pass through, a path is loaded, a dict parsed."""
    if robot is None or isinstance(robot, core.Robot):
        return robot
    if isinstance(robot, core.RobotDescription):
        return robot.robot
    if isinstance(robot, dict):
        return core.parse_robot(robot).robot
    if isinstance(robot, (str, os.PathLike)):
        return core.load_robot(os.fspath(robot)).robot
    raise TypeError(f"robot must be None, a Robot, a robot file path or a dict (got {type(robot).__name__})")


def _wrap(function, core):
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        if "robot" in kwargs:
            kwargs["robot"] = as_robot(kwargs["robot"], core)
        return function(*args, **kwargs)

    return wrapper


def wrap_robot_functions(namespace, core):
    """Replaces every function of namespace whose signature has a ``robot`` parameter."""
    for name in dir(core):
        value = getattr(core, name)
        if name.startswith("_") or isinstance(value, type) or not callable(value):
            continue
        if "robot:" in (getattr(value, "__doc__", "") or "").split("\n", 1)[0]:
            namespace[name] = _wrap(value, core)
