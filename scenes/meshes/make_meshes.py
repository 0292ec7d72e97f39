#!/usr/bin/env python3
"""Writes the meshes of scenes/gis550_insulators.json (standard library only, deterministic):

  post.stl            binary STL: a vertical post insulator, a surface of revolution along +z
                      from z = 0 to 300 mm: a 12 mm core with five 20 mm sheds.
  basin_segment.obj   OBJ: a segment of a basin insulator: an annular sector (inner radius
                      60, outer 240 mm, from 60 to 300 deg) 20 mm thick, centred on z = 0.

Run from anywhere: python3 scenes/meshes/make_meshes.py
"""
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def revolve(profile, sides):
    """Closed surface of revolution of a (r, z) profile from the bottom axis to the top axis."""
    verts, tris = [], []
    rings = []
    for r, z in profile:
        ring = []
        for k in range(sides):
            a = 2 * math.pi * k / sides
            ring.append(len(verts))
            verts.append((r * math.cos(a), r * math.sin(a), z))
        rings.append(ring)
    bottom = len(verts)
    verts.append((0.0, 0.0, profile[0][1]))
    top = len(verts)
    verts.append((0.0, 0.0, profile[-1][1]))
    for k in range(sides):
        n = (k + 1) % sides
        tris.append((bottom, rings[0][n], rings[0][k]))
        tris.append((top, rings[-1][k], rings[-1][n]))
        for i in range(len(rings) - 1):
            a, b = rings[i], rings[i + 1]
            tris.append((a[k], a[n], b[n]))
            tris.append((a[k], b[n], b[k]))
    return verts, tris


def post():
    profile = [(12.0, 0.0)]
    for i in range(5):
        z = 40.0 + 50.0 * i
        profile += [(12.0, z), (20.0, z + 3.0), (20.0, z + 7.0), (12.0, z + 10.0)]
    profile.append((12.0, 300.0))
    return revolve(profile, 24)


def basin_segment():
    r0, r1, a0, a1, h, steps = 60.0, 240.0, math.radians(60), math.radians(300), 10.0, 48
    verts, tris = [], []
    idx = {}
    for i in range(steps + 1):
        a = a0 + (a1 - a0) * i / steps
        for j, r in enumerate((r0, r1)):
            for k, z in enumerate((-h, h)):
                idx[i, j, k] = len(verts)
                verts.append((r * math.cos(a), r * math.sin(a), z))

    def quad(p, q, r, s):
        tris.append((p, q, r))
        tris.append((p, r, s))

    for i in range(steps):
        quad(idx[i, 0, 1], idx[i, 1, 1], idx[i + 1, 1, 1], idx[i + 1, 0, 1])  # top
        quad(idx[i, 0, 0], idx[i + 1, 0, 0], idx[i + 1, 1, 0], idx[i, 1, 0])  # bottom
        quad(idx[i, 1, 0], idx[i + 1, 1, 0], idx[i + 1, 1, 1], idx[i, 1, 1])  # outer arc
        quad(idx[i, 0, 0], idx[i, 0, 1], idx[i + 1, 0, 1], idx[i + 1, 0, 0])  # inner arc
    quad(idx[0, 0, 0], idx[0, 1, 0], idx[0, 1, 1], idx[0, 0, 1])  # end caps
    quad(idx[steps, 0, 0], idx[steps, 0, 1], idx[steps, 1, 1], idx[steps, 1, 0])
    return verts, tris


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
    length = math.sqrt(sum(x * x for x in n)) or 1.0
    return tuple(x / length for x in n)


def write_stl_binary(path, verts, tris, name):
    with open(path, "wb") as f:
        f.write(name.encode().ljust(80, b"\0")[:80])
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            a, b, c = (verts[i] for i in t)
            f.write(struct.pack("<12fH", *normal(a, b, c), *a, *b, *c, 0))


def write_obj(path, verts, tris, comment):
    with open(path, "w") as f:
        f.write("# %s\n" % comment)
        for v in verts:
            f.write("v %.4f %.4f %.4f\n" % v)
        for t in tris:
            f.write("f %d %d %d\n" % tuple(i + 1 for i in t))


if __name__ == "__main__":
    write_stl_binary(os.path.join(HERE, "post.stl"), *post(), "ccplan post insulator, mm")
    write_obj(os.path.join(HERE, "basin_segment.obj"), *basin_segment(),
              "ccplan basin insulator segment, mm (scenes/meshes/make_meshes.py)")
