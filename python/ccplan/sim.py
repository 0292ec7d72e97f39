"""Co-simulation: drive a MuJoCo physics model of the tendon-driven arm with ccplan's cable
commands and measure how far the simulated body departs from the piecewise-constant-curvature
(PCC) shape the planner assumed (the paper's Section 5.3 co-simulation, Figs. 10-12).

Optional: ``pip install .[sim]`` (MuJoCo from PyPI). ``import ccplan.sim``.

    >>> import ccplan, ccplan.sim
    >>> r = ccplan.plan([1.57, 2.36, 1.10, 3.93], [1.57, 3.93, 1.10, 2.36])
    >>> res = ccplan.sim.run(r.trajectory(), gravity=0.0)
    >>> float(res.tip_error.max()) < 5.0
    True

The model (SimParams holds every number, with the reason for its default):
- each bending segment is a chain of ``disks`` = N rigid units; the joints sit at arc lengths
  (k + 1/2) l / N (so the chain's vertices lie on the PCC arc when every joint bends by
  theta / N), and each joint is a universal joint: two hinges about the unit's x and y axes
  (in alternating order, so that their second-order twist cancels pair by pair), no twist,
  no axial play, with equal bending stiffness and damping on both hinges. Equal joint
  stiffness is what makes the chain PCC: cables that end at a segment's tip apply the same
  moment at each of its joints, so every joint bends by the same angle; gravity and the
  segments' coupling through the cables are what break it;
- each rigid segment is a rigid body fixed to the last unit of its bending segment;
- one spatial tendon per cable through a site on every unit at the hole angle and cable
  radius, from the base to the tip of the cable's segment. A unit's holes lie in its joint's
  plane, so between two units a cable is g - d sin(alpha) long (g the unit length, d the
  hole's offset towards the bend, alpha the joint angle): the PCC cable length g - d alpha
  to third order, so IK1's commands fit the chain without slack;
- one position servo per tendon on its length, pull-only (a cable cannot push) with a small
  pretension, whose target is the straight length plus the commanded change, so a
  trajectory's dl columns drive the model directly;
- the scene (cavity shell as a ring of boxes, conductor, 3-D obstacles incl. meshes) as
  geometry for viewing; it does not touch the robot unless ``SimParams.contacts`` is set.

MuJoCo works in SI units inside (m, kg, s); every array this module returns is in ccplan's
units (mm, rad, s) and ccplan's base frame.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Optional, Sequence

import numpy as np

try:
    import mujoco
except ImportError as e:  # pragma: no cover - exercised only without the extra
    raise ImportError("ccplan.sim needs MuJoCo: pip install 'ccplan[sim]' (or pip install mujoco)") from e

from . import _ccplan as cc

MM = 1e-3  # m per mm

__all__ = ["SimParams", "SimModel", "SimResult", "StaticResult", "build_mjcf", "run", "settle",
           "fit_configuration", "body_clearance", "sphere_centres", "margin_sweep", "MarginSweep"]


@dataclasses.dataclass
class SimParams:
    """Physical and numerical parameters of the model (SI units unless the name says mm).

    The paper gives none of these; the defaults are stated assumptions for a light arm of
    universal-joint units on a steel-wire internal spring, driven by steel cables:

    disks: units per bending segment. 12 makes a unit about 14 mm long in segment 1 (of the
        order of the 20 mm body diameter, as in the prototype's photographs). The
        discretisation error of the tendon routing and of the settled shape falls as 1/N^2;
        at 12 it is well below the cables' stretch (docs/sim.md has the numbers).
    bending_stiffness: EI of the body, N m^2 (the internal spring; universal joints carry no
        moment); every hinge gets EI / (l / N), the stiffness of a beam piece one unit long.
        0.003 N m^2: a close-coiled steel spring of 1 mm wire on 8 mm coils is 5e-4 to 5e-3.
        Holding segment 1 at its 120 deg limit then takes about 5 N of cable tension over the
        pretension, within a micro DC motor's reach; a stiffer body needs proportionally more (and stretches the
        cables more).
    damping_time: each hinge's damping is its stiffness times this, s. 0.05 s damps the
        arm's slowest free mode (about 30 rad/s: curvature moving along segment 1 at fixed
        cable lengths) near critically, so it settles in a few tenths of a second without
        ringing (the real arm is damped by friction in its joints and cable holes).
    linear_density: kg per m of body, 0.1: a 20/10 mm printed tube about 40 % solid; the
        prototype's 304 mm arm then weighs 30 g.
    pretension: N each servo pulls at its target length, so the cables stay taut (their
        symmetric layout cancels its bending moment). 2 N.
    servo_stiffness: N/m, position gain of each cable servo: the stiffness of the drive
        (motor position loop, spool, 0.5 mm steel rope over about 0.3 m: EA / L ~ 5e4 N/m).
    servo_damping: N s/m of each servo; 0: the hinges' damping suffices.
    max_tension: N, the servos' pull limit (they cannot push).
    gravity: m/s^2 magnitude; 0 switches gravity off.
    gravity_direction: unit vector in ccplan's base frame. Default (-1, 0, 0): towards the
        conductor, the worst case for the arm in the default chamber (the chamber axis, the
        base z axis, is horizontal in a GIS busduct; the arm entering from a port above the
        conductor hangs towards it).
    timestep: s. 1 ms (implicitfast integrator): converged, a quarter of it changes
        Example 1's simulated tip by a small fraction of a millimetre (docs/sim.md).
    control_period: s between servo target updates while following a trajectory (targets are
        interpolated linearly between the cable table's samples).
    settle_time: s the arm rests before the first sample (at the start configuration) and in
        settle().
    contacts: when True the robot collides physically with the scene geometry; by default
        the scene is only drawn and measured (clearance), as the planner measures it.
    shell_boxes: boxes in the drawn shell ring.
    """

    disks: int = 12
    bending_stiffness: float = 0.003
    damping_time: float = 0.05
    linear_density: float = 0.1
    pretension: float = 2.0
    servo_stiffness: float = 5e4
    servo_damping: float = 0.0
    max_tension: float = 200.0
    gravity: float = 9.81
    gravity_direction: Sequence[float] = (-1.0, 0.0, 0.0)
    timestep: float = 1e-3
    control_period: float = 2e-3
    settle_time: float = 0.5
    contacts: bool = False
    shell_boxes: int = 64

    def validate(self):
        def positive(name, allow_zero=False):
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v)
                    and (v >= 0 if allow_zero else v > 0)):
                raise ValueError(f"SimParams.{name} must be {'>= 0' if allow_zero else '> 0'} and finite, got {v!r}")
        if not isinstance(self.disks, (int, np.integer)) or self.disks < 2:
            raise ValueError(f"SimParams.disks must be an integer >= 2, got {self.disks!r}")
        for n in ("bending_stiffness", "damping_time", "linear_density", "servo_stiffness",
                  "max_tension", "timestep", "control_period"):
            positive(n)
        for n in ("pretension", "servo_damping", "gravity", "settle_time"):
            positive(n, allow_zero=True)
        d = np.asarray(self.gravity_direction, float)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise ValueError(f"SimParams.gravity_direction must be a non-zero 3-vector, got {self.gravity_direction!r}")
        if self.control_period < self.timestep:
            raise ValueError("SimParams.control_period must be >= timestep")
        if not isinstance(self.shell_boxes, (int, np.integer)) or self.shell_boxes < 8:
            raise ValueError(f"SimParams.shell_boxes must be an integer >= 8, got {self.shell_boxes!r}")


def _fmt(v):
    return " ".join(f"{float(x):.10g}" for x in np.atleast_1d(v))


def _quat_from_matrix(R):
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(R, float).ravel())
    return q


def _joint_arcs(seg, n):
    """Arc lengths (mm, from the segment's base) of its n joints: (k + 1/2) l / n."""
    return (np.arange(n) + 0.5) * seg.bending_length / n


def build_mjcf(robot=None, scene=None, params: Optional[SimParams] = None):
    """The MJCF text of the model of robot (None = prototype) in scene (None = default scene; a
    Scene, dict or path as ccplan.to_scene accepts; pass ccplan.Scene() for none) and a dict of
    the mesh files it references (MuJoCo asset name -> file path)."""
    robot = robot or cc.Robot.prototype()
    scene = cc.to_scene(scene) if not isinstance(scene, cc.Scene) else scene
    p = params or SimParams()
    p.validate()
    n = int(p.disks)
    rb = robot.body_radius * MM
    gdir = np.asarray(p.gravity_direction, float)
    gvec = p.gravity * gdir / np.linalg.norm(gdir)
    robot_contype = 2 if p.contacts else 0
    scene_conaff = 2 if p.contacts else 0

    out = []
    w = out.append
    w('<mujoco model="ccplan_arm">')
    w('  <compiler angle="radian" autolimits="true"/>')
    w(f'  <option timestep="{p.timestep:.10g}" gravity="{_fmt(gvec)}" integrator="implicitfast"/>')
    w('  <visual><global offwidth="800" offheight="600"/>'
      '<headlight ambient=".35 .35 .35" diffuse=".6 .6 .6"/></visual>')
    w('  <default><geom contype="0" conaffinity="0"/></default>')
    meshes = {}
    mesh_xml = []
    for i, o in enumerate(scene.obstacles):
        if o.type == "mesh":
            name = f"mesh{i}"
            meshes[name] = o.mesh_file
            s = o.scale * MM
            mesh_xml.append(f'    <mesh name="{name}" file="{o.mesh_file}" scale="{_fmt([s, s, s])}" inertia="shell"/>')
    w('  <asset>')
    w('    <material name="metal" rgba=".62 .64 .68 .25"/>')
    w('    <material name="conductor" rgba=".45 .45 .5 1"/>')
    w('    <material name="obstacle" rgba=".8 .6 .3 .8"/>')
    w('    <material name="body" rgba=".15 .45 .85 1"/>')
    w('    <material name="rigid" rgba=".9 .5 .1 1"/>')
    out.extend(mesh_xml)
    w('  </asset>')
    w('  <worldbody>')
    w('    <light pos="0 0 1.2" dir="0 0 -1" directional="true" diffuse=".8 .8 .8"/>')
    # The scene, in the base frame (world = ccplan's base frame O0).
    cav = scene.cavity
    zlo, zhi = -0.05, robot.total_length * MM + 0.1
    if cav is not None:
        ox, oy = cav.center * MM
        zc, hz = 0.5 * (zlo + zhi), 0.5 * (zhi - zlo)
        R, rc, m = cav.shell_radius * MM, cav.conductor_radius * MM, int(p.shell_boxes)
        w(f'    <geom name="conductor" type="cylinder" size="{rc:.10g} {hz:.10g}" pos="{_fmt([ox, oy, zc])}" '
          f'material="conductor" conaffinity="{scene_conaff}"/>')
        t = 0.01
        half_w = R * math.tan(math.pi / m) + 1e-4
        for k in range(m):
            a = 2 * math.pi * k / m
            c = (R + t) * np.array([math.cos(a), math.sin(a)])
            w(f'    <geom name="shell{k}" type="box" size="{t:.10g} {half_w:.10g} {hz:.10g}" '
              f'pos="{_fmt([ox + c[0], oy + c[1], zc])}" euler="0 0 {a:.10g}" material="metal" '
              f'conaffinity="{scene_conaff}"/>')
    for i, o in enumerate(scene.obstacles):
        T = np.asarray(o.pose, float)
        pos, quat = T[:3, 3] * MM, _quat_from_matrix(T[:3, :3])
        attrs = (f'name="obstacle{i}" pos="{_fmt(pos)}" quat="{_fmt(quat)}" material="obstacle" '
                 f'conaffinity="{scene_conaff}"')
        if o.type == "box":
            w(f'    <geom type="box" size="{_fmt(np.asarray(o.size) * 0.5 * MM)}" {attrs}/>')
        elif o.type == "sphere":
            w(f'    <geom type="sphere" size="{o.radius * MM:.10g}" {attrs}/>')
        elif o.type in ("cylinder", "capsule"):
            w(f'    <geom type="{o.type}" size="{o.radius * MM:.10g} {0.5 * o.length * MM:.10g}" {attrs}/>')
        elif o.type == "mesh":
            w(f'    <geom type="mesh" mesh="mesh{i}" {attrs}/>')
        else:  # pragma: no cover - Scene validates the types
            raise ValueError(f"obstacles[{i}]: unknown type {o.type!r}")
    # The arm. Site s{j}_{c}_p{i}_{k}: cable c of segment j in hole plane k of segment i
    # (k = 0 its base, 1..n its joints, n + 1 its end).
    segs = robot.segments
    w('    <site name="base" pos="0 0 0" size="0.002"/>')
    # Holes of every cable, and the segment where each cable ends.
    holes = [(i, c, psi, s.cable_radius) for i, s in enumerate(segs) for c, psi in enumerate(s.hole_angles)]

    def plate_sites(indent, seg_index, k, z):
        lines = []
        for (j, c, psi, r) in holes:
            if j >= seg_index:  # cable ends at segment j >= this one, so it passes this plate
                lines.append(f'{indent}<site name="s{j}_{c}_p{seg_index}_{k}" '
                             f'pos="{_fmt([r * MM * math.cos(psi), r * MM * math.sin(psi), z])}" size="0.0008"/>')
        return lines

    out.extend(plate_sites("    ", 0, 0, 0.0))
    indent = "    "
    depth = 0
    for i, s in enumerate(segs):
        g = s.bending_length / n * MM
        k_b = p.bending_stiffness / g
        c_b = k_b * p.damping_time
        mass = p.linear_density * g
        for k in range(n):
            # Unit k's origin is joint k; its parent's origin is joint k-1, or for k = 0 the
            # base (segment 1) or the previous segment's last joint (half a unit before its
            # end plate, then the rigid segment).
            if k > 0:
                dz = g
            elif i == 0:
                dz = 0.5 * g
            else:
                dz = 0.5 * segs[i - 1].bending_length / n * MM + segs[i - 1].rigid_length * MM + 0.5 * g
            w(f'{indent}<body name="u{i}_{k}" pos="0 0 {dz:.10g}">')
            indent += "  "
            depth += 1
            # Alternating the hinge order (x then y, y then x) cancels, pair by pair, the
            # twist a universal joint adds when it bends out of both hinge planes.
            order = (("x", "1 0 0"), ("y", "0 1 0"))
            for ax, v in (order if k % 2 == 0 else order[::-1]):
                w(f'{indent}<joint name="b{ax}{i}_{k}" type="hinge" axis="{v}" stiffness="{k_b:.10g}" '
                  f'damping="{c_b:.10g}"/>')
            last = k == n - 1
            span = 0.5 * g if last else g  # the last unit ends at the segment's end plate
            # Tube piece from this joint to the next (or to the end plate), mass at its middle.
            w(f'{indent}<geom name="tube{i}_{k}" type="cylinder" size="{rb:.10g} {0.5 * span:.10g}" '
              f'pos="0 0 {0.5 * span:.10g}" mass="{mass * span / g:.10g}" material="body" contype="{robot_contype}"/>')
            # The unit's cable holes lie in its joint's plane: between two such planes a cable
            # is g - d sin(alpha) long (d its offset towards the bend), the PCC cable length
            # g - d alpha to third order, so the model needs no slack compensation. (Holes
            # midway between joints would make every cable a chord, short of the PCC length
            # by g alpha^2 / 8 per joint whatever its offset: common-mode slack.)
            out.extend(plate_sites(indent, i, k + 1, 0.0))
            if last:
                L = s.rigid_length * MM
                w(f'{indent}<site name="end{i}" pos="0 0 {0.5 * g:.10g}" size="0.002"/>')
                out.extend(plate_sites(indent, i, n + 1, 0.5 * g))
                if L > 0:
                    w(f'{indent}<geom name="rigid{i}" type="cylinder" size="{rb:.10g} {0.5 * L:.10g}" '
                      f'pos="0 0 {0.5 * g + 0.5 * L:.10g}" mass="{p.linear_density * L:.10g}" material="rigid" '
                      f'contype="{robot_contype}"/>')
                w(f'{indent}<site name="rigid_end{i}" pos="0 0 {0.5 * g + L:.10g}" size="0.002"/>')
                # The next segment's base plate is at the rigid segment's end.
                if i + 1 < len(segs):
                    out.extend(plate_sites(indent, i + 1, 0, 0.5 * g + L))
    for _ in range(depth):
        indent = indent[:-2]
        w(f'{indent}</body>')
    w('  </worldbody>')
    # Tendons: cable (j, c) through plates of segments 0..j.
    w('  <tendon>')
    for (j, c, psi, r) in holes:
        w(f'    <spatial name="cable{j}_{c}" width="0.0005" rgba=".9 .1 .1 1">')
        for i in range(j + 1):
            for k in range(n + 2):
                w(f'      <site site="s{j}_{c}_p{i}_{k}"/>')
        w('    </spatial>')
    w('  </tendon>')
    w('  <actuator>')
    for (j, c, psi, r) in holes:
        # force = kp (target - length) - kv d(length)/dt - pretension, within [-max, 0]
        # (negative = pulling): a position servo on the cable that keeps it taut.
        w(f'    <general name="servo{j}_{c}" tendon="cable{j}_{c}" gaintype="fixed" gainprm="{p.servo_stiffness:.10g}" '
          f'biastype="affine" biasprm="{-p.pretension:.10g} {-p.servo_stiffness:.10g} {-p.servo_damping:.10g}" '
          f'forcerange="{-p.max_tension:.10g} 0"/>')
    w('  </actuator>')
    w('</mujoco>')
    return "\n".join(out) + "\n", meshes


def _resolve_scene(scene):
    return scene if isinstance(scene, cc.Scene) else cc.to_scene(scene)


def _uj_angles(theta, phi, x_first=True):
    """Hinge angles (a about x, b about y) of a universal joint whose z axis ends where the PCC
    rotation Rz(phi) Ry(theta) Rz(-phi) takes it, (cos phi sin theta, sin phi sin theta,
    cos theta): Rx(a) Ry(b) e_z = (sin b, -sin a cos b, cos a cos b) and Ry(b) Rx(a) e_z =
    (sin b cos a, -sin a, cos a cos b)."""
    x, y, z = math.cos(phi) * math.sin(theta), math.sin(phi) * math.sin(theta), math.cos(theta)
    if x_first:
        return math.atan2(-y, z), math.asin(max(-1.0, min(1.0, x)))
    return math.asin(max(-1.0, min(1.0, -y))), math.atan2(x, z)


def _pcc_rotation(theta, phi):
    c, s = math.cos(phi), math.sin(phi)
    ct, st = math.cos(theta), math.sin(theta)
    Rz = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    Ry = np.array([[ct, 0, st], [0, 1.0, 0], [-st, 0, ct]])
    return Rz @ Ry @ Rz.T


def fit_configuration(end_rotations):
    """q = (theta_i, phi_i) recovered from the simulated orientation of every bending segment's
    end plate (base frame): theta_i, phi_i are the spherical angles of the end plate's z axis
    in the PCC frame of the segment's base, which is built from the fitted q of the segments
    before it (the PCC frames are twist-free, so a twist of the simulated chain does not leak
    into the next segment's phi)."""
    q = []
    base = np.eye(3)
    for R in end_rotations:
        z = base.T @ np.asarray(R)[:, 2]
        theta = math.acos(max(-1.0, min(1.0, z[2])))
        phi = math.atan2(z[1], z[0]) % (2 * math.pi) if theta > 1e-9 else 0.0
        q += [theta, phi]
        base = base @ _pcc_rotation(theta, phi)
    return np.array(q)


def _polyline_at(points, knots, s):
    """Points at arc lengths s along the polyline whose vertices sit at nominal arc lengths
    knots (each piece is straight, so linear interpolation inside a piece is exact)."""
    s = np.clip(np.asarray(s, float), knots[0], knots[-1])
    j = np.clip(np.searchsorted(knots, s, side="right") - 1, 0, len(knots) - 2)
    span = knots[j + 1] - knots[j]
    u = np.where(span > 0, (s - knots[j]) / np.where(span > 0, span, 1.0), 0.0)
    return points[j] + u[:, None] * (points[j + 1] - points[j])


def _segment_distance(P, A, B):
    """(M, T) distances from points P (M,3) to segments A-B (T,3)."""
    d = B - A
    dd = np.maximum(np.einsum("ij,ij->i", d, d), 1e-300)
    t = np.clip(np.einsum("mj,tj->mt", P, d) - np.einsum("tj,tj->t", A, d)[None, :], 0, None) / dd[None, :]
    t = np.clip(t, 0.0, 1.0)
    X = A[None, :, :] + t[:, :, None] * d[None, :, :]
    return np.linalg.norm(P[:, None, :] - X, axis=2)


def _triangle_distance(P, A, B, C):
    """(M,) exact distance from every point to the nearest of the triangles (A, B, C) (T,3)."""
    best = np.full(len(P), np.inf)
    n = np.cross(B - A, C - A)
    nn = np.linalg.norm(n, axis=1)
    ok = nn > 1e-12
    A, B, C, n = A[ok], B[ok], C[ok], n[ok] / nn[ok, None]
    for lo in range(0, len(A), 512):  # bounded memory: M x 512 pairs at a time
        a, b, c, nv = A[lo:lo + 512], B[lo:lo + 512], C[lo:lo + 512], n[lo:lo + 512]
        h = np.einsum("mj,tj->mt", P, nv) - np.einsum("tj,tj->t", a, nv)[None, :]
        X = P[:, None, :] - h[:, :, None] * nv[None, :, :]
        inside = np.ones(h.shape, bool)
        for u, v in ((a, b), (b, c), (c, a)):
            inside &= np.einsum("mtj,tj->mt", np.cross((v - u)[None, :, :], X - u[None, :, :]), nv) >= 0
        d = np.where(inside, np.abs(h), np.inf)
        for u, v in ((a, b), (b, c), (c, a)):
            d = np.minimum(d, _segment_distance(P, u, v))
        best = np.minimum(best, d.min(axis=1))
    return best


class _SceneDistance:
    """Exact signed distances (mm) from points to the scene's surfaces, the geometry ccplan's
    checkers use: the cavity analytically (the annulus test's formula), primitives by their
    closed-form signed distance, meshes by the exact point-to-triangle distance (a mesh is a
    surface, as in ccplan's 3-D checker)."""

    def __init__(self, scene, mesh_triangles):
        self.cavity = scene.cavity
        self.d_thr = scene.cavity.danger_threshold if scene.cavity is not None else 0.0
        self.items = []
        for i, o in enumerate(scene.obstacles):
            T = np.asarray(o.pose, float)
            self.items.append((o.type, T[:3, :3], T[:3, 3], o, mesh_triangles.get(i)))

    def clearance(self, centres, rho):
        """min over spheres and surfaces of (signed distance of the centre) - rho - d_thr."""
        P = np.asarray(centres, float)
        best = np.inf
        c = self.cavity
        if c is not None:
            d = np.hypot(P[:, 0] - c.center[0], P[:, 1] - c.center[1])
            best = min(best, float(np.min(d - (c.conductor_radius + c.danger_threshold + rho))),
                       float(np.min((c.shell_radius - c.danger_threshold - rho) - d)))
        for kind, R, t, o, tri in self.items:
            L = (P - t) @ R  # local coordinates: R^T (p - t)
            if kind == "box":
                qd = np.abs(L) - 0.5 * np.asarray(o.size)
                sd = np.linalg.norm(np.maximum(qd, 0), axis=1) + np.minimum(qd.max(axis=1), 0)
            elif kind == "sphere":
                sd = np.linalg.norm(L, axis=1) - o.radius
            elif kind == "cylinder":
                qd = np.stack([np.hypot(L[:, 0], L[:, 1]) - o.radius, np.abs(L[:, 2]) - 0.5 * o.length], axis=1)
                sd = np.linalg.norm(np.maximum(qd, 0), axis=1) + np.minimum(qd.max(axis=1), 0)
            elif kind == "capsule":
                z = np.clip(L[:, 2], -0.5 * o.length, 0.5 * o.length)
                sd = np.linalg.norm(L - np.stack([0 * z, 0 * z, z], axis=1), axis=1) - o.radius
            else:  # mesh
                sd = _triangle_distance(P, *tri)
            best = min(best, float(np.min(sd)) - rho - self.d_thr)
        return best


class SimModel:
    """A compiled MuJoCo model of robot in scene, with the index maps run() and settle() use.
    .mjcf is the generated MJCF text, .model / .data MuJoCo's MjModel / MjData."""

    def __init__(self, robot=None, scene=None, params: Optional[SimParams] = None):
        self.robot = robot or cc.Robot.prototype()
        self.scene = _resolve_scene(scene)
        self.params = dataclasses.replace(params) if params is not None else SimParams()
        self.mjcf, self.mesh_files = build_mjcf(self.robot, self.scene, self.params)
        try:
            self.model = mujoco.MjModel.from_xml_string(self.mjcf)
        except Exception as e:  # MuJoCo's message names the element
            raise ValueError(f"ccplan.sim: MuJoCo could not compile the model: {e}") from e
        self.data = mujoco.MjData(self.model)
        m, n, segs = self.model, self.params.disks, self.robot.segments
        jid = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        sid = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, name)
        bid = lambda name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, name)
        self.hinge_qpos = np.array([[[m.jnt_qposadr[jid(f"b{a}{i}_{k}")] for a in "xy"] for k in range(n)]
                                    for i in range(len(segs))])
        self.unit_bodies = np.array([[bid(f"u{i}_{k}") for k in range(n)] for i in range(len(segs))])
        self.end_sites = np.array([sid(f"end{i}") for i in range(len(segs))])
        self.rigid_end_sites = np.array([sid(f"rigid_end{i}") for i in range(len(segs))])
        # Backbone vertices: base, then per segment its n joints, its end plate, its rigid end.
        knots, s0 = [0.0], 0.0
        for s in segs:
            knots += list(s0 + _joint_arcs(s, n)) + [s0 + s.bending_length, s0 + s.bending_length + s.rigid_length]
            s0 += s.bending_length + s.rigid_length
        self.arc_lengths = np.array(knots)
        mujoco.mj_resetData(m, self.data)
        mujoco.mj_forward(m, self.data)
        self.straight_lengths = self.data.ten_length.copy() / MM  # mm, at qpos = 0
        mesh_tris = {}
        for i, o in enumerate(self.scene.obstacles):
            if o.type == "mesh":
                g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, f"obstacle{i}")
                mi = m.geom_dataid[g]
                v = m.mesh_vert[m.mesh_vertadr[mi]:m.mesh_vertadr[mi] + m.mesh_vertnum[mi]]
                f = m.mesh_face[m.mesh_faceadr[mi]:m.mesh_faceadr[mi] + m.mesh_facenum[mi]]
                w = (v @ self.data.geom_xmat[g].reshape(3, 3).T + self.data.geom_xpos[g]) / MM
                mesh_tris[i] = (w[f[:, 0]], w[f[:, 1]], w[f[:, 2]])
        self._distance = _SceneDistance(self.scene, mesh_tris)

    @property
    def num_cables(self):
        return self.robot.num_cables

    def set_pcc(self, q):
        """Puts the chain at rest in the discrete shape of the PCC configuration q (every
        joint of segment i bent by theta_i / N in plane phi_i)."""
        d = self.data
        mujoco.mj_resetData(self.model, d)
        for i in range(self.robot.num_segments):
            for k in range(self.params.disks):
                a, b = _uj_angles(q[2 * i] / self.params.disks, q[2 * i + 1], x_first=k % 2 == 0)
                d.qpos[self.hinge_qpos[i, k, 0]] = a
                d.qpos[self.hinge_qpos[i, k, 1]] = b
        mujoco.mj_forward(self.model, d)

    def command(self, dl):
        """Servo targets: straight tendon lengths plus the cable changes dl (mm)."""
        self.data.ctrl[:] = (self.straight_lengths + np.asarray(dl, float)) * MM

    def step(self, duration):
        k = int(round(duration / self.model.opt.timestep))
        if k > 0:
            mujoco.mj_step(self.model, self.data, nstep=k)
        if not np.all(np.isfinite(self.data.qpos)):
            raise RuntimeError("ccplan.sim: the simulation diverged (NaN state); reduce SimParams.timestep "
                               "or the servo stiffness")

    # --- measurements of the current state (mm, base frame) ---
    def backbone(self):
        d, pts = self.data, [np.zeros(3)]
        for i in range(self.robot.num_segments):
            pts += list(d.xpos[self.unit_bodies[i]])
            pts += [d.site_xpos[self.end_sites[i]], d.site_xpos[self.rigid_end_sites[i]]]
        return np.array(pts) / MM

    def end_rotations(self):
        return [self.data.site_xmat[s].reshape(3, 3).copy() for s in self.end_sites]

    def cable_changes(self):
        """Simulated tendon length minus straight length, mm."""
        return self.data.ten_length / MM - self.straight_lengths

    def cable_tensions(self):
        """N, >= 0 (the servos pull)."""
        return -self.data.actuator_force.copy()

    def clearance_of(self, centres, rho):
        return self._distance.clearance(centres, rho)


