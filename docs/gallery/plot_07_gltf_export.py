"""
Exporting a clip to glTF and looking at it
==========================================

glTF 2.0 stores an animation as keys that a player interpolates (slerp for ``LINEAR`` rotations,
the spec's cubic Hermite for ``CUBICSPLINE``). :func:`quatcurve.export.write_gltf_animation` places
the keys adaptively until the file, interpolated as the spec says, stays within ``tolerance`` (rad)
of the curve or motion everywhere. We export a rigid motion both ways, read the file back with
:meth:`quatcurve.AnimationClip.read` (the glTF samplers evaluated as the spec defines them), compare
its poses with the motion's, and write a self-contained HTML page that plays the file
(:func:`quatcurve.viewer.write_viewer`).

The files go to a fresh temporary folder, or to the folder given as the first argument:
``python plot_07_gltf_export.py .`` keeps them in the current directory.
"""

import sys
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import export, viewer

if len(sys.argv) > 1:
    out = Path(sys.argv[1])
else:
    out = Path(tempfile.mkdtemp(prefix="quatcurve-gltf-"))
# sphinx_gallery_start_ignore
# (Hidden on the page.) The documentation build runs this file from docs/gallery/ with no
# argument: the files then go next to the generated page, docs/auto_examples/gltf_files/, which
# the page links below (and the build copies into the site), not into the source folder.
if len(sys.argv) == 1 and "sphinx_gallery" in sys.modules:
    out = Path.cwd().parent / "auto_examples" / "gltf_files"
# sphinx_gallery_end_ignore
out.mkdir(parents=True, exist_ok=True)

# %%
# A motion to export
# ------------------
# A box that hops along x while it flips once about its long axis and turns about z: five
# keyframe poses joined by :meth:`quatcurve.RigidMotion.interpolate`.

times = np.array([0.0, 1.0, 2.0, 3.0, 4.0])  # s
positions = [[0, 0, 0], [1, 0, 0.8], [2, 0, 0.3], [3, 0, 0.9], [4, 0, 0]]
angles = [[0, 0], [20, 90], [45, 180], [70, 270], [90, 360]]  # deg: z, then body x
rotations = R.from_euler("zx", angles, degrees=True)
motion = qc.RigidMotion.interpolate(times, positions, rotations)

# %%
# Writing the file
# ----------------
# The ``.glb`` suffix asks for the binary container (``.gltf`` for JSON with the data embedded).
# The default node carries a box mesh, :func:`quatcurve.export.box_mesh`, unequal edges so its
# orientation shows. The result says how many keys were written and the worst error.

exports = {}
for interpolation in ("LINEAR", "CUBICSPLINE"):
    path = out / f"hop_{interpolation.lower()}.glb"
    e = export.write_gltf_animation(path, motion, interpolation, tolerance=1e-4)
    exports[interpolation] = e
    print(f"{path.name}: {e.keys} keys, worst rotation error {e.max_error:.1e} rad, "
          f"worst position error {e.max_position_error:.1e}")

# %%
# Reading it back
# ---------------
# :class:`quatcurve.AnimationClip` holds every node of the file and its channels; its local
# rotation and translation at any time are what a glTF player shows. Here we compare them with the
# motion at 2000 times: the files stay inside the tolerance between the keys too.

t = np.linspace(*motion.domain, 2000)
p_true, r_true = motion.pose(t)
fig, ax = plt.subplots(figsize=(8, 3.6))
for i, (interpolation, e) in enumerate(exports.items()):
    clip = qc.AnimationClip.read(e.path)
    node = clip.nodes[0]  # the one animated node, named "body" by default
    angle = (clip.local_rotation(t, node).inv() * r_true).magnitude()
    dist = np.linalg.norm(clip.local_translation(t, node) - p_true, axis=1)
    print(f"{interpolation:11s} nodes {clip.nodes}, domain {clip.domain}: "
          f"worst angle {angle.max():.1e} rad, worst distance {dist.max():.1e}")
    ax.semilogy(t, angle, f"C{i}", lw=0.8, label=f"{interpolation} ({e.keys} keys)")
ax.axhline(1e-4, color="k", ls="--", lw=0.8, label="tolerance")
ax.set_xlabel("t (s)")
ax.set_ylabel("rotation error (rad)")
ax.set_ylim(1e-9, 1e-3)
ax.legend(fontsize=8, loc="lower right")
ax.grid(alpha=0.3)
fig.tight_layout()
plt.show()

# %%
# Between two keys the error rises and falls back to (nearly) zero at the next key; ``CUBICSPLINE``
# needs far fewer keys for the same tolerance, as its tangents are the curve's exact derivative.
#
# Looking at it
# -------------
# :func:`quatcurve.viewer.write_viewer` writes one HTML file with the ``.glb`` and a three.js
# player inlined: it fetches nothing, so it opens from disk (``file://``) in any browser with
# WebGL. The command line does the same and opens the page: ``quatcurve view hop_cubicspline.glb``.

page = viewer.write_viewer(exports["CUBICSPLINE"].path, out / "hop_cubicspline.html")
print(f"open {page.resolve()} in a browser ({page.stat().st_size / 1e6:.1f} MB;")
print("add ?t=1.5 to the address to see t = 1.5 s still)")

# %%
# The files this page's build wrote: :download:`the player page <gltf_files/hop_cubicspline.html>`
# (download it, then open it in a browser) and the glTF files
# :download:`hop_cubicspline.glb <gltf_files/hop_cubicspline.glb>` and
# :download:`hop_linear.glb <gltf_files/hop_linear.glb>`, which any glTF viewer opens.
#
# A documentation page cannot run that player reliably, so here is a still instead: the box of
# the file read back, drawn at nine times from the clip's world poses.

# sphinx_gallery_thumbnail_number = 2
clip = qc.AnimationClip.read(exports["CUBICSPLINE"].path)
box_v, box_f = export.box_mesh()
fig = plt.figure(figsize=(9, 4))
ax = fig.add_subplot(projection="3d")
# shapes (times, nodes, 3) and (times, nodes, 4), scalar-last quaternions
positions_w, quats_w = clip.world_poses(np.linspace(*clip.domain, 9))
for i, (p, q) in enumerate(zip(positions_w[:, 0], quats_w[:, 0])):
    v = R.from_quat(q).apply(box_v) + p
    faces = Poly3DCollection(v[box_f], facecolor=plt.cm.viridis(i / 8), edgecolor="k",
                             lw=0.2)
    ax.add_collection3d(faces)
ax.plot(*motion.position(t).T, "k", lw=0.8)
ax.set_box_aspect((5.0, 1.2, 1.6), zoom=1.5)
ax.set(xlim=(-0.6, 4.6), ylim=(-0.6, 0.6), zlim=(-0.5, 1.4), yticks=[])
ax.set_xlabel("x")
ax.set_zlabel("z")
ax.view_init(elev=20, azim=-62)
plt.show()
