"""Many problems at once: ``plan_many`` on every core of this machine (C++ ``planMany``), or on
any ``concurrent.futures``-style executor (``ThreadPoolExecutor``, ``ProcessPoolExecutor``, a
``dask.distributed`` ``Client`` or its ``get_executor()``), so that a sweep runs on a cluster
unchanged. Results come back in input order, each the same, seed for seed, as ``ccplan.plan``
of the same problem.

Pickling: the plain settings structs (``PlanProblem``, ``PlanOptions``, ``IRRTOptions``)
pickle here, from their bound read-write attributes (a field bound later is carried without
editing this file); robots, scenes and results pickle in C++ (bindings/python/batch_py.cpp).
"""

import copyreg
import math
import os
import pickle

from . import _ccplan
from ._ccplan import PlanOptions, PlanProblem

__all__ = ["plan_many"]


def _fields(cls):
    return sorted(name for name, v in vars(cls).items() if isinstance(v, property) and v.fset is not None)


def _rebuild(cls, state):
    obj = cls()
    for name, value in state.items():
        setattr(obj, name, value)
    return obj


def _reduce_fields(obj):
    if isinstance(obj, PlanProblem) and obj.checker is not None:
        raise pickle.PicklingError(
            "a PlanProblem with a ready checker does not pickle (a checker is not data): describe it by "
            "scene and PlanOptions.checker_name instead, and the worker builds the same checker")
    return _rebuild, (type(obj), {name: getattr(obj, name) for name in _fields(type(obj))})


for _cls in (PlanProblem, PlanOptions, _ccplan.IRRTOptions, _ccplan.TrajectoryLimits):
    copyreg.pickle(_cls, _reduce_fields)


def _as_pair(problem, options):
    """(PlanProblem, PlanOptions) of one input: a PlanProblem (with the shared or its own
    options) or a dict of ``ccplan.plan``'s keywords."""
    if isinstance(problem, PlanProblem):
        return problem, options if options is not None else PlanOptions()
    if isinstance(problem, dict):
        if options is not None and "options" not in problem:
            problem = dict(problem, options=options)
        return _ccplan._plan_args(**problem)
    raise TypeError("a problem must be a ccplan.PlanProblem or a dict of ccplan.plan's keywords, not "
                    + type(problem).__name__)


def _plan_chunk(problems, options, threads=1):
    """One executor task: C++ planMany over a chunk (module level, so workers can unpickle it)."""
    return _ccplan._plan_many(problems, options, threads)


def _submit(executor, fn, *args):
    # concurrent.futures.Executor and dask.distributed.Client share submit(fn, *args) -> future;
    # a dask Client would deduplicate equal tasks by hashing them: every chunk is its own task.
    if type(executor).__module__.startswith("distributed"):
        return executor.submit(fn, *args, pure=False)
    return executor.submit(fn, *args)


def _attach_checkers(results, problems, options):
    # A pickled result carries no checker; each distinct (robot, scene, checker, body) gets one
    # here, built as plan() builds it, so result.trajectory() works as after ccplan.plan.
    cache = {}
    out = []
    for r, p, o in zip(results, problems, options):
        if r.robot is None or not r.checker:  # rejected before a checker was built
            out.append(r)
            continue
        key = pickle.dumps((p.robot, p.scene, o.checker_name, o.ignore_obstacles, o.sphere_spacing, o.body_margin))
        if key not in cache:
            try:
                cache[key] = _ccplan.problem_checker(p, o)
            except ValueError:  # the problem's conflict is already the result's status
                cache[key] = None
        out.append(r.with_checker(cache[key]) if cache[key] is not None else r)
    return out


def plan_many(problems, options=None, *, threads=0, executor=None, chunk_size=None, attach_checkers=True,
              timeout=None):
    """Plans every problem; returns the PlanResults in input order (C++ ``planMany``).

    problems: an iterable of ``ccplan.PlanProblem`` or of dicts with ``ccplan.plan``'s keywords
    (``dict(start=..., goal=..., scene=..., checker=..., seed=3, planner="irrt", ...)``).
    options: a ``PlanOptions`` shared by every problem, a list of one per problem, or None
    (defaults). A dict's keywords override its options as in ``ccplan.plan``: planner, seed,
    time_limit and prune take their defaults there unless the dict names them. Each result equals ``ccplan.plan`` of its
    problem with the same seed. Bad input in one problem is that problem's status, as in
    ``ccplan.plan``; a wrong argument type raises TypeError.

    executor None: this machine, ``threads`` worker threads (0: one per core), the GIL
    released; Ctrl-C stops the whole batch (the unfinished results say 'interrupted').
    executor given: anything with ``submit(fn, *args)`` returning a future with ``result()``
    (``concurrent.futures`` executors, a ``dask.distributed.Client``): the problems go out in
    chunks of ``chunk_size`` (default: about 4 chunks per core of this machine, at most 64
    problems each), each chunk planned serially in one worker, pickled both ways. Such a
    problem must describe its checker by scene and name (a ready checker does not pickle).
    With ``attach_checkers`` each result gets its checker back (built here once per distinct
    robot, scene and checker), so ``result.trajectory()`` works; off, ``collision_checker`` is
    None. ``timeout`` (s, executor only) bounds the wait for each chunk's result; past it the
    executor's TimeoutError is raised. Ctrl-C cancels the chunks not yet started and raises
    KeyboardInterrupt.
    """
    problems = list(problems)
    if isinstance(options, (list, tuple)):
        if len(options) != len(problems):
            raise ValueError(f"plan_many: {len(options)} option sets for {len(problems)} problems "
                             "(give one per problem, or one shared)")
        pairs = [_as_pair(p, o) for p, o in zip(problems, options)]
    else:
        pairs = [_as_pair(p, options) for p in problems]
    if not pairs:
        return []
    probs = [p for p, _ in pairs]
    opts = [o for _, o in pairs]
    if executor is None:
        return _ccplan._plan_many(probs, opts, threads)

    if chunk_size is None:
        chunk_size = min(64, max(1, math.ceil(len(probs) / (4 * (os.cpu_count() or 1)))))
    if chunk_size < 1:
        raise ValueError(f"plan_many: chunk_size must be >= 1 (got {chunk_size})")
    futures = [_submit(executor, _plan_chunk, probs[i:i + chunk_size], opts[i:i + chunk_size])
               for i in range(0, len(probs), chunk_size)]
    try:
        results = [r for f in futures for r in f.result(timeout=timeout)]
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    return _attach_checkers(results, probs, opts) if attach_checkers else results