def sphere_centres(backbone, arc_lengths, body):
    """The BodyModel's sphere centres placed on a simulated backbone polyline (vertices at
    nominal arc_lengths), at the body's arc lengths, mm."""
    return _polyline_at(np.asarray(backbone, float), np.asarray(arc_lengths, float), np.asarray(body.arc_lengths))


def body_clearance(centres, scene=None, rho=None, robot=None, body=None):
    """Signed clearance (mm) of spheres of radius rho (default: the BodyModel's) at arbitrary
    centres in scene: the same quantity as ccplan's Checker.clearance for a PCC body, but for
    any sphere set (the simulated, non-PCC body)."""
    scene = _resolve_scene(scene)
    if rho is None:
        rho = (body or cc.BodyModel(robot)).sphere_radius
    tris = {}
    if any(o.type == "mesh" for o in scene.obstacles):
        tris = SimModel(robot, scene, SimParams(disks=2))._distance.items
        tris = {i: it[4] for i, it in enumerate(tris) if it[0] == "mesh"}
    return _SceneDistance(scene, tris).clearance(centres, rho)


@dataclasses.dataclass
class StaticResult:
    """The settled shape for one commanded configuration (settle())."""

    q: np.ndarray
    q_fit: np.ndarray
    tip: np.ndarray
    tip_planned: np.ndarray
    tip_error: float
    backbone: np.ndarray
    centres: np.ndarray
    centres_planned: np.ndarray
    body_deviation: float
    cable_targets: np.ndarray
    cable_lengths: np.ndarray
    cable_tensions: np.ndarray


