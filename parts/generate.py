#!/usr/bin/env python3
"""Writes the parts of this library whose outlines are computed, not typed: regular polygons
from cos/sin and the irregular many-sided disc. Run from anywhere: python3 parts/generate.py"""
import math
import os
import random

HERE = os.path.dirname(os.path.abspath(__file__))


def write(name, comment, outline, mass_kg, friction, center_of_mass=None):
    pts = ", ".join(f"[{x:.9f}, {y:.9f}]" for x, y in outline)
    lines = [
        f"# {comment}",
        f'name = "{name}"',
        'units = "mm"',
        f"mass_kg = {mass_kg}",
        f"friction = {friction}",
        f"outline = [{pts}]",
    ]
    if center_of_mass is not None:
        lines.append(f"center_of_mass = [{center_of_mass[0]}, {center_of_mass[1]}]")
    with open(os.path.join(HERE, f"{name}.toml"), "w") as f:
        f.write("\n".join(lines) + "\n")


def regular(n, circumradius, phase=0.0):
    return [
        (circumradius * math.cos(phase + 2 * math.pi * k / n), circumradius * math.sin(phase + 2 * math.pi * k / n))
        for k in range(n)
    ]


# M10 hexagon nut blank: 17 mm across flats, circumradius 17/√3.
write("hex-nut-m10", "M10 hexagon nut blank, 17 mm across flats (before drilling and tapping).",
      regular(6, 17.0 / math.sqrt(3.0)), 0.011, 0.3)
write("pentagon-plate", "Regular pentagonal cover plate, 50 mm circumradius.",
      regular(5, 25.0, math.pi / 2), 0.12, 0.35)
write("octagon-spacer", "Octagonal spacer plate, 40 mm across corners.",
      regular(8, 20.0, math.pi / 8), 0.05, 0.3)

# Irregular many-sided disc: a 30-sided rough-cut blank whose every side is stable.
rng = random.Random(7)
n = 30
angles = sorted(2 * math.pi * (k + rng.uniform(-0.3, 0.3)) / n for k in range(n))
outline = [(30.0 * (1 + rng.uniform(-0.02, 0.02)) * math.cos(a), 30.0 * (1 + rng.uniform(-0.02, 0.02)) * math.sin(a))
           for a in angles]
write("rough-disc-30", "Rough flame-cut disc blank, 60 mm across with 30 uneven facets.",
      outline, 0.4, 0.4)

# 40-sided irregular blank: the planner's speed case.
rng = random.Random(40)
n = 40
angles = sorted(2 * math.pi * (k + rng.uniform(-0.3, 0.3)) / n for k in range(n))
outline = [(40.0 * (1 + rng.uniform(-0.01, 0.01)) * math.cos(a), 40.0 * (1 + rng.uniform(-0.01, 0.01)) * math.sin(a))
           for a in angles]
write("rough-disc-40", "Rough-cut 80 mm disc blank with 40 uneven facets.", outline, 0.8, 0.4)


def filleted(corners, radii, per_fillet):
    """The CCW polygon `corners` with every corner i rounded by an arc of radius radii[i]
    tangent to both sides, drawn with `per_fillet` vertices from tangent point to tangent point
    (a convex corner's centre lies inside the part, a reflex corner's outside)."""
    n = len(corners)
    out = []
    for i in range(n):
        (px, py), (vx, vy), (qx, qy) = corners[i - 1], corners[i], corners[(i + 1) % n]
        u1 = ((vx - px), (vy - py))
        u2 = ((qx - vx), (qy - vy))
        l1, l2 = math.hypot(*u1), math.hypot(*u2)
        u1, u2 = (u1[0] / l1, u1[1] / l1), (u2[0] / l2, u2[1] / l2)
        turn = math.atan2(u1[0] * u2[1] - u1[1] * u2[0], u1[0] * u2[0] + u1[1] * u2[1])
        r = radii[i]
        t = r * math.tan(abs(turn) / 2)
        t1 = (vx - u1[0] * t, vy - u1[1] * t)
        side = 1.0 if turn > 0 else -1.0  # left normal of u1 for a convex (left) turn
        centre = (t1[0] - u1[1] * r * side, t1[1] + u1[0] * r * side)
        a0 = math.atan2(t1[1] - centre[1], t1[0] - centre[0])
        for j in range(per_fillet):
            a = a0 + turn * j / (per_fillet - 1)
            out.append((centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)))
    return out


# Filleted parts as CAD exports them: every corner an arc of many short sides. The rectangle
# is mirror symmetric (its CW and CCW forces must agree); the bracket is not.
write("filleted-rect-40x20",
      "A 40 × 20 mm plate with 5 mm corner fillets, drawn with 64 vertices (16 per fillet).",
      filleted([(0.0, 0.0), (40.0, 0.0), (40.0, 20.0), (0.0, 20.0)], [5.0] * 4, 16), 0.2, 0.3)
write("filleted-l-bracket",
      "The 60 × 40 mm L bracket with 10 mm legs, 3 mm outer and 2 mm inner fillets (96 vertices).",
      filleted([(0.0, 0.0), (60.0, 0.0), (60.0, 10.0), (10.0, 10.0), (10.0, 40.0), (0.0, 40.0)],
               [3.0, 3.0, 3.0, 2.0, 3.0, 3.0], 16), 0.2, 0.37)
