#!/usr/bin/env python3
"""Writes the irregular convex many-state polygons of the diameter-planner tests and benchmarks
(seeded, so the files do not change). Run from anywhere: python3 generate.py

Each polygon is given by its edge normals and support values: normals jittered around uniform
spacing, supports 35 mm times (1 + 0.15 g(psi)) for a random smooth g of the first two
harmonics scaled to [-1, 1], so that the vertex radii about the outline's origin vary by about
+-15 %. Every support line is an edge (the polygon is convex with every vertex on the hull).
The first harmonic moves the centre of mass off the origin, so about the centre of mass the
part is rounder (radii within about 2 %) and its widths lie within 0.75 to 3 mm of each other:
a diameter sensor of +-0.2 to 0.5 mm tells only some of its 24 or 40 stable states apart."""
import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))


def polygon(n, seed, spread=0.15, radius=35.0):
    rng = random.Random(seed)
    psi = sorted(2 * math.pi * (k + rng.uniform(-0.25, 0.25)) / n for k in range(n))
    a1, a2 = rng.uniform(0.6, 1.0), rng.uniform(0.0, 0.5)
    p1, p2 = rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi)
    g = [a1 * math.cos(x + p1) + a2 * math.cos(2 * x + p2) for x in psi]
    m = max(abs(v) for v in g)
    h = [radius * (1 + spread * v / m) for v in g]
    pts = []
    for i in range(n):
        j = (i + 1) % n
        a, b = psi[i], psi[j]
        det = math.sin(b - a)
        pts.append(((h[i] * math.sin(b) - h[j] * math.sin(a)) / det,
                    (h[j] * math.cos(a) - h[i] * math.cos(b)) / det))
    return pts


def write(name, comment, pts):
    s = ", ".join(f"[{x:.9f}, {y:.9f}]" for x, y in pts)
    with open(os.path.join(HERE, f"{name}.toml"), "w") as f:
        f.write(f"# {comment}\nname = \"{name}\"\nunits = \"mm\"\nmass_kg = 0.3\nfriction = 0.4\n"
                f"outline = [{s}]\n")


for name, n, seed in [("irregular-24a", 24, 3), ("irregular-24b", 24, 4),
                      ("irregular-40a", 40, 11), ("irregular-40b", 40, 5)]:
    write(name, f"Irregular convex {n}-gon (generate.py, seed {seed}): vertex radii 35 mm +-15 % "
          "about the outline's origin, every edge stable.", polygon(n, seed))
