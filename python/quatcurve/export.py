"""Getting meshes and motions out to the tools animators use, and keyframes back in.

- Meshes (e.g. from :func:`quatcurve.sweep`): Wavefront OBJ, PLY (ASCII or binary), glTF 2.0
  (``.glb`` binary or ``.gltf`` with the buffer embedded) — :func:`write_mesh` picks by suffix,
  :func:`read_mesh` reads all three back.
- Animation: :func:`write_gltf_animation` writes a motion as a glTF 2.0 animation of one node
  that carries a mesh (translation + rotation channels, sampled, ``LINEAR``), then reads the file
  back and checks it; :func:`read_gltf_animation` reads the keyframes of a glTF animation
  (any glTF file: ``LINEAR``/``STEP``/``CUBICSPLINE`` samplers, float or normalised rotations).
- CSV: :func:`write_motion_csv` samples a motion like ``quatcurve eval`` does (one pose and its
  rates per row, ``t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz``); :func:`write_poses_csv` writes
  keyframe poses; :func:`read_motion_csv` reads keyframe poses (CSV or JSON, the format of
  :mod:`quatcurve.keyframes` with position columns ``x,y,z``).

glTF stores floats in single precision: poses read back agree with the written ones to the
float32 rounding (≈ 6e-8 relative; 1e-6 absolute for coordinates up to about 10).
Uses the maintained `pygltflib` package for the glTF container.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

__all__ = [
    "write_mesh",
    "read_mesh",
    "write_obj",
    "write_ply",
    "write_glb",
    "box_mesh",
    "write_gltf_animation",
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


def _read_obj(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    verts: List[List[float]] = []
    faces: List[List[int]] = []
    for line in path.read_text().splitlines():
        parts = line.split()
        if not parts:
            continue
        if parts[0] == "v":
            verts.append([float(x) for x in parts[1:4]])
        elif parts[0] == "f":
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
            faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return np.array(verts, dtype=float).reshape(-1, 3), np.array(faces, dtype=np.int64).reshape(-1, 3)


def _read_ply(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    data = path.read_bytes()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    fmt = header[1].split()[1]
    nv = nf = 0
    for line in header:
        p = line.split()
        if p[:2] == ["element", "vertex"]:
            nv = int(p[2])
        if p[:2] == ["element", "face"]:
            nf = int(p[2])
    body = data[end:]
    if fmt == "ascii":
        rows = body.decode("ascii").split("\n")
        v = np.array([[float(x) for x in r.split()[:3]] for r in rows[:nv]]).reshape(-1, 3)
        f = np.array([[int(x) for x in r.split()[1:4]] for r in rows[nv:nv + nf]], dtype=np.int64).reshape(-1, 3)
        return v, f
    v = np.frombuffer(body[: 24 * nv], dtype="<f8").reshape(nv, 3)
    rec = np.frombuffer(body[24 * nv: 24 * nv + 13 * nf], dtype=[("n", "u1"), ("i", "<i4", (3,))])
    return v.copy(), rec["i"].astype(np.int64)


# --------------------------------------------------------------------------------------------
# glTF 2.0
# --------------------------------------------------------------------------------------------
def _gltf():
    import pygltflib  # deferred: only the glTF functions need it

    return pygltflib


class _Blob:
    """Builds the single binary buffer and its buffer views / accessors."""

    def __init__(self, g: Any, G: Any) -> None:
        self.g, self.G, self.data = g, G, bytearray()

    def add(self, arr: np.ndarray, type_: str, component: int, target: Optional[int] = None,
            minmax: bool = False) -> int:
        while len(self.data) % 4:
            self.data.append(0)
        raw = arr.tobytes()
        G = self.G
        self.g.bufferViews.append(G.BufferView(buffer=0, byteOffset=len(self.data), byteLength=len(raw), target=target))
        self.data += raw
        acc = G.Accessor(bufferView=len(self.g.bufferViews) - 1, componentType=component, count=len(arr), type=type_)
        if minmax:
            flat = arr.reshape(len(arr), -1)
            acc.min = [float(x) for x in flat.min(axis=0)]
            acc.max = [float(x) for x in flat.max(axis=0)]
        self.g.accessors.append(acc)
        return len(self.g.accessors) - 1


def _new_gltf(vertices: np.ndarray, faces: np.ndarray, name: str):
    G = _gltf()
    g = G.GLTF2(asset=G.Asset(version="2.0", generator="quatcurve"))
    blob = _Blob(g, G)
    pos = blob.add(vertices.astype("<f4"), G.VEC3, G.FLOAT, G.ARRAY_BUFFER, minmax=True)
    idx = blob.add(faces.astype("<u4").reshape(-1), G.SCALAR, G.UNSIGNED_INT, G.ELEMENT_ARRAY_BUFFER, minmax=True)
    g.meshes.append(G.Mesh(name=name, primitives=[G.Primitive(attributes=G.Attributes(POSITION=pos), indices=idx,
                                                              mode=G.TRIANGLES)]))
    g.nodes.append(G.Node(name=name, mesh=0))
    g.scenes.append(G.Scene(nodes=[0]))
    g.scene = 0
    return g, blob


def _save_gltf(g: Any, blob: _Blob, path: Path) -> Path:
    G = _gltf()
    g.buffers.append(G.Buffer(byteLength=len(blob.data)))
    g.set_binary_blob(bytes(blob.data))
    if path.suffix.lower() == ".gltf":
        g.convert_buffers(G.BufferFormat.DATAURI)
        g.save_json(str(path))
    else:
        g.save_binary(str(path))
    return path


def _load_gltf(path: PathLike):
    G = _gltf()
    g = G.GLTF2().load(str(path))
    if g is None:
        raise ValueError(f"{path} could not be read as glTF")
    return g


def _accessor(g: Any, path: Path, index: int) -> np.ndarray:
    """Accessor ``index`` as float64 (normalised integers are mapped to [-1, 1] / [0, 1])."""
    acc = g.accessors[index]
    bv = g.bufferViews[acc.bufferView]
    width = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}[acc.type]
    dt = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}[acc.componentType]
    buf = g.get_data_from_buffer_uri(g.buffers[bv.buffer].uri) if g.buffers[bv.buffer].uri else g.binary_blob()
    item = np.dtype(dt).itemsize * width
    stride = bv.byteStride or item
    start = (bv.byteOffset or 0) + (acc.byteOffset or 0)
    rows = [np.frombuffer(buf, dtype=dt, count=width, offset=start + i * stride) for i in range(acc.count)] \
        if stride != item else [np.frombuffer(buf, dtype=dt, count=width * acc.count, offset=start)]
    a = np.concatenate(rows).reshape(acc.count, width).astype(np.float64)
    if acc.normalized and acc.componentType != 5126:
        a = {5120: np.maximum(a / 127.0, -1.0), 5121: a / 255.0, 5122: np.maximum(a / 32767.0, -1.0),
             5123: a / 65535.0}[acc.componentType]
    return a[:, 0] if width == 1 else a


def write_glb(path: PathLike, vertices: Any, faces: Any, name: str = "sweep") -> Path:
    """A glTF 2.0 file with one mesh node (float32 positions, uint32 indices, triangle winding
    kept: glTF front faces are counter-clockwise, as :func:`quatcurve.sweep` documents).
    ``.glb`` suffix: binary; ``.gltf``: JSON with the buffer embedded as a data URI."""
    v, f = _mesh_arrays(vertices, faces)
    g, blob = _new_gltf(v, f, name)
    return _save_gltf(g, blob, Path(path))


def _read_glb_mesh(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    g = _load_gltf(path)
    prim = g.meshes[0].primitives[0]
    v = _accessor(g, path, prim.attributes.POSITION)
    f = _accessor(g, path, prim.indices).astype(np.int64).reshape(-1, 3)
    return v, f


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
        return _read_obj(path)
    if s == ".ply":
        return _read_ply(path)
    if s in (".glb", ".gltf"):
        return _read_glb_mesh(path)
    raise ValueError(f"path must end in .obj, .ply, .glb or .gltf, got {path.name!r}")


def box_mesh(size: Tuple[float, float, float] = (1.0, 0.4, 0.15)) -> Tuple[np.ndarray, np.ndarray]:
    """A box centred at the origin with edge lengths ``size`` (unequal, so orientation shows);
    12 outward counter-clockwise triangles."""
    sx, sy, sz = (0.5 * float(s) for s in size)
    v = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [[a, b, c] for a, b, c, d in quads] + [[a, c, d] for a, b, c, d in quads]
    return v, np.array(f, dtype=np.int64)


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


def _auto_times(motion: Any, fps: float, max_step_deg: float) -> np.ndarray:
    a, b = motion.domain
    n = max(2, int(np.ceil((b - a) * fps)) + 1)
    for _ in range(12):
        t = np.linspace(a, b, n)
        r = Rotation.from_quat(motion.as_quat(t))
        step = (r[:-1].inv() * r[1:]).magnitude()
        if np.degrees(step.max(initial=0.0)) <= max_step_deg:
            return t
        n = int(n * min(8.0, 1.2 * np.degrees(step.max()) / max_step_deg)) + 1
    return t


def write_gltf_animation(path: PathLike, motion: Any, times: Optional[Any] = None, fps: float = 30.0,
                         mesh: Optional[Tuple[Any, Any]] = None, name: str = "body",
                         max_step_deg: float = 20.0) -> GltfKeyframes:
    """Writes ``motion`` (a :class:`quatcurve.RigidMotion`) as a glTF 2.0 animation.

    One node named ``name`` carries ``mesh`` (``(vertices, faces)`` in body coordinates; default
    :func:`box_mesh`) and is animated by two ``LINEAR`` samplers over the same times: translation
    ``p(t)`` and rotation ``q(t)`` (scalar-last, as glTF wants). ``times`` default: at least
    ``fps`` per time unit, refined until consecutive samples differ by at most ``max_step_deg``
    degrees (viewers slerp between samples, so fast spins need dense samples). The times are
    shifted so the animation starts at 0 s when the domain starts below 0 (glTF needs times ≥ 0).
    The file is read back and compared with what was written; returns the keyframes written.
    """
    path = Path(path)
    t = _auto_times(motion, float(fps), float(max_step_deg)) if times is None else np.asarray(times, dtype=float)
    p, r = motion.pose(t)
    q = r.as_quat()
    # Keep consecutive quaternions in one hemisphere so LINEAR (slerp) takes the short way.
    flips = np.cumprod(np.where(np.einsum("ij,ij->i", q[1:], q[:-1]) < 0, -1.0, 1.0))
    q[1:] *= flips[:, None]
    tt = t - min(0.0, float(t[0]))
    v, f = box_mesh() if mesh is None else _mesh_arrays(*mesh)
    g, blob = _new_gltf(v, f, name)
    G = _gltf()
    ti = blob.add(tt.astype("<f4"), G.SCALAR, G.FLOAT, minmax=True)
    tr = blob.add(p.astype("<f4"), G.VEC3, G.FLOAT)
    ro = blob.add(q.astype("<f4"), G.VEC4, G.FLOAT)
    g.animations.append(G.Animation(
        name=f"{name}_motion",
        samplers=[G.AnimationSampler(input=ti, output=tr, interpolation=G.ANIM_LINEAR),
                  G.AnimationSampler(input=ti, output=ro, interpolation=G.ANIM_LINEAR)],
        channels=[G.AnimationChannel(sampler=0, target=G.AnimationChannelTarget(node=0, path="translation")),
                  G.AnimationChannel(sampler=1, target=G.AnimationChannelTarget(node=0, path="rotation"))]))
    _save_gltf(g, blob, path)
    back = read_gltf_animation(path)
    scale = 1.0 + np.abs(p).max(initial=0.0)
    if (len(back.times) != len(t) or np.abs(back.times - tt).max() > 1e-6 * (1 + abs(tt[-1]))
            or np.abs(back.positions - p).max() > 1e-6 * scale or np.abs(back.quats - q).max() > 1e-6):
        raise RuntimeError(f"{path}: the animation read back differs from what was written")
    return GltfKeyframes(tt, p, q, 0, name)


def read_gltf_animation(path: PathLike, animation: int = 0, node: Optional[Union[int, str]] = None) -> GltfKeyframes:
    """Keyframes (translation + rotation) of one node in animation ``animation`` of a glTF file.

    ``node``: index or name; default the first node with a rotation or translation channel. A
    missing channel is filled from the node's rest translation/rotation. Both channels must share
    their time samples (as :func:`write_gltf_animation` writes); ``CUBICSPLINE`` samplers give
    their values (tangents dropped); rotations are normalised.
    """
    path = Path(path)
    g = _load_gltf(path)
    if not g.animations or animation >= len(g.animations) or animation < 0:
        raise ValueError(f"animation = {animation}: {path.name} has {len(g.animations)} animation(s)")
    anim = g.animations[animation]
    by_node: Dict[int, Dict[str, Any]] = {}
    for ch in anim.channels:
        if ch.target.node is not None and ch.target.path in ("translation", "rotation"):
            by_node.setdefault(ch.target.node, {})[ch.target.path] = anim.samplers[ch.sampler]
    if not by_node:
        raise ValueError(f"{path.name}: animation {animation} has no translation or rotation channel")
    if node is None:
        nid = min(by_node)
    elif isinstance(node, str):
        names = [n.name for n in g.nodes]
        if node not in names:
            raise ValueError(f"node = {node!r} is not in {path.name} (nodes: {names})")
        nid = names.index(node)
    else:
        nid = int(node)
    if nid not in by_node:
        raise ValueError(f"node = {node!r} is not animated in animation {animation}")
    chans = by_node[nid]
    for kind, s in chans.items():
        if s.interpolation not in (None, "LINEAR", "STEP", "CUBICSPLINE"):
            raise ValueError(f"{path.name}: the {kind} sampler has interpolation {s.interpolation!r}, "
                             "not LINEAR, STEP or CUBICSPLINE")
    ts = {k: _accessor(g, path, s.input) for k, s in chans.items()}
    tref = next(iter(ts.values()))
    for k, tk in ts.items():
        if len(tk) != len(tref) or np.abs(tk - tref).max() > 0:
            raise ValueError(f"{path.name}: the translation and rotation channels of node {nid} use different times")

    def values(kind: str, width: int) -> np.ndarray:
        s = chans[kind]
        a = _accessor(g, path, s.output).reshape(-1, width)
        if s.interpolation == "CUBICSPLINE":
            a = a.reshape(len(tref), 3, width)[:, 1]
        return a

    n = g.nodes[nid]
    pos = values("translation", 3) if "translation" in chans else np.tile(n.translation or [0, 0, 0], (len(tref), 1))
    quat = values("rotation", 4) if "rotation" in chans else np.tile(n.rotation or [0, 0, 0, 1], (len(tref), 1))
    quat = quat / np.linalg.norm(quat, axis=1, keepdims=True)
    return GltfKeyframes(np.asarray(tref, dtype=float), np.asarray(pos, dtype=float), quat, nid, n.name)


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
    return kf.t, kf.xyz, kf.quats