def _params(params, gravity):
    p = dataclasses.replace(params) if params is not None else SimParams()
    if gravity is not None:
        p.gravity = float(gravity)
    p.validate()
    return p


def settle(q, robot=None, scene=None, gravity=None, params=None, model: Optional[SimModel] = None,
           time=None, body=None):
    """Commands the IK1 cable changes of q, lets the model settle from q's discrete PCC shape for
    time s (default SimParams.settle_time) and measures the shape. Pass model= to reuse a
    compiled model (its robot, scene and params are then used)."""
    if model is None:
        model = SimModel(robot, scene, _params(params, gravity))
    robot = model.robot
    q = np.asarray(q, float)
    robot.check_config(q)
    body = body or cc.BodyModel(robot)
    dl = cc.cable_changes(q, robot)
    model.set_pcc(q)
    model.command(dl)
    model.step(model.params.settle_time if time is None else time)
    bb = model.backbone()
    centres = sphere_centres(bb, model.arc_lengths, body)
    planned = body.centres(q)
    tip, tip_planned = bb[-1], cc.tool_pose(q, robot)[:3, 3]
    return StaticResult(q=q, q_fit=fit_configuration(model.end_rotations()), tip=tip, tip_planned=tip_planned,
                        tip_error=float(np.linalg.norm(tip - tip_planned)), backbone=bb, centres=centres,
                        centres_planned=planned,
                        body_deviation=float(np.linalg.norm(centres - planned, axis=1).max()),
                        cable_targets=dl, cable_lengths=model.cable_changes(), cable_tensions=model.cable_tensions())


