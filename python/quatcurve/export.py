"""Getting meshes and motions out to the tools animators use, and keyframes back in.

- Meshes (e.g. from :func:`quatcurve.sweep`): Wavefront OBJ, PLY (ASCII or binary), glTF 2.0
  (``.glb`` binary or ``.gltf`` with the buffer embedded) — :func:`write_mesh` picks by suffix,
  :func:`read_mesh` reads all three back (:mod:`quatcurve._mesh_read`: untrusted files checked).
- Animation: :func:`write_gltf_animation` writes an orientation curve, a rigid motion or an
  animation clip as a glTF 2.0 animation, ``LINEAR`` or ``CUBICSPLINE`` keys placed adaptively
  to a tolerance, into a new file (a node with a mesh) or into a copy of an existing model
  (targeting its named nodes; :mod:`quatcurve._gltf_animation`); :func:`read_gltf_animation`
  reads the keyframes of a glTF animation
  (any glTF file: ``LINEAR``/``STEP``/``CUBICSPLINE`` samplers, float or normalised rotations).
- CSV: :func:`write_motion_csv` samples a motion like ``quatcurve eval`` does (one pose and its
  rates per row, ``t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz``); :func:`write_poses_csv` writes
  keyframe poses; :func:`read_motion_csv` reads keyframe poses (CSV or JSON, the format of
  :mod:`quatcurve.keyframes` with position columns ``x,y,z``).

glTF stores floats in single precision: poses read back agree with the written ones to the
float32 rounding (≈ 6e-8 relative; 1e-6 absolute for coordinates up to about 10).
Writes with :mod:`quatcurve._gltf_write` (the JSON document and its binary data); reads with
:mod:`quatcurve._gltf_read` (every count, offset and URI of the file checked before use;
``ValueError`` naming the file and field).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from ._gltf_animation import MAX_ANIMATION_SAMPLES, ExportedChannel, GltfExport, write_gltf_animation
from ._gltf_read import GltfDocument
from ._gltf_write import GltfWriter
from ._mesh_read import read_gltf_mesh, read_obj, read_ply

__all__ = [
    "write_mesh",
    "read_mesh",
    "write_obj",
    "write_ply",
    "write_glb",
    "box_mesh",
    "write_gltf_animation",
    "GltfExport",
    "ExportedChannel",
    "read_gltf_animation",
    "GltfKeyframes",
    "write_motion_csv",
    "write_poses_csv",
    "read_motion_csv",
]

PathLike = Union[str, Path]


def _mesh_arrays(vertices: Any, faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"vertices must have shape (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and f.dtype.kind not in "iu"):
        raise ValueError(f"faces must be an integer array of shape (m, 3), got {f.shape} {f.dtype}")
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        raise ValueError(f"vertices[{int(np.argmax(bad))}] is not finite (NaN or infinity)")
    out = (f < 0) | (f >= len(v))
    if out.any():
        raise ValueError(f"faces[{int(np.argmax(out.any(axis=1)))}] refers to a vertex that does not exist")
    return v, f.astype(np.int64)


# --------------------------------------------------------------------------------------------
# OBJ / PLY
# --------------------------------------------------------------------------------------------
def write_obj(path: PathLike, vertices: Any, faces: Any) -> Path:
    """Wavefront OBJ: ``v x y z`` lines, then ``f a b c`` with 1-based indices (same winding)."""
    v, f = _mesh_arrays(vertices, faces)
    path = Path(path)
    with open(path, "w", encoding="ascii") as fh:
        fh.write("# quatcurve sweep mesh\n")
        np.savetxt(fh, v, fmt="v %.17g %.17g %.17g")
        np.savetxt(fh, f + 1, fmt="f %d %d %d")
    return path


def write_ply(path: PathLike, vertices: Any, faces: Any, binary: bool = True) -> Path:
    """PLY with ``vertex`` (double x, y, z) and ``face`` (uchar count, int indices) elements;
    binary little-endian by default, ASCII with ``binary=False``."""
    v, f = _mesh_arrays(vertices, faces)
    path = Path(path)
    fmt = "binary_little_endian" if binary else "ascii"
    header = (f"ply\nformat {fmt} 1.0\ncomment quatcurve sweep mesh\nelement vertex {len(v)}\n"
              "property double x\nproperty double y\nproperty double z\n"
              f"element face {len(f)}\nproperty list uchar int vertex_indices\nend_header\n")
    with open(path, "wb") as fh:
        fh.write(header.encode("ascii"))
        if binary:
            fh.write(v.astype("<f8").tobytes())
            rec = np.zeros(len(f), dtype=[("n", "u1"), ("i", "<i4", (3,))])
            rec["n"] = 3
            rec["i"] = f
            fh.write(rec.tobytes())
        else:
            lines = [f"{a:.17g} {b:.17g} {c:.17g}" for a, b, c in v]
            lines += [f"3 {a} {b} {c}" for a, b, c in f]
            fh.write(("\n".join(lines) + "\n").encode("ascii"))
    return path


# --------------------------------------------------------------------------------------------
# glTF 2.0
# --------------------------------------------------------------------------------------------
def write_glb(path: PathLike, vertices: Any, faces: Any, name: str = "sweep") -> Path:
    """A glTF 2.0 file with one mesh node (float32 positions, uint32 indices, triangle winding
    kept: glTF front faces are counter-clockwise, as :func:`quatcurve.sweep` documents).
    ``.glb`` suffix: binary; ``.gltf``: JSON with the buffer embedded as a data URI."""
    from ._gltf_animation import add_mesh

    v, f = _mesh_arrays(vertices, faces)
    path = Path(path)
    w = GltfWriter.new(path.suffix.lower() != ".gltf")
    node = w.add("nodes", {"name": name, "mesh": add_mesh(w, v, f, name)})
    w.doc["scenes"], w.doc["scene"] = [{"nodes": [node]}], 0
    return w.save(path)


def write_mesh(path: PathLike, vertices: Any, faces: Any) -> Path:
    """Writes a triangle mesh by suffix: ``.obj``, ``.ply`` (binary), ``.glb`` / ``.gltf``."""
    path = Path(path)
    s = path.suffix.lower()
    if s == ".obj":
        return write_obj(path, vertices, faces)
    if s == ".ply":
        return write_ply(path, vertices, faces)
    if s in (".glb", ".gltf"):
        return write_glb(path, vertices, faces)
    raise ValueError(f"path must end in .obj, .ply, .glb or .gltf, got {path.name!r}")


def read_mesh(path: PathLike) -> Tuple[np.ndarray, np.ndarray]:
    """Reads back ``(vertices, faces)`` from an OBJ, PLY or glTF file written here (or similar)."""
    path = Path(path)
    s = path.suffix.lower()
    if s == ".obj":
        return read_obj(path)
    if s == ".ply":
        return read_ply(path)
    if s in (".glb", ".gltf"):
        return read_gltf_mesh(path)
    raise ValueError(f"path must end in .obj, .ply, .glb or .gltf, got {path.name!r}")


def box_mesh(size: Tuple[float, float, float] = (1.0, 0.4, 0.15)) -> Tuple[np.ndarray, np.ndarray]:
    """A box centred at the origin with edge lengths ``size`` (unequal, so orientation shows);
    12 outward counter-clockwise triangles."""
    sx, sy, sz = (0.5 * float(s) for s in size)
    v = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [[a, b, c] for a, b, c, d in quads] + [[a, c, d] for a, b, c, d in quads]
    return v, np.array(f, dtype=np.int64)


#: How far from 1 a rotation key's norm may be (float32 and normalised 8-bit storage round to
#: well within this); keys within it are normalised, keys outside it make the file invalid.
ROTATION_NORM_TOLERANCE = 1e-2


class GltfKeyframes(NamedTuple):
    """Keyframes of one animated node: ``times`` (m,), ``positions`` (m, 3), ``quats`` (m, 4)
    scalar-last; ``node`` is the node's index and ``name`` its name."""

    times: np.ndarray
    positions: np.ndarray
    quats: np.ndarray
    node: int
    name: Optional[str]

    @property
    def rotations(self) -> Rotation:
        """The keyframe orientations ``quats`` (scalar-last) as one ``Rotation``."""
        return Rotation.from_quat(self.quats)


