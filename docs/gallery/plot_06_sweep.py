"""
A rigid motion and its sweep
============================

A :class:`quatcurve.RigidMotion` is a position curve and an orientation curve on one time domain:
the pose ``(p(t), R(t))`` maps a body point ``x`` to ``p(t) + R(t) x``. Here we build one through
keyframe poses with :meth:`quatcurve.RigidMotion.interpolate` (a C² B-spline in both halves, on the
same knots), then sweep a 2-D profile along it with :func:`quatcurve.sweep`, which returns a
triangle mesh: the surface the profile traces in space (paper Fig. 10).
"""

import matplotlib.pyplot as plt
import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc

# %%
# Keyframe poses
# --------------
# Seven poses along a rising helix. Each orientation points the body z axis along the path and
# rolls the body by 60° per second about it, so the swept profile twists as it goes.

times = np.linspace(0.0, 3.0, 7)  # s
angle = 1.6 * times  # position along the helix, rad
positions = np.column_stack([2 * np.cos(angle), 2 * np.sin(angle), 0.8 * times])
tangent = np.column_stack([-np.sin(angle), np.cos(angle), np.full_like(angle, 0.25)])
z = tangent / np.linalg.norm(tangent, axis=1, keepdims=True)
x = np.cross([0.0, 0.0, 1.0], z)
x /= np.linalg.norm(x, axis=1, keepdims=True)
# columns: the body x, y and z axes in the world
frames = R.from_matrix(np.stack([x, np.cross(z, x), z], axis=2))
roll = R.from_rotvec(np.radians(60.0) * times[:, None] * [0, 0, 1.0])  # about body z
rotations = frames * roll

motion = qc.RigidMotion.interpolate(times, positions, rotations)
print(motion, "domain", motion.domain)
p, r = motion.pose(times)  # positions (m, 3) and a Rotation
print("largest miss at the keys:", np.abs(p - positions).max(), "(length),",
      (r * rotations.inv()).magnitude().max(), "rad")

# %%
# The sweep
# ---------
# The profile is an ellipse in the body x-y plane (``plane=(u, v)`` picks another), given
# counter-clockwise and not closed by hand: ``closed=True`` (the default) joins the last point to
# the first, making a tube; ``caps=True`` would close its two ends too. ``samples`` is how many
# equally spaced times along the motion (or the times themselves).

s = np.linspace(0.0, 2 * np.pi, 24, endpoint=False)
profile = np.column_stack([0.45 * np.cos(s), 0.12 * np.sin(s)])
vertices, faces = qc.sweep(motion, profile, samples=120)
print(f"{len(vertices)} vertices, {len(faces)} triangles")

# %%
# Vertex ``i·m + j`` is profile point ``j`` at sample time ``i`` (``m`` profile points): the same
# point :meth:`quatcurve.RigidMotion.transform_points` gives for that body point at that time.

t_samples = np.linspace(*motion.domain, 120)
body = np.column_stack([profile, np.zeros(len(profile))])
direct = motion.transform_points(t_samples[37], body)
print("sweep vs transform_points at sample 37:",
      np.abs(vertices[37 * 24:38 * 24] - direct).max())

fig = plt.figure(figsize=(7, 6))
ax = fig.add_subplot(projection="3d")
ax.plot_trisurf(vertices[:, 0], vertices[:, 1], vertices[:, 2], triangles=faces,
                color="lightsteelblue", shade=True, linewidth=0.0, alpha=0.85)
path = motion.position(np.linspace(*motion.domain, 300))
ax.plot(*path.T, "k", lw=1, label="p(t)")
ax.scatter(*positions.T, color="C3", s=20, depthshade=False, label="keyframe positions")
for ti in times:  # the body axes at the keyframes
    pi, ri = motion.pose(ti)
    for j, col in enumerate(("r", "g", "b")):
        ax.quiver(*pi, *ri.apply(np.eye(3)[j] * 0.7), color=col, lw=1.5)
ax.set_box_aspect((1, 1, 0.6))
ax.view_init(elev=35, azim=-60)
ax.set_xlabel("x")
ax.set_ylabel("y")
ax.set_zlabel("z")
ax.legend(loc="upper left", fontsize=8)
ax.set_title("an ellipse swept along the motion (body axes: x red, y green, z blue)")
plt.show()

# %%
# The mesh writes to the formats other tools read: :func:`quatcurve.export.write_mesh` picks OBJ,
# PLY or glTF by the file's suffix, e.g. ``qc.export.write_mesh("sweep.glb", vertices, faces)``.