@dataclasses.dataclass
class SimResult:
    """run()'s result; arrays over the K samples (mm, rad, s, N; ccplan's base frame).

    t (K,) s; q (K, dof) the planned configuration; q_fit (K, dof) the configuration fitted to
    the simulated shape (fit_configuration); backbone (K, P, 3) the simulated backbone vertices
    at nominal arc_lengths (P,); backbone_planned (K, P, 3) the PCC backbone at the same arc
    lengths; tip / tip_planned (K, 3) simulated tool point and FK2 of q; tip_error (K,);
    cable_targets / cable_lengths / cable_tensions (K, num_cables) the commanded changes, the
    simulated tendon length changes and the tendon tensions; clearance / clearance_planned
    (K,) signed clearance of the simulated body (its BodyModel spheres placed on the
    simulated backbone) and of the planned body (ccplan's checker); body_deviation (K,) the
    largest distance between corresponding sphere centres of the two bodies; qpos (K, nq)
    MuJoCo states (for rendering); contacts (K,) the number of robot-scene contacts (0
    unless SimParams.contacts); danger_threshold mm; model the SimModel.
    """

    t: np.ndarray
    q: np.ndarray
    q_fit: np.ndarray
    backbone: np.ndarray
    backbone_planned: np.ndarray
    arc_lengths: np.ndarray
    tip: np.ndarray
    tip_planned: np.ndarray
    tip_error: np.ndarray
    cable_targets: np.ndarray
    cable_lengths: np.ndarray
    cable_tensions: np.ndarray
    clearance: np.ndarray
    clearance_planned: np.ndarray
    body_deviation: np.ndarray
    qpos: np.ndarray
    contacts: np.ndarray
    danger_threshold: float
    checker_name: str
    model: SimModel = dataclasses.field(repr=False)

    def summary(self):
        """The report's numbers as a dict."""
        return {
            "samples": int(len(self.t)),
            "duration_s": float(self.t[-1] - self.t[0]) if len(self.t) else 0.0,
            "gravity_m_s2": float(self.model.params.gravity),
            "disks": int(self.model.params.disks),
            "tip_error_max_mm": float(self.tip_error.max()),
            "tip_error_rms_mm": float(np.sqrt(np.mean(self.tip_error ** 2))),
            "body_deviation_max_mm": float(self.body_deviation.max()),
            "q_fit_error_max_rad": float(_q_error(self.q_fit, self.q).max()),
            "cable_error_max_mm": float(np.abs(self.cable_lengths - self.cable_targets).max()),
            "cable_tension_max_n": float(self.cable_tensions.max()),
            "clearance_min_mm": float(self.clearance.min()),
            "clearance_planned_min_mm": float(self.clearance_planned.min()),
            "samples_in_contact": int(np.count_nonzero(self.contacts)),
            "checker": self.checker_name,
        }