def read_gltf_animation(path: PathLike, animation: int = 0, node: Optional[Union[int, str]] = None) -> GltfKeyframes:
    """Keyframes (translation + rotation) of one node in animation ``animation`` of a glTF file.

    ``node``: index or name; default the first node with a rotation or translation channel. A
    missing channel is filled from the node's rest translation/rotation. Both channels must share
    their time samples (as :func:`write_gltf_animation` writes); ``CUBICSPLINE`` samplers give
    their values (tangents dropped). Damaged files raise ``ValueError`` naming the file and the
    object (:mod:`quatcurve._gltf_read` checks every accessor against the bytes present): times
    must be finite and strictly increasing, rotation keys finite with a norm within
    ``ROTATION_NORM_TOLERANCE`` of 1 (they are then normalised; a zero or far-from-unit quaternion
    is refused, not guessed at).
    """
    path = Path(path)
    doc = GltfDocument(path)
    anims = doc.array("animations")
    if isinstance(animation, bool) or not isinstance(animation, (int, np.integer)) or not 0 <= animation < len(anims):
        raise ValueError(f"animation = {animation!r}: {path} has {len(anims)} animation(s)")
    anim = doc.item("animations", int(animation))
    where = f"animations[{animation}]"
    samplers, channels = anim.get("samplers", []), anim.get("channels", [])
    if not isinstance(samplers, list) or not isinstance(channels, list):
        raise doc.error(f"{where}.samplers and .channels must be arrays")
    by_node: Dict[int, Dict[str, Tuple[int, Dict[str, Any]]]] = {}
    for c, ch in enumerate(channels):
        target = ch.get("target") if isinstance(ch, dict) else None
        if not isinstance(target, dict):
            raise doc.error(f"{where}.channels[{c}] has no target object")
        nid, kind = target.get("node"), target.get("path")
        if nid is None or kind not in ("translation", "rotation"):
            continue
        doc.item("nodes", nid, f"{where}.channels[{c}].target.node")
        s_index = ch.get("sampler")
        if isinstance(s_index, bool) or not isinstance(s_index, int) or not 0 <= s_index < len(samplers) \
                or not isinstance(samplers[s_index], dict):
            raise doc.error(f"{where}.channels[{c}].sampler = {s_index!r:.20} is not a sampler of the animation")
        by_node.setdefault(nid, {})[kind] = (s_index, samplers[s_index])
    if not by_node:
        raise ValueError(f"{path}: animation {animation} has no translation or rotation channel")
    nodes = doc.array("nodes")
    if node is None:
        nid = min(by_node)
    elif isinstance(node, str):
        names = [n.get("name") if isinstance(n, dict) else None for n in nodes]
        if node not in names:
            raise ValueError(f"node = {node!r} is not in {path} (nodes: {names})")
        nid = names.index(node)
    elif isinstance(node, (int, np.integer)) and not isinstance(node, bool):
        nid = int(node)
    else:
        raise TypeError(f"node must be a node index or name, got {type(node).__name__}")
    if nid not in by_node:
        raise ValueError(f"node = {node!r} is not animated in animation {animation}")
    chans = by_node[nid]
    for kind, (si, smp) in chans.items():
        if smp.get("interpolation", "LINEAR") not in ("LINEAR", "STEP", "CUBICSPLINE"):
            raise doc.error(f"{where}.samplers[{si}] (the {kind} sampler) has interpolation "
                            f"{smp.get('interpolation')!r:.40}, not LINEAR, STEP or CUBICSPLINE")
    ts = {k: doc.accessor(smp.get("input"), f"{where}.samplers[{si}].input") for k, (si, smp) in chans.items()}
    tref = None
    for kind, tk in ts.items():
        si = chans[kind][0]
        if tk.shape[1] != 1:
            raise doc.error(f"{where}.samplers[{si}].input must be SCALAR times, got {tk.shape[1]} components")
        tk = tk[:, 0]
        wrong = np.diff(tk) <= 0
        if wrong.any():
            i = int(np.argmax(wrong)) + 1
            raise doc.error(f"{where}.samplers[{si}].input: times must be strictly increasing, time {i} "
                            f"({float(tk[i])!r}) <= time {i - 1} ({float(tk[i - 1])!r})")
        if tref is not None and (len(tk) != len(tref) or np.abs(tk - tref).max() > 0):
            raise doc.error(f"the translation and rotation channels of node {nid} use different times")
        tref = tk

    def values(kind: str, width: int) -> np.ndarray:
        si, smp = chans[kind]
        a = doc.accessor(smp.get("output"), f"{where}.samplers[{si}].output")
        per_key = 3 if smp.get("interpolation") == "CUBICSPLINE" else 1
        if a.shape != (per_key * len(tref), width):
            raise doc.error(f"{where}.samplers[{si}].output holds {a.shape[0]} values of {a.shape[1]} components; "
                            f"the {kind} of {len(tref)} keys needs {per_key * len(tref)} of {width}")
        return a.reshape(len(tref), per_key, width)[:, per_key // 2]

    def rest(field: str, default: List[float]) -> np.ndarray:
        v = nodes[nid].get(field, default)
        a = np.asarray(v, dtype=float) if isinstance(v, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) else None
        if a is None or a.shape != (len(default),) or not np.isfinite(a).all():
            raise doc.error(f"nodes[{nid}].{field} must be {len(default)} finite numbers, got {v!r:.60}")
        return np.tile(a, (len(tref), 1))

    pos = values("translation", 3) if "translation" in chans else rest("translation", [0.0, 0.0, 0.0])
    quat = values("rotation", 4) if "rotation" in chans else rest("rotation", [0.0, 0.0, 0.0, 1.0])
    norm = np.linalg.norm(quat, axis=1)
    off = ~(np.abs(norm - 1.0) <= ROTATION_NORM_TOLERANCE)
    if off.any():
        i = int(np.argmax(off))
        raise doc.error(f"rotation key {i} of node {nid} has norm {norm[i]:.6g}, not a unit quaternion "
                        f"(|norm - 1| > {ROTATION_NORM_TOLERANCE})")
    name = nodes[nid].get("name")
    return GltfKeyframes(tref.copy(), pos, quat / norm[:, None], nid, name if isinstance(name, str) else None)


# --------------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------------
CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
RATE_COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")


def write_motion_csv(path: Optional[PathLike], motion: Any, times: Any, rates: bool = True,
                     rate_frame: str = "body") -> Optional[Path]:
    """Samples ``motion`` at ``times`` into CSV like ``quatcurve eval``: header
    ``t,x,y,z,qx,qy,qz,qw`` then, with ``rates``, ``vx,vy,vz`` (linear velocity, world) and
    ``wx,wy,wz`` (angular velocity rad/s, body frame unless ``rate_frame="world"``); ``%.17g``
    (exact: times read back stay inside the domain).
    The file is itself a keyframe file for :func:`read_motion_csv` / ``quatcurve animate``.
    ``path=None`` writes to standard output."""
    import sys

    from ._convert import as_choice, as_flag, as_sorted

    rates = as_flag(rates, "rates")
    frame = as_choice(rate_frame, "rate_frame", ("body", "world"))
    t = as_sorted(np.asarray(times, dtype=float).reshape(-1), "times", strict=False)
    k = motion.kinematics(t, order=1 if rates else 0, frame=frame)
    cols = [t[:, None], k.position, k.q]
    names = list(CSV_COLUMNS)
    if rates:
        cols += [k.velocity, k.omega]
        names += RATE_COLUMNS
    table = np.hstack(cols)
    target = sys.stdout if path is None else Path(path)
    np.savetxt(target, table, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    return None if path is None else Path(path)


def write_poses_csv(path: PathLike, times: Any, positions: Any, quats: Any) -> Path:
    """Keyframe poses as CSV ``t,x,y,z,qx,qy,qz,qw`` (shortest decimals that read back exactly)."""
    t = np.asarray(times, dtype=float).reshape(-1, 1)
    p = np.asarray(positions, dtype=float).reshape(-1, 3)
    q = quats.as_quat() if isinstance(quats, Rotation) else np.asarray(quats, dtype=float).reshape(-1, 4)
    if not (len(t) == len(p) == len(q)):
        raise ValueError(f"times, positions and quats must have the same length, got {len(t)}, {len(p)}, {len(q)}")
    path = Path(path)
    rows = [",".join(repr(float(x)) for x in row) for row in np.hstack([t, p, q])]  # shortest exact
    path.write_text(",".join(CSV_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    return path


def read_motion_csv(path: PathLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Keyframe poses ``(times, positions (n, 3), quats (n, 4) scalar-last)`` from a CSV or JSON
    keyframe file (:mod:`quatcurve.keyframes`: columns ``t``, ``x,y,z`` and ``qx,qy,qz,qw`` or
    ``rx,ry,rz``); errors are :class:`quatcurve.keyframes.KeyframeError` (``FILE:LINE:COL: ...``)."""
    from .keyframes import KeyframeError, read_keyframes

    kf = read_keyframes(str(path))
    if kf.xyz is None:
        raise KeyframeError(str(path), 1, 1, "missing position columns x,y,z")
    wrong = np.diff(kf.t) <= 0
    if wrong.any():  # keyframe poses: times strictly increasing, said where in the file
        i = int(np.argmax(wrong)) + 1
        raise KeyframeError(*kf.where(i, "t"), f"times must be strictly increasing: t = {float(kf.t[i])!r} "
                                               f"after {float(kf.t[i - 1])!r}")
    return kf.t, kf.xyz, kf.quats
