"""
A minimum-torque slew against Hermite and Shoemake
==================================================

A spacecraft turns from one attitude to another in a given time, leaving and arriving at given
body rates. Any curve that meets those ends will do kinematically; the torque the actuators must
supply, ``τ = I Ω̇ + Ω × I Ω`` for the body's inertia tensor ``I``, is what differs.
:meth:`quatcurve.BSpline.minimum_energy` with ``energy="torque"`` finds the B-spline of least
``∫|τ|² dt`` through the attitudes with the clamped end rates (the paper's open problem). We compare
it with the two classical curves built on the same ends: the cumulative Hermite segment
(:class:`quatcurve.Hermite`, paper §5.2) and Shoemake's slerp Bézier spline
(:class:`quatcurve.baselines.ShoemakeSpline`, its end controls set from the rates), and measure all
three with :mod:`quatcurve.dynamics`.
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import baselines, dynamics

inertia = np.array([[12.0, 0.5, 0.0],
                    [0.5, 8.0, 0.3],
                    [0.0, 0.3, 3.0]])  # kg·m², body frame: anisotropic, not diagonal
times = np.array([0.0, 20.0])  # s
attitudes = R.from_rotvec([[0.0, 0.0, 0.0], [0.6, -1.2, 1.9]])  # a 130° slew
start_rate = np.array([0.02, 0.0, 0.05])  # rad/s, body frame
end_rate = np.array([0.0, -0.03, 0.0])
print(f"slew angle: {np.degrees((attitudes[0].inv() * attitudes[1]).magnitude()):.0f}°")

# %%
# The three curves
# ----------------
# ``start``/``end`` as ``("clamped", ω)`` fix the body angular velocity at the ends.
# ``knots_per_interval`` sets the size of the B-spline space searched; ``return_info=True`` gives
# the solver's report.

ends = {"start": ("clamped", start_rate), "end": ("clamped", end_rate)}
min_torque, report = qc.BSpline.minimum_energy(
    times, attitudes, energy="torque", inertia=inertia, **ends, knots_per_interval=8,
    return_info=True)
print(report)
curves = {
    "minimum torque": min_torque,
    "Hermite": qc.Hermite(attitudes[0], attitudes[1], start_rate, end_rate,
                          times=times),
    "Shoemake": baselines.ShoemakeSpline(times, attitudes, start_rate=start_rate,
                                         end_rate=end_rate),
}

# %%
# All three meet the same ends:

for name, c in curves.items():
    rate_miss = np.abs(c(times, 1) - [start_rate, end_rate]).max()
    attitude_miss = (c(times) * attitudes.inv()).magnitude().max()
    print(f"{name:15s} end-rate miss {rate_miss:.1e} rad/s, "
          f"attitude miss {attitude_miss:.1e} rad")

# %%
# Torque along the slew
# ---------------------
# :func:`quatcurve.dynamics.torque` evaluates ``τ(t)`` (N·m, body frame) for any of the curves.

t = np.linspace(*times, 801)
fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
for i, (name, c) in enumerate(curves.items()):
    tau = dynamics.torque(c, t, inertia)  # (len(t), 3), N·m, body frame
    a1.plot(t, np.linalg.norm(tau, axis=1), color=f"C{i}", label=name)
    a2.plot(t, np.linalg.norm(c(t, 1), axis=1), color=f"C{i}")
a1.set_ylabel("|τ| (N·m)")
a2.set_ylabel("|Ω| (rad/s)")
a2.set_xlabel("t (s)")
a1.legend()
for a in (a1, a2):
    a.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %%
# The energies and peaks
# ----------------------
# ``torque_energy`` integrates ``|τ|²`` by adaptive Gauss–Legendre quadrature (independently of the
# solver's own sum, which ``report.energy`` holds); ``peak_torque`` returns ``(max|τ|, t)``.

for name, c in curves.items():
    peak, at = dynamics.peak_torque(c, inertia)
    print(f"{name:15s} ∫|τ|² dt = {dynamics.torque_energy(c, inertia):.4f} (N·m)²·s, "
          f"peak |τ| = {peak:.4f} N·m at t = {at:.1f} s")

# %%
# The minimum-torque curve lowers the energy and the peak torque. Its space is a B-spline with
# ``knots_per_interval`` spans between the two attitudes; more spans can only lower the energy
# further, and it settles quickly:

for k in (2, 4, 8, 16):
    _, r = qc.BSpline.minimum_energy(times, attitudes, energy="torque", inertia=inertia,
                                     **ends, knots_per_interval=k, return_info=True)
    print(f"knots_per_interval = {k:2d}: ∫|τ|² dt = {r.energy:.6f} (N·m)²·s")