def _q_error(a, b):
    """Per-row largest joint error, rad; phi along the shorter arc and weighted by sin(theta)
    (phi is meaningless at theta = 0: the error there is the tangent's angle)."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    e = np.abs(a - b)
    dphi = np.abs((a[:, 1::2] - b[:, 1::2] + np.pi) % (2 * np.pi) - np.pi)
    e[:, 1::2] = dphi * np.minimum(1.0, np.sin(np.maximum(a[:, 0::2], b[:, 0::2])) + 1e-12)
    return e.max(axis=1)


def _pcc_points(q, arcs, robot):
    return np.array([cc.backbone_point(q, float(min(s, robot.total_length)), robot).position for s in arcs])


def run(trajectory, robot=None, scene=None, gravity=None, params: Optional[SimParams] = None,
        drive="table", period=None, checker=None, model: Optional[SimModel] = None,
        sphere_spacing=10.0, body_margin=0.0):
    """Drives the model with a trajectory's cable commands and measures it at every sample.

    trajectory: a ccplan.Trajectory (PlanResult.trajectory()) or a table as Trajectory.sample()
    returns ((K, 1 + dof + num_cables): t, q, dl). robot: None = the trajectory's robot (the
    prototype for a table). scene: as ccplan.to_scene accepts (None = default). gravity:
    m/s^2 along SimParams.gravity_direction; 0.0 switches it off; None keeps params.gravity.
    drive: 'table' (the cable table sampled at period, default the trajectory's 50 ms motor
    period, targets interpolated linearly between samples like a motor ramping to its next
    command) or 'analytic' (the trajectory evaluated at every control update). checker: for the
    planned clearance (None: the annulus test for a cavity without 3-D obstacles, else 'fcl', with
    sphere_spacing and body_margin); the simulated body uses that checker's BodyModel.
    """
    if isinstance(trajectory, cc.Trajectory):
        robot = robot or trajectory.robot
        table = np.asarray(trajectory.sample(period))
    else:
        table = np.asarray(trajectory, float)
        robot = robot or cc.Robot.prototype()
        if drive == "analytic":
            raise ValueError("drive='analytic' needs a ccplan.Trajectory, not a table")
    if drive not in ("table", "analytic"):
        raise ValueError(f"drive must be 'table' or 'analytic', got {drive!r}")
    dof, nc = robot.dof, robot.num_cables
    if table.ndim != 2 or table.shape[1] != 1 + dof + nc or len(table) < 1:
        raise ValueError(f"trajectory table must be (K, {1 + dof + nc}) for this robot, got {table.shape}")
    if not np.all(np.isfinite(table)) or np.any(np.diff(table[:, 0]) <= 0):
        raise ValueError("trajectory table: times must increase and every entry must be finite")
    scene = _resolve_scene(scene if model is None else model.scene)
    if model is None:
        model = SimModel(robot, scene, _params(params, gravity))
    elif gravity is not None and float(gravity) != model.params.gravity:
        raise ValueError("gravity differs from the given model's; build a new SimModel")
    if checker is None:
        name = "annulus" if scene.cavity is not None and not scene.obstacles else "fcl"
        checker = cc.make_checker(scene, name=name, robot=robot,
                                  sphere_spacing=sphere_spacing, body_margin=body_margin)
    body = checker.body
    rho = body.sphere_radius
    t, qs, dls = table[:, 0], table[:, 1:1 + dof], table[:, 1 + dof:]
    p = model.params

    def targets(time):
        if drive == "analytic":
            return np.asarray(trajectory.state(float(time))["cables"])
        return np.array([np.interp(time, t, dls[:, c]) for c in range(nc)])

    model.set_pcc(qs[0])
    model.command(dls[0])
    model.step(p.settle_time)
    K = len(t)
    out = {k: [] for k in ("backbone", "q_fit", "dl", "tension", "clear", "centres", "qpos", "ncon")}

    def record():
        bb = model.backbone()
        c = sphere_centres(bb, model.arc_lengths, body)
        out["backbone"].append(bb)
        out["centres"].append(c)
        out["q_fit"].append(fit_configuration(model.end_rotations()))
        out["dl"].append(model.cable_changes())
        out["tension"].append(model.cable_tensions())
        out["clear"].append(model.clearance_of(c, rho))
        out["qpos"].append(model.data.qpos.copy())
        out["ncon"].append(int(model.data.ncon))

    record()
    dt_c = p.control_period
    now = t[0]
    for k in range(1, K):
        while now < t[k] - 1e-12:
            h = min(dt_c, t[k] - now)
            model.command(targets(now + h))  # the servo heads for the target at the end of the step
            model.step(h)
            now += h
        record()
    backbone_planned = np.array([_pcc_points(q, model.arc_lengths, robot) for q in qs])
    tip_planned = np.array([cc.tool_pose(q, robot)[:3, 3] for q in qs])
    tip = np.array(out["backbone"])[:, -1]
    planned_centres = np.array([body.centres(q) for q in qs])
    return SimResult(
        t=t.copy(), q=qs.copy(), q_fit=np.array(out["q_fit"]), backbone=np.array(out["backbone"]),
        backbone_planned=backbone_planned, arc_lengths=model.arc_lengths.copy(), tip=tip, tip_planned=tip_planned,
        tip_error=np.linalg.norm(tip - tip_planned, axis=1), cable_targets=dls.copy(),
        cable_lengths=np.array(out["dl"]), cable_tensions=np.array(out["tension"]),
        clearance=np.array(out["clear"]), clearance_planned=np.asarray(checker.clearance_batch(qs)),
        body_deviation=np.linalg.norm(np.array(out["centres"]) - planned_centres, axis=2).max(axis=1),
        qpos=np.array(out["qpos"]), contacts=np.array(out["ncon"]),
        danger_threshold=scene.cavity.danger_threshold if scene.cavity is not None else 0.0,
        checker_name=checker.name, model=model)


@dataclasses.dataclass
class MarginSweep:
    """margin_sweep()'s result: per random configuration the largest sphere-centre deviation of
    the settled body from the PCC body (mm) and the tip error (mm); the worst of them; and
    recommended_margin, the smallest body margin (0.5 mm steps) at least the worst deviation.
    Why that margin covers it: clearance is 1-Lipschitz in the sphere centres, so a body whose
    centres are at most D from the planned ones has at least the planned clearance minus D;
    planning with body_margin >= D (every sphere D larger) keeps the simulated body clear."""

    q: np.ndarray
    body_deviation: np.ndarray
    tip_error: np.ndarray
    worst_deviation: float
    worst_q: np.ndarray
    recommended_margin: float
    gravity: float


def margin_sweep(count=50, seed=0, robot=None, scene=None, gravity=None, params=None, model=None):
    """Settles the model (gravity on by default) at count random configurations (uniform in the
    joint limits, fixed seed) and reports the worst deviation of the simulated body from the
    PCC body and the body margin that covers it."""
    if model is None:
        model = SimModel(robot, scene, _params(params, gravity))
    robot = model.robot
    rng = np.random.default_rng(seed)
    segs = robot.segments
    qs = np.empty((count, robot.dof))
    for i, s in enumerate(segs):
        qs[:, 2 * i] = rng.uniform(s.theta_min, s.theta_max, count)
        qs[:, 2 * i + 1] = rng.uniform(0.0, 2 * np.pi, count)
    body = cc.BodyModel(robot)
    dev, tip = np.empty(count), np.empty(count)
    for k, q in enumerate(qs):
        r = settle(q, model=model, body=body)
        dev[k], tip[k] = r.body_deviation, r.tip_error
    w = int(np.argmax(dev))
    return MarginSweep(q=qs, body_deviation=dev, tip_error=tip, worst_deviation=float(dev[w]), worst_q=qs[w].copy(),
                       recommended_margin=float(math.ceil(dev[w] * 2.0) / 2.0), gravity=model.params.gravity)
