"""
Fitting noisy motion capture with a gap, with and without a gyroscope
=====================================================================

Motion-capture orientations come noisy, with the odd burst of outliers (a marker swapped for
another) and with dropouts (the markers hidden). :meth:`quatcurve.BSpline.fit` fits a smoothing
B-spline to them: least squares on the orientation residuals plus ``λ ∫|Ω̇|² dt``, with λ chosen by
generalised cross-validation (``smoothing="auto"``) and a robust loss for the outliers. Across a
dropout the fit can only guess: it bridges with the smoothest curve. A gyroscope sampling the body
angular velocity at its own rate fills the gap, and the fit estimates the gyro's constant bias
on the way.

The data: ``examples/groundtruth.txt``, 20 s of orientations at 120 Hz (TUM layout) with a 1.5 s
dropout, read with :func:`quatcurve.io.read_trajectory`. We take a smooth fit of it as the true
motion, add a quick 20° nod inside the dropout (what a dropout hides), and simulate from that
truth, with a fixed seed, the camera samples (noise and outliers) and a 200 Hz gyro with a bias.
"""

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc

# The file ships in the repository's examples/ folder; this script lives in docs/gallery/.
repo = Path(sys.argv[0]).resolve().parents[2]
recording = qc.io.read_trajectory(repo / "examples" / "groundtruth.txt")
t_cam = recording.times  # s since the first stamp (recording.offset_ns holds it)
gap = np.argmax(np.diff(t_cam))
gap_start, gap_end = t_cam[gap], t_cam[gap + 1]
print(recording)
print(f"dropout: {gap_start:.3f} s to {gap_end:.3f} s ({gap_end - gap_start:.2f} s)")

# %%
# The truth and the simulated sensors
# -----------------------------------
# The true orientation is ``base(t) · exp(θ(t) x̂)``: ``base`` a smooth fit of the recording, and
# ``θ`` a 20° nod about body x inside the dropout. Its body rate follows from the product rule,
# ``Ω = R_θᵀ Ω_base + θ̇ x̂`` (``R_θ`` the nod's rotation).

base, _ = qc.BSpline.fit(t_cam, recording.rotations, num_control=80, smoothing="auto")
nod_amp, nod_a, nod_b = np.radians(20.0), gap_start + 0.3, gap_end - 0.3


def truth(t):
    """True orientation (Rotation) and body angular velocity (rad/s) at times t."""
    s = np.clip((t - nod_a) / (nod_b - nod_a), 0.0, 1.0)
    theta = nod_amp * np.sin(np.pi * s) ** 2
    theta_dot = nod_amp * np.pi / (nod_b - nod_a) * np.sin(2 * np.pi * s)
    nod = R.from_rotvec(theta[:, None] * [1.0, 0.0, 0.0])
    omega = nod.inv().apply(base(t, 1)) + theta_dot[:, None] * [1.0, 0.0, 0.0]
    return base(t) * nod, omega


# (A check of that formula: central differences of the true orientation inside the nod.)
tc = np.linspace(nod_a + 0.1, nod_b - 0.1, 5)
fd = (truth(tc - 1e-5)[0].inv() * truth(tc + 1e-5)[0]).as_rotvec() / 2e-5
print(f"true rate vs finite differences: {np.abs(fd - truth(tc)[1]).max():.1e} rad/s")

rng = np.random.default_rng(2026)
true_rot, _ = truth(t_cam)
noise = np.radians(0.5)  # rad per axis
measured = true_rot * R.from_rotvec(rng.normal(0.0, noise, (len(t_cam), 3)))
burst = slice(480, 492)  # 0.1 s of swapped markers at t = 4 s: 20-40° off
off = rng.normal(size=(12, 3))
off /= np.linalg.norm(off, axis=1)[:, None]  # random axes, angles of 20-40°
off *= np.radians(rng.uniform(20, 40, 12))[:, None]
measured = R.concatenate([measured[:burst.start], measured[burst] * R.from_rotvec(off),
                          measured[burst.stop:]])

