"""Exports an animator's head turn (8 uneven keyframes, a 170° turn, a q/-q sign flip in the
data) as glTF LINEAR and CUBICSPLINE keys at the same tolerances; prints keys and worst errors.

    .venv/bin/python examples/gltf_keys.py [OUT_DIR]
"""

import sys
import tempfile
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import export

times = [0.0, 0.4, 1.1, 1.5, 2.6, 3.0, 3.9, 4.5]
turns = [[0, 0.3, 0.1], [0, 0, np.radians(170)], [0.2, 0, 0.1], [0, -0.4, 0.3], [0.1, 0.1, 0], [-0.5, 0, 0.2],
         [0, 0.2, -0.3]]
keys = [R.identity()]
for turn in turns:  # each keyframe turns on from the one before (world frame)
    keys.append(R.from_rotvec(turn) * keys[-1])
quats = np.array([k.as_quat() for k in keys])
quats[4] *= -1 if quats[4] @ quats[3] > 0 else 1  # the data gives key 4 as -q: the same rotation
curve = qc.BSpline.interpolate(times, quats)

out = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(tempfile.mkdtemp())
print(f"{'tolerance (rad)':>16} {'interpolation':>14} {'keys':>6} {'worst error (rad)':>18}")
for tolerance in (1e-3, 1e-4, 1e-5):
    for interpolation in ("LINEAR", "CUBICSPLINE"):
        res = export.write_gltf_animation(out / f"head_{interpolation}.glb", curve, interpolation, tolerance)
        print(f"{tolerance:>16g} {interpolation:>14} {res.keys:>6} {res.max_error:>18.2e}")
