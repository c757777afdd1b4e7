"""
End conditions: natural, clamped, periodic
==========================================

A cubic spline through keyframes has two degrees of freedom left over, one at each end (three
components each, for rotations); :meth:`quatcurve.BSpline.interpolate` fixes them with ``start``
and ``end``:

* ``"natural"`` (the default): zero angular acceleration at the end, ``Ω̇ = 0``; the angular
  velocity Ω there is whatever comes out;
* a body angular velocity ``ω`` (rad/s), or ``("clamped", ω)``: ``Ω = ω`` at the end, e.g. zero for
  a motion that starts or stops at rest; Ω̇ is whatever comes out;
* ``"periodic"`` (both ends, first and last keyframe the same rotation): Ω and Ω̇ at the end equal
  those at the start, so the curve repeats without a seam.

We build all three through one closed loop of keyframes and evaluate each over two laps with
``extrapolate="wrap"`` (the curve repeated with its period), which shows what happens at the seam.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc

times = np.array([0.0, 1.0, 2.2, 3.0, 4.5, 6.0])  # s; the loop takes 6 s
keys = R.from_rotvec([[0, 0, 0], [0.8, 0.2, 0], [0.9, 1.0, 0.4], [0.1, 1.3, 1.0],
                      [-0.5, 0.4, 0.8], [0, 0, 0]])  # the last is the first again

rest = [0.0, 0.0, 0.0]
wrap = {"extrapolate": "wrap"}
curves = {
    "natural": qc.BSpline.interpolate(times, keys, **wrap),
    "clamped at rest": qc.BSpline.interpolate(times, keys, start=rest, end=rest,
                                              **wrap),
    "periodic": qc.BSpline.interpolate(times, keys, start="periodic", end="periodic",
                                       **wrap),
}

# %%
# What each end condition fixes
# -----------------------------
# The body rates at the two ends, ``t = 0`` and ``t = 6 s``:

ends = np.array([0.0, 6.0])
for name, c in curves.items():
    w, a = c(ends, 1).round(3) + 0.0, c(ends, 2).round(3) + 0.0  # (+ 0.0: no "-0.")
    print(f"{name}:\n  Ω(0) = {w[0]}, Ω(6) = {w[1]} rad/s")
    print(f"  Ω̇(0) = {a[0]}, Ω̇(6) = {a[1]} rad/s²")

# %%
# Clamped ends take any rate, not only zero (here the plain vector form of ``start``/``end``):

spin = qc.BSpline.interpolate(times, keys, start=[0.5, 0.0, 0.0],
                              end=("clamped", [0.0, 0.0, 1.0]))
print("Ω at the ends:", spin(ends, 1).round(12) + 0.0)

# %%
# Across the seam
# ---------------
# Two laps, the seam at ``t = 6 s``. The natural spline's Ω jumps there (it ends at a different
# rate than it starts); the spline clamped at rest has Ω = 0 on both sides, but its Ω̇ jumps
# (the torque steps); the periodic spline is C² across the seam like everywhere else.

t = np.linspace(0.0, 12.0, 1201)
fig, axes = plt.subplots(2, 3, sharex=True, sharey="row", figsize=(11, 5))
for col, (name, c) in enumerate(curves.items()):
    k = c.kinematics(t, order=2)
    for j, axis in enumerate("xyz"):
        axes[0, col].plot(t, k.omega[:, j], f"C{j}", label=rf"$\Omega_{axis}$")
        axes[1, col].plot(t, k.alpha[:, j], f"C{j}", label=rf"$\dot\Omega_{axis}$")
    axes[0, col].set_title(name)
    for a in axes[:, col]:
        a.axvline(6.0, color="k", lw=0.8, ls=":")
        a.grid(alpha=0.3)
    axes[1, col].set_xlabel("t (s), two laps")
axes[0, 0].set_ylabel("Ω (rad/s, body)")
axes[1, 0].set_ylabel(r"$\dot\Omega$ (rad/s², body)")
axes[0, 0].legend(fontsize=8)
axes[1, 0].legend(fontsize=8)
fig.tight_layout()
plt.show()

# %%
# The jumps at the seam, one-sided limits ``t = 6 ∓ ε``:

eps = 1e-6
for name, c in curves.items():
    dw = np.linalg.norm(c(6.0 + eps, 1) - c(6.0 - eps, 1))
    da = np.linalg.norm(c(6.0 + eps, 2) - c(6.0 - eps, 2))
    print(f"{name:16s} |ΔΩ| = {dw:.1e} rad/s, |ΔΩ̇| = {da:.1e} rad/s²")
