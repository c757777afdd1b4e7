"""
Migrating from scipy's RotationSpline
=====================================

``scipy.spatial.transform.RotationSpline`` and :meth:`quatcurve.BSpline.interpolate` do the
same job: a C² curve through timed rotations, evaluated with its angular rate and acceleration.
The calls line up one for one:

================================  ==========================================
scipy                             quatcurve
================================  ==========================================
``s = RotationSpline(t, rots)``   ``c = qc.BSpline.interpolate(t, rots)``
``s(t)`` (a ``Rotation``)         ``c(t)`` (a ``Rotation``)
``s(t, 1)`` (rad/s, body frame)   ``c(t, 1)`` or ``c.angular_velocity(t)``
``s(t, 2)`` (rad/s², body frame)  ``c(t, 2)`` or ``c.angular_acceleration(t)``
(no third derivative)             ``c(t, 3)``, the angular jerk (rad/s³)
``s.times``                       ``c.domain`` (the ends)
================================  ==========================================

Both take and return ``Rotation`` objects and both give the rates in the body frame, so code that
used one runs with the other. Below: what agrees, what does not, and the speed of each.
"""

import time

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R
from scipy.spatial.transform import RotationSpline

import quatcurve as qc

# Sixteen keyframes of a smooth tumble at uneven times (0.2 s to 0.6 s apart).
rng = np.random.default_rng(7)
times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.2, 0.6, 15))])
keys = R.from_rotvec(np.column_stack(
    [np.sin(1.3 * times), 0.6 * np.cos(0.7 * times), 0.8 * np.sin(0.4 * times + 1)]))

s = RotationSpline(times, keys)
c = qc.BSpline.interpolate(times, keys)

# %%
# The same in both
# ----------------
# Both pass through every keyframe and both are C² (continuous Ω and Ω̇).

print("keyframe misses (rad): scipy", (s(times) * keys.inv()).magnitude().max(),
      "quatcurve", (c(times) * keys.inv()).magnitude().max())

# %%
# What differs: the ends, and the curve between the keys
# ------------------------------------------------------
# The ends: scipy sets the end rates to the chord rates of the first and last intervals,
# ``Ω(t_0) = Log(q_0⁻¹ q_1)/(t_1 − t_0)``; ``BSpline.interpolate`` defaults to natural ends,
# ``Ω̇ = 0``. Pass scipy's end rates as ``start``/``end`` to get its end condition:

ends = [0, -1]
chord = (keys[[0, -2]].inv() * keys[[1, -1]]).as_rotvec() / np.diff(times)[ends, None]
print("scipy's end rates are the chord rates:", np.abs(s(times[ends], 1) - chord).max())
c_clamped = qc.BSpline.interpolate(times, keys, start=chord[0], end=chord[1])

# %%
# Between the keys the two are different C² curves, even with the same ends: scipy makes each
# interval's rotation vector (relative to its first key) a cubic in time; ours is the
# cumulative-form B-spline (paper §5.3). Thick lines scipy, thin lines quatcurve:

t = np.linspace(times[0], times[-1], 1500)
s_rot, s_rate, s_acc = s(t), s(t, 1), s(t, 2)
fig, axes = plt.subplots(3, 2, sharex=True, figsize=(10, 7))
versions = {"natural ends": c, "scipy's end rates": c_clamped}
for col, (name, ours) in enumerate(versions.items()):
    k = ours.kinematics(t, order=2)
    for j, axis in enumerate("xyz"):
        axes[0, col].plot(t, s_rate[:, j], f"C{j}", lw=3, alpha=0.35)
        axes[0, col].plot(t, k.omega[:, j], f"C{j}", lw=1, label=rf"$\Omega_{axis}$")
        axes[1, col].plot(t, s_acc[:, j], f"C{j}", lw=3, alpha=0.35)
        axes[1, col].plot(t, k.alpha[:, j], f"C{j}", lw=1)
    angle = np.degrees((s_rot.inv() * ours(t)).magnitude())
    axes[2, col].semilogy(t, angle, "k", lw=0.8)
    axes[2, col].set_ylim(1e-5, 1.0)
    axes[0, col].set_title(f"quatcurve with {name}")
    axes[2, col].set_xlabel("t (s)")
    for a in axes[:, col]:
        a.grid(alpha=0.3)
        for tk in times:
            a.axvline(tk, color="0.85", lw=0.6, zorder=0)
axes[0, 0].set_ylabel("Ω (rad/s)")
axes[1, 0].set_ylabel(r"$\dot\Omega$ (rad/s²)")
axes[2, 0].set_ylabel("angle between (deg)")
axes[0, 0].legend(fontsize=8, ncol=3)
fig.tight_layout()
plt.show()

inner = (t > times[2]) & (t < times[-3])  # away from the ends
print(f"|Ω̇| reaches {np.abs(s_acc).max():.1f} rad/s²; the largest differences:")
for name, ours in versions.items():
    angle = np.degrees((s_rot.inv() * ours(t)).magnitude()).max()
    d_acc = np.abs(s_acc - ours(t, 2))
    print(f"{name:17s} {angle:.3f}° in the orientation, "
          f"{np.abs(s_rate - ours(t, 1)).max():.3f} rad/s in Ω, "
          f"{d_acc.max():.2f} rad/s² in Ω̇ "
          f"({d_acc[inner].max():.2f} away from the ends)")

# %%
# Two more differences: outside its times scipy extrapolates the end pieces, where quatcurve
# raises ``ValueError`` naming the offending time unless the curve was built with
# ``extrapolate="extend"`` (scipy's behaviour), ``"clamp"`` or ``"wrap"``; and quatcurve also gives
# the angular jerk ``c(t, 3)`` and ``frame="world"`` rates.
#
# Speed
# -----
# A bigger job: 1000 keyframes at uneven times (10 per second on average, 5-10° apart). The
# medians of five runs of each step on this machine (the documentation build's; the numbers move
# with its load): building the spline, and evaluating the orientation and both rates at 10000
# times. ``c.kinematics(t, 2)`` gets all three in one pass.

n = 1000
big_times = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 0.15, n - 1))])
big_keys = R.from_rotvec(np.cumsum(rng.normal(0.0, 0.1, (n, 3)), axis=0))
s = RotationSpline(big_times, big_keys)
c = qc.BSpline.interpolate(big_times, big_keys)
tt = np.linspace(big_times[0], big_times[-1], 10000)


def median_time(job, repeats=5):
    runs = []
    for _ in range(repeats):
        start = time.perf_counter()
        job()
        runs.append(time.perf_counter() - start)
    return float(np.median(runs))


build = (median_time(lambda: RotationSpline(big_times, big_keys)),
         median_time(lambda: qc.BSpline.interpolate(big_times, big_keys)))
scipy_eval = median_time(lambda: (s(tt), s(tt, 1), s(tt, 2)))
rows = {
    "build": build,
    "c(t), c(t, 1), c(t, 2)": (scipy_eval,
                               median_time(lambda: (c(tt), c(tt, 1), c(tt, 2)))),
    "c.kinematics(t, 2)": (scipy_eval, median_time(lambda: c.kinematics(tt, 2))),
}
print(f"{'job':24s} {'scipy':>10s} {'quatcurve':>10s} {'ratio':>7s}")
for name, (a, b) in rows.items():
    print(f"{name:24s} {a * 1e3:7.2f} ms {b * 1e3:7.2f} ms {a / b:6.1f}x")
