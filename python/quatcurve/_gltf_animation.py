"""glTF 2.0 animation export: orientation curves, rigid motions and animation clips, into a new
file or into a copy of an existing model (:func:`write_gltf_animation`, re-exported by
:mod:`quatcurve.export`).

Key placement (against the spec's curve as the core's clip sampler draws it): :mod:`quatcurve._gltf_keys`; the file
assembly (append-only copies of existing files): :mod:`quatcurve._gltf_write`.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from ._convert import rename_t_error
from ._gltf_keys import ends_agree, place_keys, quat_rate
from ._gltf_write import ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER, UNSIGNED_INT, GltfWriter, check_written, relative_uris

__all__ = ["write_gltf_animation", "GltfExport", "ExportedChannel", "MAX_ANIMATION_SAMPLES", "INTERPOLATIONS",
           "MIN_TOLERANCE"]

PathLike = Union[str, Path]

#: At most this many keys per animation are written when :func:`write_gltf_animation` chooses
#: the times (about 28 MB of glTF for a rigid motion); a finer request is refused, not allocated.
MAX_ANIMATION_SAMPLES = 1_000_000
#: What ``interpolation=`` may be for curves and motions (clips keep their own, STEP included).
INTERPOLATIONS = ("LINEAR", "CUBICSPLINE")
#: The smallest rotation ``tolerance`` (rad): float32 rotation keys are resolved to ≈ 2.4e-7 rad.
MIN_TOLERANCE = 1e-6
#: Position keys are float32 too: ``position_tolerance`` must be at least this times the
#: largest coordinate norm (8 float32 units in the last place).
_F32_RELATIVE = 8 * 2.0 ** -24
#: Keys of the first grid when neither ``times``, ``fps`` nor ``max_step_deg`` is given.
_INITIAL_KEYS = 5
#: Times at which a motion's positions are sampled for the scale of ``position_tolerance``.
_SCALE_SAMPLES = 257
_CLIP_PATHS = {"rotation": 4, "translation": 3, "scale": 3}
_CLIP_INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")


class ExportedChannel(NamedTuple):
    """One animation channel as :func:`quatcurve.export.write_gltf_animation` wrote it.

    A named tuple; the arrays hold the float32 values the file stores (as float64). Its
    ``values`` property gives the key values (k, w): `output` itself, or the middle rows of a
    ``CUBICSPLINE`` output.

    Parameters
    ----------
    node : int
        The index of the target node in the file.
    path : {"rotation", "translation", "scale"}
        The animated property.
    interpolation : {"STEP", "LINEAR", "CUBICSPLINE"}
        The sampler's interpolation.
    times : ndarray, shape (k,)
        Key times as stored: file time (s, starting at 0 or later), float32 values.
    output : ndarray, shape (k, w) or (k, 3, w)
        Key values as stored, w = 4 for rotations (unit quaternions, scalar-last) and 3
        otherwise; for ``CUBICSPLINE`` rows ``[in-tangent, value, out-tangent]`` per key
        (tangents per second).

    See Also
    --------
    GltfExport : What the writer returns, with these channels.

    Examples
    --------
    >>> import numpy as np
    >>> from quatcurve.export import ExportedChannel
    >>> out = np.zeros((2, 3, 3)); out[:, 1] = [[0, 0, 0], [1, 0, 0]]
    >>> ExportedChannel(0, "translation", "CUBICSPLINE", np.array([0.0, 1.0]), out).values.tolist()
    [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """

    node: int
    path: str
    interpolation: str
    times: np.ndarray
    output: np.ndarray

    @property
    def values(self) -> np.ndarray:
        """The key values (k, w): `output`, or the middle rows of a ``CUBICSPLINE`` output."""
        return self.output[:, 1] if self.output.ndim == 3 else self.output


class GltfExport(NamedTuple):
    """What :func:`quatcurve.export.write_gltf_animation` wrote, and how close it is to the source.

    A named tuple. Its properties give the keys of the first animated node, as
    :class:`quatcurve.export.GltfKeyframes` has them: ``node`` (its index in the file),
    ``times`` (of its rotation channel, else of its first channel), ``quats`` (k, 4) and
    ``positions`` (k, 3) (each ``None`` without that channel).

    Parameters
    ----------
    path : pathlib.Path
        The file written.
    keys : int
        The number of keys over all channels.
    max_error : float
        The worst rotation angle (rad) between the file's rotation, as the glTF specification
        interpolates it, and the source's, measured on the stored float32 keys. For a clip: the
        largest change float32 storage made to a rotation value (0 for a clip read from glTF).
    max_position_error : float or None
        The worst translation distance (the positions' unit) likewise; ``None`` without a
        translation channel. For a clip: the largest change float32 storage made to a
        translation or scale value.
    interpolation : str
        ``"LINEAR"`` or ``"CUBICSPLINE"``; for a clip its channels' one interpolation
        (``"STEP"`` too), or ``"mixed"``.
    channels : tuple of ExportedChannel
        Every channel written, in the file's order.
    name : str or None
        The name of the first animated node.

    See Also
    --------
    quatcurve.export.read_gltf_animation : Read the keys back from the file.

    Examples
    --------
    >>> import os, tempfile
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.export import write_gltf_animation
    >>> tmp = tempfile.TemporaryDirectory()
    >>> m = qc.RigidMotion.interpolate([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
    ...                                R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> out = write_gltf_animation(os.path.join(tmp.name, "m.glb"), m)
    >>> [c.path for c in out.channels], out.keys == 2 * len(out.times)
    (['translation', 'rotation'], True)
    >>> out.max_error <= 1e-4, out.positions[-1].tolist()
    (True, [1.0, 1.0, 0.0])
    >>> tmp.cleanup()
    """

    path: Path
    keys: int
    max_error: float
    max_position_error: Optional[float]
    interpolation: str
    channels: Tuple[ExportedChannel, ...]
    name: Optional[str]

    def _channel(self, path: str) -> Optional[ExportedChannel]:
        node = self.channels[0].node
        return next((c for c in self.channels if c.node == node and c.path == path), None)

    @property
    def node(self) -> int:
        """The index in the file of the first animated node."""
        return self.channels[0].node

    @property
    def times(self) -> np.ndarray:
        """Key times (k,) of the first animated node's rotation channel (else its first channel)."""
        return (self._channel("rotation") or self.channels[0]).times

    @property
    def quats(self) -> Optional[np.ndarray]:
        """Rotation key values (k, 4), scalar-last, of the first animated node (``None`` without one)."""
        c = self._channel("rotation")
        return None if c is None else c.values

    @property
    def positions(self) -> Optional[np.ndarray]:
        """Translation key values (k, 3) of the first animated node (``None`` without one)."""
        c = self._channel("translation")
        return None if c is None else c.values


# --------------------------------------------------------------------------------------------
# Sources: what can be exported
# --------------------------------------------------------------------------------------------
class _Source(NamedTuple):
    kinds: List[str]  # "translation" and/or "rotation", in channel order
    domain: Tuple[float, float]
    evaluate: Callable[[np.ndarray, bool], Dict[str, Tuple[np.ndarray, Optional[np.ndarray]]]]
    corners: np.ndarray  # interior times where the angular velocity jumps (known for our curves)


def _corners(curve: Any) -> np.ndarray:
    """Interior break points of one of our curves where Ω jumps (more than 1e-9 of its size)."""
    from .dynamics import joint_jumps

    if curve is None:
        return np.zeros(0)
    j = joint_jumps(curve)
    return j[j[:, 1] > 1e-9 * (1.0 + j[:, 3]), 0] if len(j) else np.zeros(0)


def _is_clip(x: Any) -> bool:
    return all(hasattr(x, a) for a in ("channels", "nodes", "parents", "rest"))


def _curve_source(source: Any) -> _Source:
    from ._curve import Curve
    from .motion import RigidMotion

    if isinstance(source, RigidMotion):
        def motion(t: np.ndarray, tangents: bool) -> Dict[str, Tuple[np.ndarray, Optional[np.ndarray]]]:
            k = source.kinematics(t, 1 if tangents else 0)
            return {"translation": (k.position, k.velocity),
                    "rotation": (k.q, quat_rate(k.q, k.omega) if tangents else None)}

        return _Source(["translation", "rotation"], _domain(source.domain), motion, _corners(source.orientation_curve))
    if isinstance(source, Curve):
        def curve(t: np.ndarray, tangents: bool) -> Dict[str, Tuple[np.ndarray, Optional[np.ndarray]]]:
            return {"rotation": (source.as_quat(t), source.quat_derivative(t, 1) if tangents else None)}

        return _Source(["rotation"], _domain(source.domain), curve, _corners(source))
    if callable(source) and (hasattr(source, "domain") or hasattr(source, "times")):
        # scipy-style: source(t) -> Rotation, source(t, 1) -> body angular velocity (rad/s)
        dom = source.domain if hasattr(source, "domain") else (np.asarray(source.times)[0], np.asarray(source.times)[-1])

        def scipy_like(t: np.ndarray, tangents: bool) -> Dict[str, Tuple[np.ndarray, Optional[np.ndarray]]]:
            r = source(t)
            q = r.as_quat() if isinstance(r, Rotation) else np.asarray(r, dtype=float).reshape(-1, 4)
            if not np.isfinite(q).all() or q.shape != (len(t), 4):
                raise ValueError(f"source({len(t)} times) gave {q.shape} quaternions, not ({len(t)}, 4) finite ones")
            rate = np.asarray(source(t, 1), dtype=float).reshape(-1, 3) if tangents else None
            return {"rotation": (q, quat_rate(q / np.linalg.norm(q, axis=1, keepdims=True), rate) if tangents else None)}

        return _Source(["rotation"], _domain(dom), scipy_like, np.zeros(0))
    raise TypeError("source must be an orientation curve (quatcurve.Curve, or a callable c(t) -> Rotation, "
                    "c(t, 1) -> body angular velocity with a domain or times), a quatcurve.RigidMotion or an "
                    f"animation clip, got {type(source).__name__}")


def _domain(dom: Any) -> Tuple[float, float]:
    a, b = (float(x) for x in dom)
    if not (np.isfinite(a) and np.isfinite(b) and b > a):
        raise ValueError(f"source: its domain ({a!r}, {b!r}) must be finite with end > start")
    return a, b


# --------------------------------------------------------------------------------------------
# Times
# --------------------------------------------------------------------------------------------
def _auto_times(src: _Source, fps: float, max_step_deg: float) -> np.ndarray:
    """At least ``fps`` samples per time unit, refined until consecutive orientations differ by at
    most ``max_step_deg`` degrees; ``ValueError`` before allocating more than
    ``MAX_ANIMATION_SAMPLES`` samples."""
    a, b = src.domain

    def checked(n: float, why: str) -> int:
        if not n <= MAX_ANIMATION_SAMPLES:
            raise ValueError(f"{why} needs {n:.3g} samples over the domain [{a:g}, {b:g}], more than "
                             f"MAX_ANIMATION_SAMPLES = {MAX_ANIMATION_SAMPLES:,}: choose a coarser value or give times")
        return int(n)

    n = checked(max(2.0, np.ceil((b - a) * fps) + 1), f"fps = {fps!r}")
    if not np.isfinite(max_step_deg):
        return np.linspace(a, b, n)
    for _ in range(12):
        t = np.linspace(a, b, n)
        r = Rotation.from_quat(src.evaluate(t, False)["rotation"][0])
        step = np.degrees((r[:-1].inv() * r[1:]).magnitude().max(initial=0.0))
        if step <= max_step_deg:
            return t
        n = checked(n * min(8.0, 1.2 * step / max_step_deg) + 1, f"max_step_deg = {max_step_deg!r}")
    raise ValueError(f"max_step_deg = {max_step_deg!r}: steps of {step:.3g} degrees remain at {n} samples; "
                     "raise max_step_deg or give times")


def _file_times(t: np.ndarray, shift: float, name: str) -> np.ndarray:
    """Curve times ``t`` as float32 file times ``t - shift``: finite and strictly increasing once
    rounded (``ValueError`` naming ``name`` and the index)."""
    with np.errstate(over="ignore"):
        t32 = (t - shift).astype("<f4")
    bad = ~np.isfinite(t32)
    if bad.any():
        raise ValueError(f"{name}[{int(np.argmax(bad))}] = {float(t[bad][0])!r} is beyond float32 range (glTF stores float32)")
    same = np.diff(t32) <= 0
    if same.any():
        i = int(np.argmax(same)) + 1
        raise ValueError(f"{name}[{i}] and {name}[{i - 1}] are equal in float32 (glTF stores single precision): "
                         "space the times further apart")
    return t32.astype(np.float64)


def _grid(t: np.ndarray, shift: float, domain: Tuple[float, float]) -> np.ndarray:
    """Chosen curve times ``t`` as distinct float32 file times (at least the two ends)."""
    with np.errstate(over="ignore"):
        t32 = np.unique((t - shift).astype("<f4"))
    if len(t32) < 2 or not np.isfinite(t32).all():
        raise ValueError(f"source: its domain [{domain[0]!r}, {domain[1]!r}] is not two distinct finite float32 "
                         "times after the shift to start at 0 (glTF stores float32 times)")
    return t32.astype(np.float64)


def _first_keys(src: _Source, shift: float, times: Optional[Any], fps: Optional[float],
                max_step_deg: Optional[float]) -> np.ndarray:
    """The first key times (float32 file times): ``times`` as given, or a grid by ``fps`` /
    ``max_step_deg``, or the ends when the curve has corners (they get keys of their own), else
    ``_INITIAL_KEYS`` equally spaced ones."""
    from ._convert import as_real, as_sorted

    a, b = src.domain
    if times is not None:
        t = as_sorted(times, "times")
        if len(t) < 2:
            raise ValueError(f"times has {len(t)} element, at least 2 are needed")
        _check_times_in_domain(src, t)
        return _file_times(t, shift, "times")
    if fps is not None or max_step_deg is not None:
        f = 0.0 if fps is None else as_real(fps, "fps", 0.0, strict=True)
        step = np.inf if max_step_deg is None else as_real(max_step_deg, "max_step_deg", 0.0, strict=True)
        return _grid(_auto_times(src, f, step), shift, src.domain)
    if len(src.corners) >= _INITIAL_KEYS - 2:
        return _grid(np.array([a, b]), shift, src.domain)
    return _grid(np.linspace(a, b, _INITIAL_KEYS), shift, src.domain)


def _position_scale(src: _Source, keyed: np.ndarray) -> Tuple[float, float]:
    """``(L, largest |p|)`` of a motion's positions at the first keys' curve times ``keyed`` and
    ``_SCALE_SAMPLES`` equally spaced times: L the larger of the bounding-box diagonal and the
    largest norm (1 if all are zero). ``ValueError`` for a position beyond float32."""
    a, b = src.domain
    p = src.evaluate(np.clip(keyed, a, b), False)["translation"][0]
    with np.errstate(over="ignore"):
        bad = ~np.isfinite(p.astype("<f4")).all(axis=1)
    if bad.any():
        raise ValueError(f"the position at times[{int(np.argmax(bad))}] is beyond float32 range (glTF stores float32)")
    probe = np.vstack([p, src.evaluate(np.linspace(a, b, _SCALE_SAMPLES), False)["translation"][0]])
    norm = float(np.linalg.norm(probe, axis=1).max())
    return max(float(np.linalg.norm(probe.max(axis=0) - probe.min(axis=0))), norm) or 1.0, norm


def _check_times_in_domain(src: _Source, t: np.ndarray) -> None:
    try:
        src.evaluate(t, False)
    except ValueError as e:  # the core names the evaluation times t[i]
        raise rename_t_error(e, "times") from None


# --------------------------------------------------------------------------------------------
# Documents: a new one, or a copy of the target
# --------------------------------------------------------------------------------------------
def _target(target: Any) -> Tuple[Path, Any]:
    if isinstance(target, (str, Path)):
        return Path(target), None
    if isinstance(target, (tuple, list)) and len(target) == 2 and isinstance(target[0], (str, Path)):
        return Path(target[0]), target[1]
    raise TypeError("target must be a .gltf/.glb path or (path, nodes): nodes a node name or index for a curve "
                    f"or motion, None or a dict {{clip node: target node}} for a clip; got {type(target).__name__}")


def _open_target(path: Path, out: Path) -> GltfWriter:
    suffix = path.suffix.lower()
    if suffix not in (".gltf", ".glb"):
        raise ValueError(f"target: {str(path)!r} must be a .gltf or .glb file")
    if out.suffix.lower() != suffix:
        raise ValueError(f"path: {out.name!r} must end in {path.suffix} like target {path.name!r} "
                         "(the copy keeps the target's format)")
    if not path.is_file():
        raise ValueError(f"target: {str(path)!r} is not an existing file")
    try:
        w = GltfWriter.copy_of(path)
    except ValueError as e:
        raise ValueError(f"target: {e}") from None
    files = relative_uris(w.doc)
    if files and out.resolve().parent != path.resolve().parent:
        raise ValueError(f"path: target {path.name!r} refers to files beside it ({files[0]}): write the copy into "
                         f"the target's folder {str(path.resolve().parent)!r} so they stay found")
    return w


def _node_index(w: GltfWriter, ref: Any, path: Path) -> int:
    nodes = w.doc.get("nodes")
    nodes = nodes if isinstance(nodes, list) else []
    names = [n.get("name") if isinstance(n, dict) else None for n in nodes]
    if isinstance(ref, str):
        hits = [i for i, n in enumerate(names) if n == ref]
        if not hits:
            shown = ", ".join(repr(n) for n in names[:20] if n is not None) + (", ..." if len(names) > 20 else "")
            raise ValueError(f"target: node {ref!r} is not in {path.name} (its nodes: {shown or 'none named'})")
        if len(hits) > 1:
            raise ValueError(f"target: {len(hits)} nodes of {path.name} are named {ref!r} (nodes {hits[:5]}): "
                             "give the node index instead")
        i = hits[0]
    elif isinstance(ref, (int, np.integer)) and not isinstance(ref, (bool, np.bool_)):
        i = int(ref)
        if not 0 <= i < len(nodes):
            raise ValueError(f"target: node index {i} is out of range ({path.name} has {len(nodes)} nodes)")
    else:
        raise TypeError(f"target: a node is named by its name (str) or index (int), got {type(ref).__name__}")
    if not isinstance(nodes[i], dict):
        raise ValueError(f"target: nodes[{i}] of {path.name} is not an object")
    if "matrix" in nodes[i]:
        raise ValueError(f"target: node {ref!r} of {path.name} has a matrix; glTF animates only nodes whose "
                         "transform is translation/rotation/scale")
    return i


def _box_mesh(w: GltfWriter, mesh: Optional[Tuple[Any, Any]], name: str) -> int:
    from .export import _mesh_arrays, box_mesh

    v, f = box_mesh() if mesh is None else _mesh_arrays(*mesh, name="mesh[0]", float32=True)
    return add_mesh(w, v, f, name)


def add_mesh(w: GltfWriter, vertices: np.ndarray, faces: np.ndarray, name: str) -> int:
    """Adds a triangle mesh (float32 positions with exact bounds, uint32 indices); its index."""
    pos = w.accessor(vertices, target=ARRAY_BUFFER, minmax=True)
    idx = w.accessor(faces.astype(np.int64).reshape(-1), component=UNSIGNED_INT, target=ELEMENT_ARRAY_BUFFER,
                     minmax=True)
    return w.add("meshes", {"name": name, "primitives": [{"attributes": {"POSITION": pos}, "indices": idx, "mode": 4}]})


# --------------------------------------------------------------------------------------------
# Clips
# --------------------------------------------------------------------------------------------
def _rest_of(clip: Any, i: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    r = clip.rest[i]  # (translation, rotation, scale), as quatcurve.clip.RestTransform
    parts = (r.translation, r.rotation, r.scale) if hasattr(r, "translation") else tuple(r)
    t, q, s = (np.asarray(p, dtype=float).reshape(-1) for p in parts)
    if t.shape != (3,) or q.shape != (4,) or s.shape != (3,) or not all(np.isfinite(p).all() for p in (t, q, s)):
        raise ValueError(f"source: clip.rest[{i}] must be a finite translation (3,), rotation (4,) and scale (3,)")
    return t, q, s


def _clip_channels(clip: Any) -> List[Any]:
    n = len(clip.nodes)
    seen = set()
    out = []
    for c, ch in enumerate(clip.channels):
        where = f"source: clip.channels[{c}]"
        node, path, interp = ch.node, ch.path, ch.interpolation
        if isinstance(node, bool) or not isinstance(node, (int, np.integer)) or not 0 <= node < n:
            raise ValueError(f"{where}.node = {node!r} is not a node of the clip ({n} nodes)")
        if path not in _CLIP_PATHS:
            raise ValueError(f"{where}.path = {path!r} is not one of {tuple(_CLIP_PATHS)}")
        if interp not in _CLIP_INTERPOLATIONS:
            raise ValueError(f"{where}.interpolation = {interp!r} is not one of {_CLIP_INTERPOLATIONS}")
        if (int(node), path) in seen:
            raise ValueError(f"{where} animates the {path} of node {int(node)} a second time")
        seen.add((int(node), path))
        times = np.asarray(ch.times, dtype=float).reshape(-1)
        values = np.asarray(ch.values, dtype=float)
        k, w = len(times), _CLIP_PATHS[path]
        shape = (k, 3, w) if interp == "CUBICSPLINE" else (k, w)
        if values.shape != shape:
            raise ValueError(f"{where}.values has shape {values.shape}, the {interp} {path} of {k} keys needs {shape}")
        if k < (2 if interp == "CUBICSPLINE" else 1):
            raise ValueError(f"{where} has {k} keys; {interp} needs at least {2 if interp == 'CUBICSPLINE' else 1}")
        if not np.isfinite(times).all() or not np.isfinite(values).all():
            raise ValueError(f"{where} has a time or value that is not finite")
        out.append((int(node), path, interp, times, values))
    if not out:
        raise ValueError("source: the clip has no channels")
    return out


# --------------------------------------------------------------------------------------------
# The writer
# --------------------------------------------------------------------------------------------
def write_gltf_animation(path: PathLike, source: Any, interpolation: str = "LINEAR", tolerance: float = 1e-4,
                         target: Any = None, *, position_tolerance: Optional[float] = None,
                         times: Optional[Any] = None, fps: Optional[float] = None,
                         max_step_deg: Optional[float] = None, mesh: Optional[Tuple[Any, Any]] = None,
                         name: str = "body", animation_name: Optional[str] = None) -> GltfExport:
    """Write a curve, a rigid motion or an animation clip as a glTF 2.0 animation.

    Curves and motions are sampled into keys placed adaptively: keys are added until the curve
    the file describes, as the glTF specification interpolates it, is within `tolerance` of the
    source everywhere. Clips are written as they are. The output is a new file (a node carrying
    a mesh) or a copy of an existing model with one new animation targeting its nodes. The file
    is read back and compared with what was meant before the function returns.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write: ``.glb`` (binary) or ``.gltf`` (JSON, buffers embedded); with a
        `target`, the target's suffix.
    source : quatcurve.Curve or callable or quatcurve.RigidMotion or quatcurve.AnimationClip
        What to animate:

        - an orientation curve, any :class:`quatcurve.Curve`, or a scipy-style callable
          (``c(t)`` a ``Rotation``, ``c(t, 1)`` the body angular velocity in rad/s, with a
          ``domain`` or ``times`` attribute, as ``scipy.spatial.transform.RotationSpline``):
          one ``rotation`` channel;
        - a :class:`quatcurve.RigidMotion`: ``translation`` and ``rotation`` channels on
          shared times;
        - an animation clip (``nodes``, ``parents``, ``rest`` and ``channels`` of ``node``,
          ``path``, ``interpolation``, ``times``, ``values``, as
          :class:`quatcurve.AnimationClip` has them): every channel written as it is, with the
          same keys and interpolation (``STEP`` too), nothing resampled; `interpolation`,
          `tolerance`, `position_tolerance`, `times`, `fps` and `max_step_deg` do not apply.
    interpolation : {"LINEAR", "CUBICSPLINE"}, optional
        The keys' interpolation for a curve or motion: ``"LINEAR"`` (default; slerp for
        rotations) or ``"CUBICSPLINE"`` (the specification's cubic Hermite, with the source's
        exact derivatives as tangents; usually far fewer keys).
    tolerance : float, optional
        The largest rotation error allowed (rad): the angle of the rotation between the file's
        orientation and the source's (default 1e-4; at least ``MIN_TOLERANCE`` = 1e-6, what
        float32 rotation keys resolve).
    target : str or pathlib.Path or tuple, optional
        ``None`` (default): a new file. ``(model, node)``: a copy of the existing ``model``
        (``.gltf``/``.glb``) with a new animation of its node ``node`` (name or index; a bone
        of a skinned model animates its local rotation relative to its parent). For a clip,
        ``model`` maps the clip's nodes onto the model's by name, and ``(model, {clip node:
        model node})`` maps only the given ones (by name or index).
    position_tolerance : float, optional
        The largest translation error allowed (the positions' unit). Default ``tolerance × L``,
        L the larger of the positions' bounding-box diagonal and their largest norm over 257
        times (1 if all are zero); it must be at least ``8 · 2⁻²⁴`` times the largest coordinate
        norm (what float32 keeps).
    times : array_like, optional
        Fixed key times (strictly increasing, inside the source's domain, at least 2): no
        refinement; the worst error is measured and reported.
    fps : float, optional
        Start from at least this many keys per time unit (then refine to `tolerance`).
    max_step_deg : float, optional
        Start from keys at most this many degrees of turn apart (then refine to `tolerance`).
    mesh : tuple of (array_like, array_like), optional
        ``(vertices (n, 3), faces (m, 3))`` in body coordinates for the new file's node(s)
        (default :func:`quatcurve.export.box_mesh`). Not used with a `target`.
    name : str, optional
        The name of the new file's node for a curve or motion (default ``"body"``).
    animation_name : str, optional
        The animation's name (default ``"<node name>_motion"``, or the clip's name, or
        ``"clip"``).

    Returns
    -------
    GltfExport
        The path, the number of keys, the worst rotation and position errors measured on the
        stored keys, the channels written (:class:`ExportedChannel`), and the keys of the first
        animated node (``times``, ``quats``, ``positions``).

    Raises
    ------
    ValueError
        Naming the argument (and the index, for times):

        - `path` does not end in ``.gltf``/``.glb`` (or not in the target's suffix);
        - `interpolation` is not a choice, `tolerance` is below ``MIN_TOLERANCE``,
          `position_tolerance` is below float32 resolution, or `fps`/`max_step_deg` need more
          than ``MAX_ANIMATION_SAMPLES`` (1,000,000) keys;
        - `times` has fewer than 2 entries, is not strictly increasing, leaves the domain, or
          has two entries equal in float32 (``times[i]``);
        - an interval cannot be halved in float32 (very long times, very tight tolerance;
          names `tolerance`), the source's domain is not finite, or a position is beyond
          float32 range;
        - `mesh` is malformed, or a vertex is not finite or beyond float32 range
          (``mesh[0][i]``);
        - a clip is malformed (``source: clip.channels[c]...``, ``clip.parents[i]``);
        - the target is not an existing ``.gltf``/``.glb`` file, is damaged, lacks the named
          node (or has two of that name, or the node has a ``matrix``), or refers to files
          beside it while `path` is in another folder (``target: ...``).
    TypeError
        If `source` is none of the kinds above, or `target` is not a path or a
        ``(path, nodes)`` pair.
    OSError
        If the file cannot be written.

    See Also
    --------
    quatcurve.export.read_gltf_animation : Read one node's keys back.
    quatcurve.AnimationClip.read : Read every channel, evaluated as glTF does.
    quatcurve.viewer.write_viewer : An HTML page that plays the ``.glb``.

    Notes
    -----
    **Key placement.** ``CUBICSPLINE`` tangents are the source's exact derivatives per unit
    time, ``dq/dt = ½ q ⊗ (Ω, 0)`` and ``dp/dt``; the spec's cubic is normalised after for
    rotations. Keys are added by bisecting every interval on which the spec's curve strays more
    than `tolerance` from the source, checked at 16 points per interval against
    ``tolerance / 1.25`` and confirmed at 64; translations likewise to `position_tolerance`.
    The first keys are one at every corner of our curves (times where Ω jumps, such as the
    keyframes of a :class:`quatcurve.PiecewiseSlerp`, where the in- and out-tangents are the
    one-sided derivatives) and the ends; with fewer than 3 corners, 5 equally spaced keys and
    the corners. So a piecewise slerp of at least 5 keyframes exports ``LINEAR`` as its own
    keys. `fps` and `max_step_deg` replace those first keys by a grid.

    **Signs and loops.** Rotation keys are sign-continuous (each in the hemisphere of the one
    before, tangents flipped with their key): the spec's slerp takes the short way whatever the
    signs, but its ``CUBICSPLINE`` is component-wise and needs it, and approximate slerps
    (nlerp) in players do too. A source whose ends are one pose (within 1e-7 rad; 1e-7 L for
    positions) is a loop: its last key is written equal to its first, in the channel's own
    sign, so a player repeating the animation shows no seam.

    **A copy of a model.** The rest of the model is kept: existing JSON objects unchanged (a
    ``.glb``'s ``buffers[0].byteLength`` grows as new data is appended after its bytes; a
    ``.gltf`` gets a new embedded buffer), existing bytes, images and extensions untouched.
    Files the model refers to must stay beside it. Nothing but `path` is written. A new file
    for a clip gets one node per clip node, with its rest pose, the clip's hierarchy and the
    mesh.

    **float32.** glTF stores single precision. Times are shifted to start at 0 when the domain
    starts below 0 (glTF times are ≥ 0). Keys sit at float32 times (relative spacing 6e-8:
    6 µs at t = 100 s) and are evaluated there, and the errors are measured on the stored
    float32 keys, so float32 is inside ``max_error``; a viewer evaluating in float32 adds
    rounding of about 1e-7 rad.

    Examples
    --------
    >>> import os, tempfile
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.export import write_gltf_animation
    >>> tmp = tempfile.TemporaryDirectory()
    >>> c = qc.BSpline.interpolate([0, 1, 2], R.from_rotvec([[0, 0, 0], [0, 0, 1.5], [1, 0, 1.5]]))
    >>> out = os.path.join(tmp.name, "turn.glb")
    >>> lin = write_gltf_animation(out, c, "LINEAR")
    >>> cub = write_gltf_animation(out, c, "CUBICSPLINE")
    >>> lin.keys, cub.keys                  # keys each needs for 1e-4 rad
    (109, 9)
    >>> bool(lin.max_error <= 1e-4 and cub.max_error <= 1e-4)
    True

    A rigid motion animates translation and rotation on shared key times; an existing model's
    node can carry it (here the box of a file written first):

    >>> from quatcurve.export import box_mesh, write_glb
    >>> model = write_glb(os.path.join(tmp.name, "model.glb"), *box_mesh(), name="lid")
    >>> m = qc.RigidMotion.interpolate([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
    ...                                R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> moved = write_gltf_animation(os.path.join(tmp.name, "moved.glb"), m, target=(model, "lid"))
    >>> moved.name, [c.path for c in moved.channels]
    ('lid', ['translation', 'rotation'])
    >>> tmp.cleanup()
    """
    from ._convert import as_choice, as_real

    out = Path(path)
    if out.suffix.lower() not in (".gltf", ".glb"):
        raise ValueError(f"path must end in .gltf or .glb, got {out.name!r}")
    if _is_clip(source):
        return _write_clip(out, source, target, mesh, animation_name)
    interpolation = as_choice(interpolation, "interpolation", INTERPOLATIONS)
    tolerance = as_real(tolerance, "tolerance", 0.0, strict=True)
    if tolerance < MIN_TOLERANCE:
        raise ValueError(f"tolerance = {tolerance!r} is below what float32 rotation keys resolve "
                         f"(MIN_TOLERANCE = {MIN_TOLERANCE:g} rad)")
    src = _curve_source(source)
    cubic = interpolation == "CUBICSPLINE"
    a, b = src.domain
    shift = min(0.0, a)  # file time = curve time - shift (glTF times start at 0 or later)
    initial = _first_keys(src, shift, times, fps, max_step_deg)
    ends = src.evaluate(np.array([a, b]), False)
    scale, ptol = 1.0, None
    if "translation" in src.kinds:
        scale, norm = _position_scale(src, initial + shift)
        ptol = tolerance * scale if position_tolerance is None else as_real(position_tolerance, "position_tolerance",
                                                                              0.0, strict=True)
        if ptol < _F32_RELATIVE * norm:
            raise ValueError(f"position_tolerance = {ptol!r} is below what float32 keeps of coordinates up to {norm:.3g} "
                             f"(at least {_F32_RELATIVE * norm:.3g})")
    loops = {k: ends_agree(ends[k][0][0], ends[k][0][1], k, scale) for k in src.kinds}
    tolerances = None if times is not None else {"rotation": tolerance, "translation": ptol}
    keys = place_keys(src.evaluate, src.kinds, src.domain, initial, shift, cubic,
                      None if tolerances is None else {k: tolerances[k] for k in src.kinds},
                      MAX_ANIMATION_SAMPLES, loops, None if times is not None else src.corners)

    if target is None:
        w = GltfWriter.new(out.suffix.lower() == ".glb")
        m = _box_mesh(w, mesh, name)
        node = w.add("nodes", {"name": name, "mesh": m})
        w.doc["scenes"], w.doc["scene"] = [{"nodes": [node]}], 0
        node_name: Optional[str] = name
    else:
        model, ref = _target(target)
        if ref is None:
            raise ValueError("target: a curve or motion animates one node: give target=(model, node name or index)")
        w = _open_target(model, out)
        node = _node_index(w, ref, model)
        node_name = w.doc["nodes"][node].get("name")
    expected: Dict[int, np.ndarray] = {}
    t_acc = w.accessor(keys.times, minmax=True)
    expected[t_acc] = keys.times
    samplers, channels, written = [], [], []
    for kind in src.kinds:
        output = keys.output(kind)
        acc = w.accessor(output.reshape(-1, output.shape[-1]))
        expected[acc] = output.reshape(-1, output.shape[-1])
        channels.append({"sampler": len(samplers), "target": {"node": node, "path": kind}})
        samplers.append({"input": t_acc, "output": acc, "interpolation": interpolation})
        written.append(ExportedChannel(node, kind, interpolation, keys.times.copy(), _f32(output)))
    label = animation_name if animation_name is not None else f"{node_name or 'node'}_motion"
    w.add("animations", {"name": label, "samplers": samplers, "channels": channels})
    w.save(out)
    check_written(out, expected)
    return GltfExport(out, len(keys.times) * len(src.kinds), keys.max_error["rotation"],
                      keys.max_error.get("translation"), interpolation, tuple(written), node_name)


def _f32(a: np.ndarray) -> np.ndarray:
    return np.asarray(a, dtype=np.float32).astype(np.float64)


def _write_clip(out: Path, clip: Any, target: Any, mesh: Optional[Tuple[Any, Any]],
                animation_name: Optional[str]) -> GltfExport:
    chans = _clip_channels(clip)
    names = [None if n is None else str(n) for n in clip.nodes]
    if target is None:
        w = GltfWriter.new(out.suffix.lower() == ".glb")
        m = _box_mesh(w, mesh, "joint")
        parents = [-1 if p is None else int(p) for p in clip.parents]
        if len(parents) != len(names):
            raise ValueError(f"source: clip.parents has {len(parents)} entries for {len(names)} nodes")
        _check_forest(parents)
        for i, nm in enumerate(names):
            t, q, s = _rest_of(clip, i)
            node: Dict[str, Any] = {"mesh": m}
            if nm is not None:
                node["name"] = nm
            children = [j for j, p in enumerate(parents) if p == i]
            if children:
                node["children"] = children
            node.update(translation=[float(x) for x in t], rotation=[float(x) for x in q], scale=[float(x) for x in s])
            w.add("nodes", node)
        w.doc["scenes"], w.doc["scene"] = [{"nodes": [i for i, p in enumerate(parents) if p < 0]}], 0
        mapping = {i: i for i in range(len(names))}
    else:
        model, ref = _target(target)
        w = _open_target(model, out)
        if ref is None:
            mapping = {}
            for i, nm in enumerate(names):
                if any(c[0] == i for c in chans):
                    if nm is None:
                        raise ValueError(f"target: clip node {i} has no name to find in {model.name}: give a mapping")
                    mapping[i] = _node_index(w, nm, model)
        elif isinstance(ref, dict):
            mapping = {}
            for k, v in ref.items():
                i = names.index(k) if isinstance(k, str) and k in names else k
                if isinstance(i, str) or isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < len(names):
                    raise ValueError(f"target: {k!r} is not a node of the clip (its nodes: {names[:20]})")
                mapping[int(i)] = _node_index(w, v, model)
        else:
            raise TypeError(f"target: for a clip give target=model, or (model, {{clip node: model node}}), "
                            f"got nodes of type {type(ref).__name__}")
        chans = [c for c in chans if c[0] in mapping]
        if not chans:
            raise ValueError("target: none of the clip's animated nodes is mapped onto the model")
    start = min(float(c[3][0]) for c in chans)
    shift = min(0.0, start)
    expected: Dict[int, np.ndarray] = {}
    inputs: Dict[bytes, int] = {}
    samplers, channels, written = [], [], []
    worst = {"rotation": 0.0, "other": 0.0}
    for c, (node, kind, interp, t, v) in enumerate(chans):
        ft = _file_times(t, shift, f"source: clip.channels[{c}].times")
        key = ft.astype("<f4").tobytes()
        if key not in inputs:
            inputs[key] = w.accessor(ft, minmax=True)
            expected[inputs[key]] = ft
        flat = v.reshape(-1, v.shape[-1])
        acc = w.accessor(flat)
        expected[acc] = flat
        stored = _f32(v)
        worst["rotation" if kind == "rotation" else "other"] = max(
            worst["rotation" if kind == "rotation" else "other"], float(np.abs(stored - v).max(initial=0.0)))
        channels.append({"sampler": len(samplers), "target": {"node": mapping[node], "path": kind}})
        samplers.append({"input": inputs[key], "output": acc, "interpolation": interp})
        written.append(ExportedChannel(mapping[node], kind, interp, _f32(ft), stored))
    label = animation_name if animation_name is not None else (getattr(clip, "name", None) or "clip")
    w.add("animations", {"name": str(label), "samplers": samplers, "channels": channels})
    w.save(out)
    check_written(out, expected)
    first = w.doc["nodes"][written[0].node].get("name")
    interps = sorted({c.interpolation for c in written})
    return GltfExport(out, sum(len(c.times) for c in written), worst["rotation"], worst["other"],
                      interps[0] if len(interps) == 1 else "mixed", tuple(written), first)


def _check_forest(parents: Sequence[int]) -> None:
    n = len(parents)
    for i, p in enumerate(parents):
        if not -1 <= p < n or p == i:
            raise ValueError(f"source: clip.parents[{i}] = {p} is not another node's index or -1")
    for i in range(n):  # every chain reaches a root within n steps
        j, steps = i, 0
        while parents[j] >= 0:
            j, steps = parents[j], steps + 1
            if steps > n:
                raise ValueError(f"source: clip.parents has a cycle through node {i}")