t_gyro = np.arange(0.0, t_cam[-1], 1 / 200)  # a 200 Hz gyro, its own clock
bias = np.array([0.02, -0.015, 0.01])  # rad/s
gyro = truth(t_gyro)[1] + bias + rng.normal(0.0, 0.01, (len(t_gyro), 3))

# %%
# Orientation samples alone
# -------------------------
# About 10 control rotations per second (``num_control``), λ by GCV. Plain least squares
# (``loss="linear"``) lets the burst pull the curve; the Cauchy loss, with its scale a few times the
# noise (``loss_scale``, radians), all but ignores it.

options = {"num_control": 200, "smoothing": "auto", "loss_scale": 3 * noise}
fits = {}
for loss in ("linear", "cauchy"):
    fits[loss] = qc.BSpline.fit(t_cam, measured, loss=loss, **options)

# %%
# With the gyro
# -------------
# ``angular_velocities`` at ``gyro_times`` (body frame, rad/s), weighted by ``gyro_weight`` against
# the orientation residuals (radians): here the ratio of the two noise levels.
# ``estimate_gyro_bias=True`` fits a constant body bias along with the curve.

fits["cauchy + gyro"] = qc.BSpline.fit(
    t_cam, measured, loss="cauchy", **options, angular_velocities=gyro,
    gyro_times=t_gyro, gyro_weight=noise / 0.01, estimate_gyro_bias=True)

t = np.linspace(0.0, t_cam[-1], 4001)
true_t, true_w = truth(t)
print("fit              λ (s³)    dof  rms orient.  rms gyro   worst error (deg): "
      "outside, in the gap")
in_gap = (t > gap_start) & (t < gap_end)
for name, (curve, rep) in fits.items():
    err = np.degrees((curve(t).inv() * true_t).magnitude())
    print(f"{name:14s} {rep.smoothing:9.2e} {rep.effective_dof:6.1f} "
          f"{rep.rms_orientation:8.4f} rad {rep.rms_angular_velocity:9.4f}  "
          f"{err[~in_gap].max():24.2f} {err[in_gap].max():11.2f}")
estimated = fits["cauchy + gyro"][1].gyro_bias
print("gyro bias: true", bias, "estimated", estimated.round(4), "rad/s")
print(f"simulated gyro noise: {0.01 * np.sqrt(3):.4f} rad/s rms (3 axes)")

# %%
# ``rms_orientation`` weighs every sample alike, the twelve outliers too (they alone make about
# 0.04 rad), so it says little about a robust fit; the errors against the truth tell the story:
# the Cauchy loss removes the burst's pull (the blip at 4 s), and only the gyro sees the nod.

# %%
# The rates in the dropout
# ------------------------
# Without the gyro the fit bridges the dropout with its smoothest curve and misses the nod; with
# it, Ω follows the truth through the gap. Below: the body angular velocity about x around the
# dropout, and the orientation error against the truth over the whole recording.

fig, (a1, a2) = plt.subplots(2, 1, figsize=(9, 6))
near = (t > gap_start - 1.0) & (t < gap_end + 1.0)
for i, (name, (curve, _)) in enumerate(fits.items()):
    a1.plot(t[near], curve(t[near], 1)[:, 0], color=f"C{i}", label=name)
    err = np.degrees((curve(t).inv() * true_t).magnitude())
    a2.semilogy(t, err, color=f"C{i}", lw=0.8, label=name)
a1.plot(t[near], true_w[near, 0], "k:", lw=2, label="truth")
for a in (a1, a2):
    a.axvspan(gap_start, gap_end, color="0.9", zorder=0, label="dropout")
    a.grid(alpha=0.3)
a1.set_ylabel(r"$\Omega_x$ (rad/s, body)")
a1.set_xlabel("t (s)")
a1.legend(fontsize=8, ncol=2)
a2.axvspan(t_cam[burst.start], t_cam[burst.stop], color="C3", alpha=0.3,
           label="outlier burst")
a2.set_ylabel("error vs truth (deg)")
a2.set_xlabel("t (s)")
a2.legend(fontsize=8, ncol=3, loc="upper right")
fig.tight_layout()
plt.show()
