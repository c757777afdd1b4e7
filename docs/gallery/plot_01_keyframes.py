"""
A curve through keyframes and its rates
=======================================

Six keyframe orientations at uneven times, one of them a 170° turn from the one before, joined by
the C² cubic B-spline that passes through every keyframe: :meth:`quatcurve.BSpline.interpolate`.
The curve gives its exact angular velocity Ω (rad/s) and angular acceleration Ω̇ (rad/s²) at any
time; here we plot their magnitudes, check them against finite differences of the orientations,
and compare with the piecewise slerp through the same keyframes, whose rate jumps at every key.
"""

# %%
# The keyframes
# -------------
# Rotations are ``scipy.spatial.transform.Rotation`` objects (or ``(n, 4)`` scalar-last
# quaternion arrays). We build each keyframe from the one before by a body-frame turn; the third
# turn is 170° about the body z axis, and the time steps range from 0.3 s to 1.4 s.

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve.plot import draw_sphere, sphere_points

times = np.array([0.0, 0.5, 0.8, 2.0, 2.6, 4.0])  # seconds
# rotation vectors (deg) of the five turns
turns = np.radians([[30, 10, 0], [0, 25, 15], [0, 0, 170], [-40, 20, 0], [10, -30, 20]])
keys = [R.identity()]
for turn in turns:
    keys.append(keys[-1] * R.from_rotvec(turn))  # on the right: a body-frame turn
keys = R.concatenate(keys)
steps = (keys[:-1].inv() * keys[1:]).magnitude()
print("angle between neighbours (deg):", np.degrees(steps).round(1))

# %%
# The interpolating spline
# ------------------------
# ``BSpline.interpolate`` solves for the control rotations of a cubic B-spline (knots at the
# keyframe times) that passes through every keyframe. The default ends are ``"natural"``: zero
# angular acceleration at both ends. ``return_info=True`` also returns the Newton iterations and
# the largest keyframe error (rad). Neighbouring keyframes are joined the short way round: a turn
# of 190° would be taken as 170° the other way (``keep_signs=True`` keeps the quaternion signs as
# given instead).

curve, (iterations, error) = qc.BSpline.interpolate(times, keys, return_info=True)
print(curve, f"- {iterations} Newton iterations, keyframe error {error:.1e} rad")

# The curve is a callable: c(t) a Rotation, c(t, 1) the body angular velocity Ω (rad/s),
# c(t, 2) the body angular acceleration Ω̇ (rad/s²).
print("misses at the keys (rad):", (curve(times) * keys.inv()).magnitude().max())
print("Ω̇ at the two ends (rad/s²):", np.abs(curve([0.0, 4.0], 2)).max())

# %%
# The rates are exact, not differenced: a central difference of the orientations,
# ``Log(q(t − h)⁻¹ q(t + h)) / 2h``, agrees with Ω to O(h²).

t = np.linspace(*curve.domain, 801)
kin = curve.kinematics(t, order=2)  # q, omega and alpha in one pass
h = 1e-4
inner = t[1:-1]
fd = (curve(inner - h).inv() * curve(inner + h)).as_rotvec() / (2 * h)
print(f"max |Ω − finite difference| = {np.abs(fd - kin.omega[1:-1]).max():.1e} rad/s")

# %%
# Piecewise slerp through the same keys turns at a constant rate between keys, so its Ω jumps at
# every keyframe (an impulsive torque); the spline's Ω and Ω̇ are continuous.

slerp = qc.PiecewiseSlerp(times, keys)
axis = np.array([1.0, 0.0, 1.0]) / np.sqrt(2)  # the body axis whose path we draw

fig = plt.figure(figsize=(10, 4.8))
ax = fig.add_subplot(1, 2, 1, projection="3d")
draw_sphere(ax)
for c, name, style in ((curve, "cubic B-spline", "C0-"),
                       (slerp, "piecewise slerp", "C1--")):
    p = sphere_points(c.as_quat(t), axis)  # the image R(q(t))·a of the body axis a
    ax.plot(*p.T, style, label=name)
k = sphere_points(keys.as_quat(), axis)
ax.scatter(*k.T, color="k", s=20, depthshade=False, label="keyframes")
ax.set_title("body axis (1, 0, 1)/√2 on the unit sphere")
ax.legend(loc="upper left", fontsize=8)

ax1 = fig.add_subplot(2, 2, 2)
ax1.plot(t, np.linalg.norm(kin.omega, axis=1), "C0", label="B-spline")
ax1.plot(t, np.linalg.norm(slerp(t, 1), axis=1), "C1--", label="piecewise slerp")
ax1.set_ylabel("|Ω| (rad/s)")
ax1.legend(fontsize=8)
ax2 = fig.add_subplot(2, 2, 4, sharex=ax1)
ax2.plot(t, np.linalg.norm(kin.alpha, axis=1), "C0")
ax2.set_ylabel(r"$|\dot\Omega|$ (rad/s²)")
ax2.set_xlabel("t (s)")
for a in (ax1, ax2):
    for tk in times:
        a.axvline(tk, color="0.8", lw=0.8, zorder=0)
    a.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %%
# The rates peak around the 170° turn, which the spline takes in 1.2 s. Note Ω̇ = 0 at both
# ends (the natural end condition) and that nothing jumps at the keyframes (grey lines).
