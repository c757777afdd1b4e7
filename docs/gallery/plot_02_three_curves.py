"""
Bézier vs Hermite vs B-spline on the same rotations
===================================================

The paper's three curves, all in the cumulative form ``q(t) = q_0 Π exp(ω_i B̃_i(t))``, built on
the same six rotations over the same five seconds:

* :class:`quatcurve.Bezier` takes them as the control rotations of one Bézier curve of degree 5
  (eq. 10): it starts at the first and ends at the last, and every control pulls on the whole
  curve;
* :class:`quatcurve.BSpline` takes them as the control rotations of a uniform cubic B-spline
  (§5.3, phantom ends so that it starts and ends on them): C², and each control moves only four
  knot spans of the curve;
* :class:`quatcurve.HermiteSpline` takes them as keyframes, one per second, and joins each pair by
  a cubic Hermite segment, :class:`quatcurve.Hermite` (§5.2), with estimated angular velocities at
  the keys: it passes through every rotation, but is only C¹.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import dynamics
from quatcurve.plot import draw_sphere, sphere_points

rotations = R.from_rotvec([[0.0, 0.0, 0.0], [0.0, 0.9, 0.3], [0.6, 1.2, 0.9],
                           [1.3, 0.6, 1.5], [1.2, -0.4, 1.9], [0.5, -0.9, 2.4]])
key_times = np.arange(6.0)  # 0, 1, ..., 5 s

curves = {
    "Bézier (degree 5)": qc.Bezier(rotations, times=(0.0, 5.0)),
    "B-spline (cubic)": qc.BSpline(rotations, dt=1.0),  # control i at t = i
    "Hermite spline": qc.HermiteSpline(key_times, rotations),
}
for name, c in curves.items():
    miss = np.degrees((c(key_times) * rotations.inv()).magnitude())
    print(f"{name:18s} domain {c.domain}, distance from the rotations at their times: "
          f"{miss.round(1)} deg")

# %%
# A Hermite spline is a chain of Hermite segments
# -----------------------------------------------
# Each piece of the Hermite spline is the cumulative Hermite curve between two keys with the
# spline's angular velocities there as end rates (body frame, rad/s):

hs = curves["Hermite spline"]
w = hs(key_times, 1)  # the estimated angular velocities at the keys
piece = qc.Hermite(rotations[2], rotations[3], w[2], w[3], times=(2.0, 3.0))
t_piece = np.linspace(2.0, 3.0, 50)
diff = (piece(t_piece) * hs(t_piece).inv()).magnitude()
print("segment [2, 3] vs the spline:", diff.max(), "rad")

# %%
# On the sphere
# -------------
# Each curve drawn as the path of the body x axis, ``R(q(t))·x``; the dots are the six rotations.

t = np.linspace(0.0, 5.0, 601)
fig = plt.figure(figsize=(6, 6))
ax = fig.add_subplot(projection="3d")
draw_sphere(ax)
for i, (name, c) in enumerate(curves.items()):
    ax.plot(*sphere_points(c.as_quat(t)).T, color=f"C{i}", lw=2, label=name)
ax.scatter(*sphere_points(rotations.as_quat()).T, color="k", s=25, depthshade=False,
           label="the six rotations")
ax.view_init(elev=15, azim=75)  # looking at the curves from outside the sphere
ax.legend(loc="upper left", fontsize=8)
plt.show()

# %%
# Rates
# -----
# The Bézier curve is a single polynomial piece: smooth everywhere. The B-spline's Ω̇ is
# continuous with kinks at the knots (C²). The Hermite spline's Ω is continuous but its Ω̇ jumps
# at the keys (C¹): :func:`quatcurve.dynamics.joint_jumps` measures both jumps at every joint.

fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for i, (name, c) in enumerate(curves.items()):
    k = c.kinematics(t, order=2)
    a1.plot(t, np.linalg.norm(k.omega, axis=1), color=f"C{i}", label=name)
    a2.plot(t, np.linalg.norm(k.alpha, axis=1), color=f"C{i}")
a1.set_ylabel("|Ω| (rad/s)")
a2.set_ylabel(r"$|\dot\Omega|$ (rad/s²)")
a2.set_xlabel("t (s)")
a1.legend(fontsize=8)
for a in (a1, a2):
    a.grid(alpha=0.3)
fig.tight_layout()
plt.show()

for name, c in curves.items():
    jumps = dynamics.joint_jumps(c)  # rows: t, |ΔΩ|, |ΔΩ̇|, max|Ω|, max|Ω̇|
    dw, da = jumps[:, 1:3].max(axis=0) if len(jumps) else (0.0, 0.0)
    print(f"{name:18s} ∫|Ω̇|² dt = {dynamics.acceleration_energy(c):.3f} rad²/s³, "
          f"largest jump at a joint: |ΔΩ| = {dw:.1e} rad/s, |ΔΩ̇| = {da:.2f} rad/s²")
