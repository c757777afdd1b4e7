"""Animation clips: the node channels of a glTF 2.0 animation, evaluated exactly as the glTF
specification does (Appendix C), with rates, and the local and world poses of every node at once.

:class:`AnimationClip` reads a ``.gltf``/``.glb`` file (:meth:`AnimationClip.read`) or is built from
channels (:meth:`AnimationClip.from_channels`). The samplers (glTF 2.0 Appendix C), with keys
``t_1 < … < t_n``, ``t_d = t_{k+1} − t_k`` and ``u = (t − t_k)/t_d`` on ``t_k ≤ t < t_{k+1}``:

- ``STEP``: ``v = v_k``;
- ``LINEAR``: ``v = (1 − u) v_k + u v_{k+1}``; rotations by the spec's slerp,
  ``q = sin(a(1 − u))/sin a · v_k + s sin(a u)/sin a · v_{k+1}`` with ``a = arccos|v_k·v_{k+1}|``
  and ``s = sign(v_k·v_{k+1})``: the short way. A negative dot product turns towards ``−v_{k+1}``
  (the same rotation), so a ``q``/``−q`` pair holds still and keys more than 180° apart turn the
  other way round;
- ``CUBICSPLINE`` (per key in-tangent ``a_k``, value ``v_k``, out-tangent ``b_k``):
  ``v = (2u³−3u²+1) v_k + t_d(u³−2u²+u) b_k + (−2u³+3u²) v_{k+1} + t_d(u³−u²) a_{k+1}``,
  rotations normalised after.

A key's own value is used at its time; before the first key and after the last a channel holds
its end value (the spec's clamping), so a clip is defined at every time. Properties without a
channel hold the node's rest value. The evaluation of all nodes runs in the Rust core
(``quatcurve::clip``).

>>> import numpy as np, quatcurve as qc
>>> turn = qc.ClipChannel(0, "rotation", "LINEAR", np.array([0.0, 2.0]),
...                       np.array([[0, 0, 0, 1], [0, 0, np.sin(np.pi / 4), np.cos(np.pi / 4)]]))
>>> lift = qc.ClipChannel(1, "translation", "STEP", np.array([1.0]), np.array([[1.0, 0, 0]]))
>>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], None, [turn, lift])
>>> clip.local_rotation(1.0, "arm").as_rotvec().round(6).tolist()   # half of 90° about z
[0.0, 0.0, 0.785398]
>>> clip.local_rotation(1.0, "arm", order=1).round(6).tolist()      # body rate, rad/s
[0.0, 0.0, 0.785398]
>>> pos, rot = clip.world_poses([0.0, 2.0])
>>> pos[:, 1].round(6).tolist()   # the hand, 1 along the arm's x, which turns to y
[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, List, NamedTuple, Optional, Sequence, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from . import _native
from ._convert import _numeric, as_choice, as_count, as_eval_times, as_order, as_times, frozen, reindex_t_error
from ._gltf_read import INTERPOLATIONS, TRS_PATHS, GltfDocument, _animation, _hierarchy

__all__ = ["AnimationClip", "ClipChannel", "RestTransform"]

PathLike = Union[str, Path]
NodeRef = Union[int, str]


class ClipChannel(NamedTuple):
    """One animated property of one node, as glTF stores it.

    ``node``: node index; ``path``: ``'translation'``, ``'rotation'`` or ``'scale'``;
    ``interpolation``: ``'STEP'``, ``'LINEAR'`` or ``'CUBICSPLINE'``; ``times`` (k,) strictly
    increasing (seconds); ``values`` (k, w), or for ``CUBICSPLINE`` (k, 3, w) = [in-tangent, value,
    out-tangent] per key (tangents per second), w = 4 for rotations (scalar-last x, y, z, w) and 3
    otherwise.
    """

    node: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray


class RestTransform(NamedTuple):
    """A node's rest transform ``T·R·S``: ``translation`` (3,), ``rotation`` (4,) scalar-last,
    ``scale`` (3,)."""

    translation: np.ndarray
    rotation: np.ndarray
    scale: np.ndarray


_IDENTITY_REST = np.array([0.0, 0, 0, 0, 0, 0, 1, 1, 1, 1])
_PARENT_INDEX = re.compile(r"^parents\[(\d+)\]")


def _read_only(a: np.ndarray) -> np.ndarray:
    """``a`` (an array the reader made, nobody else holds) made read-only, without a copy."""
    a.setflags(write=False)
    return a


def _rest_rows(rest: Any, n: int) -> np.ndarray:
    """``rest`` (``None`` or n triples ``(translation, rotation, scale)``) as rows (n, 10)."""
    rows = np.tile(_IDENTITY_REST, (n, 1))
    if rest is None:
        return rows
    if isinstance(rest, (str, bytes)) or not isinstance(rest, Sequence):
        raise TypeError(f"rest must be None or a sequence of (translation, rotation, scale), got {type(rest).__name__}")
    if len(rest) != n:
        raise ValueError(f"rest has {len(rest)} entries, nodes has {n}")
    for i, r in enumerate(rest):
        if isinstance(r, (str, bytes)) or not isinstance(r, Sequence) or len(r) != 3:
            raise ValueError(f"rest[{i}] must be (translation, rotation, scale)")
        for (name, width, lo), v in zip((("translation", 3, 0), ("rotation", 4, 3), ("scale", 3, 7)), r):
            a = np.atleast_1d(v.as_quat()) if isinstance(v, Rotation) else _numeric(v, f"rest[{i}].{name}")
            if a.shape != (width,):
                raise ValueError(f"rest[{i}].{name} must have shape ({width},), got {a.shape}")
            rows[i, lo:lo + width] = a
    return rows


def _channel(c: int, ch: Any, n: int) -> ClipChannel:
    """``ch`` (a :class:`ClipChannel` or a 5-tuple) converted and shape-checked; values are the core's."""
    if isinstance(ch, (str, bytes)) or not isinstance(ch, Sequence) or len(ch) != 5:
        raise TypeError(f"channels[{c}] must be a ClipChannel (node, path, interpolation, times, values)")
    node, path, interp, times, values = ch
    node = as_count(node, f"channels[{c}].node")
    if node >= n:
        raise ValueError(f"channels[{c}].node = {node} is not a node index (there are {n} nodes)")
    path = as_choice(path, f"channels[{c}].path", TRS_PATHS)
    interp = as_choice(interp, f"channels[{c}].interpolation", INTERPOLATIONS)
    times = as_times(times, f"channels[{c}].times")
    values = _numeric(values, f"channels[{c}].values")
    w = 4 if path == "rotation" else 3
    shape = (len(times), 3, w) if interp == "CUBICSPLINE" else (len(times), w)
    if values.shape != shape:
        what = "(k, 3, w): in-tangent, value, out-tangent per key" if interp == "CUBICSPLINE" else "(k, w)"
        raise ValueError(f"channels[{c}].values must have shape {what} = {shape} for {len(times)} {interp} "
                         f"{path} keys, got {values.shape}")
    return ClipChannel(node, path, interp, frozen(times), frozen(values))


class AnimationClip:
    """The channels of one animation over the nodes of a glTF file (or given ones), evaluated as
    the glTF 2.0 specification does (see the module doc).

    Attributes: ``nodes`` (names in file order; unnamed nodes are ``'node7'`` after their index),
    ``parents`` (int64 array, −1 for roots), ``domain`` (earliest first key, latest last key, in
    seconds; glTF plays an animation from ``t = 0`` and every time is valid, clamped),
    ``channels`` (:class:`ClipChannel` list as stored), ``rest`` (:class:`RestTransform` per node),
    ``name`` (the animation's name or ``None``).

    A node is named by its index or its name (a name two nodes share is refused: use the index).
    Times ``t`` are a scalar or an array of any shape ``S``; results have shape ``S + (...)``.
    """

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        raise TypeError("use AnimationClip.read(path) or AnimationClip.from_channels(nodes, parents, rest, channels)")

    @classmethod
    def _new(cls, native: Any, nodes: List[str], rest: np.ndarray, channels: List[ClipChannel], name: Optional[str]) -> "AnimationClip":
        self = object.__new__(cls)
        self._native = native
        self._nodes = list(nodes)
        self._parents = frozen(np.asarray(native.parents(), dtype=np.int64))
        self._rest = frozen(rest)
        self._channels = channels
        self.name = name
        return self

    # -- construction --------------------------------------------------------------------------
    @classmethod
    def from_channels(cls, nodes: Sequence[str], parents: Any, rest: Any, channels: Sequence[Any],
                      name: Optional[str] = None) -> "AnimationClip":
        """A clip of the nodes ``nodes`` (names), with ``parents`` (−1 for a root), ``rest`` (``None``:
        identity for every node, or per node ``(translation (3,), rotation (4,) scalar-last, scale
        (3,))``) and ``channels`` (:class:`ClipChannel` or 5-tuples; at most one per node and path).

        Raises ``ValueError`` naming the argument and the first offending index: a parent that is
        not a node or a cycle (``parents[i]``), non-finite rest values or a zero rest rotation
        (``rest[i]``), a channel's times empty, not finite or not strictly increasing, values of the
        wrong shape, not finite, or a zero rotation key (``channels[c]``), two channels for one
        node and path.
        """
        if isinstance(nodes, (str, bytes)) or not isinstance(nodes, Sequence):
            raise TypeError(f"nodes must be a sequence of names, got {type(nodes).__name__}")
        names = list(nodes)
        for i, s in enumerate(names):
            if not isinstance(s, str):
                raise TypeError(f"nodes[{i}] must be a str (a node name), got {type(s).__name__}")
        n = len(names)
        par = np.asarray(parents)
        if par.dtype.kind not in "iu" or par.ndim != 1:
            raise TypeError(f"parents must be a 1-D integer array (-1 for a root), got dtype {par.dtype} shape {par.shape}")
        if len(par) != n:
            raise ValueError(f"parents has {len(par)} entries, nodes has {n}")
        if par.dtype.kind == "u" and (par > np.iinfo(np.int64).max).any():
            raise ValueError(f"parents[{int(np.argmax(par > np.iinfo(np.int64).max))}] is not a node index")
        rows = _rest_rows(rest, n)
        if isinstance(channels, (str, bytes)) or not isinstance(channels, Sequence):
            raise TypeError(f"channels must be a sequence of ClipChannel, got {type(channels).__name__}")
        chans = [_channel(c, ch, n) for c, ch in enumerate(channels)]
        natives = []
        for c, ch in enumerate(chans):
            try:
                natives.append(_native.clip_channel(ch.node, ch.path, ch.interpolation, ch.times, ch.values))
            except ValueError as e:
                raise ValueError(f"channels[{c}].{e}") from None
        native = _native.clip_new(np.ascontiguousarray(par, dtype=np.int64), rows, natives)
        return cls._new(native, names, rows, chans, name)

    @classmethod
    def read(cls, path: PathLike, animation: int = 0) -> "AnimationClip":
        """Animation ``animation`` of a ``.gltf`` or ``.glb`` file with every node of the file (its
        name, parent and rest transform, from TRS or a decomposed ``matrix``).

        Files are untrusted: buffer URIs resolve only inside the file's folder, every size and
        index is checked against what is present (see :mod:`quatcurve._gltf_read`), and every
        failure is a ``ValueError`` naming the file and the JSON path
        (``animations[0].samplers[2].input: times must be strictly increasing: times[3] <= times[2]``).
        Channels of morph ``weights`` are skipped. Rotation key values must have a norm within 1e-2
        of 1.
        """
        doc = GltfDocument(path)
        names, parents, rows = _hierarchy(doc)
        name, found = _animation(doc, animation)
        natives, chans = [], []
        for ch in found:
            try:
                natives.append(_native.clip_channel(ch.node, ch.path, ch.interpolation, ch.times, ch.values))
            except ValueError as e:  # the core names times (the input) or values (the output)
                field = "output" if str(e).startswith("values") else "input"
                raise doc.error(f"{ch.sampler}.{field}: {e}") from None
            chans.append(ClipChannel(ch.node, ch.path, ch.interpolation, _read_only(ch.times), _read_only(ch.values)))
        try:
            native = _native.clip_new(parents, rows, natives)
        except ValueError as e:
            m = _PARENT_INDEX.match(str(e))
            if m is None:
                raise doc.error(str(e)) from None
            raise doc.error(f"nodes[{m.group(1)}] is its own ancestor (the nodes' children form a cycle)") from None
        return cls._new(native, names, rows, chans, name)

    def __reduce__(self):
        return (_from_state, (self._nodes, self._parents, self.rest, self._channels, self.name))

    # -- description ---------------------------------------------------------------------------
    @property
    def nodes(self) -> List[str]:
        """Node names in file order (``'node7'`` for an unnamed node 7)."""
        return list(self._nodes)

    @property
    def parents(self) -> np.ndarray:
        """Parent of each node (int64, −1 for roots; read-only)."""
        return self._parents

    @property
    def domain(self) -> Tuple[float, float]:
        """``(earliest first key, latest last key)`` over the channels, seconds."""
        return self._native.domain()

    @property
    def channels(self) -> List[ClipChannel]:
        """The channels as stored (read-only arrays)."""
        return list(self._channels)

    @property
    def rest(self) -> List[RestTransform]:
        """Each node's rest transform (read-only arrays; the rotation as given, not normalised)."""
        r = self._rest
        return [RestTransform(r[i, :3], r[i, 3:7], r[i, 7:]) for i in range(len(self._nodes))]

    def node_index(self, node: NodeRef) -> int:
        """The index of ``node`` (an index or a unique name)."""
        n = len(self._nodes)
        if isinstance(node, str):
            hits = [i for i, s in enumerate(self._nodes) if s == node]
            if not hits:
                raise ValueError(f"node = {node!r} is not a node of the clip (nodes: {self._nodes[:20]}"
                                 f"{' ...' if n > 20 else ''})")
            if len(hits) > 1:
                raise ValueError(f"node = {node!r} names nodes {hits}: give the index")
            return hits[0]
        if isinstance(node, bool) or not isinstance(node, (int, np.integer)):
            raise TypeError(f"node must be a node index or name, got {type(node).__name__}")
        if not 0 <= node < n:
            raise ValueError(f"node = {node} is not a node index (there are {n} nodes)")
        return int(node)

    def __repr__(self) -> str:
        a, b = self.domain
        return (f"AnimationClip({self.name!r}, {len(self._nodes)} nodes, {len(self._channels)} channels, "
                f"domain [{a:g}, {b:g}] s)")

    # -- evaluation ----------------------------------------------------------------------------
    def _call(self, t: Any, f: Any, *args: Any) -> Tuple[Any, Tuple[int, ...]]:
        arr, _ = as_eval_times(t, allow_empty=True)
        try:
            return f(arr.reshape(-1), *args), arr.shape
        except ValueError as e:
            raise reindex_t_error(e, arr.shape) from None

    def _sample(self, t: Any, node: NodeRef, path: str, order: Any) -> Tuple[np.ndarray, Tuple[int, ...]]:
        j, order = self.node_index(node), as_order(order)
        out, shape = self._call(t, lambda ts: self._native.sample(j, path, ts, order))
        return out.reshape(shape + out.shape[1:]), shape

    def local_rotation(self, t: Any, node: NodeRef, order: int = 0) -> Any:
        """The local rotation of ``node`` at ``t`` (a ``Rotation``), or for ``order`` 1 or 2 the
        physical body angular velocity Ω = 2 q⁻¹ q′ (rad/s) or acceleration Ω̇ (rad/s²), shape
        ``S + (3,)``, exact: ``LINEAR`` rotates at ``2 log(v_k⁻¹ s v_{k+1}) / t_d``, ``CUBICSPLINE``
        with ``q = p/|p|`` at ``Ω = 2 vec(p̄ p′)/|p|²``; ``STEP`` and the clamped ends have zero
        rates; on a key the rate of the segment starting there (at the last key, of the last one).
        """
        out, _ = self._sample(t, node, "rotation", order)
        return Rotation.from_quat(out) if as_order(order) == 0 else out

    def local_translation(self, t: Any, node: NodeRef, order: int = 0) -> np.ndarray:
        """The local translation of ``node`` at ``t`` (``S + (3,)``), or its ``order``-th time
        derivative (1: velocity, 2: acceleration), as :meth:`local_rotation` says for rates."""
        return self._sample(t, node, "translation", order)[0]

    def local_scale(self, t: Any, node: NodeRef, order: int = 0) -> np.ndarray:
        """The local scale of ``node`` at ``t`` (``S + (3,)``), or its ``order``-th time derivative."""
        return self._sample(t, node, "scale", order)[0]

    def local_poses(self, t: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Local ``(translations S + (nodes, 3), rotations S + (nodes, 4) scalar-last, scales S +
        (nodes, 3))`` of every node at once, in node order."""
        out, shape = self._call(t, self._native.local)
        return tuple(a.reshape(shape + a.shape[1:]) for a in out)  # type: ignore[return-value]

    def world_poses(self, t: Any) -> Tuple[np.ndarray, np.ndarray]:
        """World ``(positions S + (nodes, 3), rotations S + (nodes, 4) scalar-last)`` of every node,
        in node order: ``W = W_parent · T·R·S`` down the hierarchy.

        Positions are exact for any scales: ``p = p_parent + A_parent t_local`` with the parent's
        world linear part ``A`` (its rotations and scales). Rotations are ``q_parent q_local``: the
        world rotation when the ancestors' scales are uniform. With a non-uniform ancestor scale the
        world matrix has shear and no rotation factor; the rotation returned is then still the
        product of the local rotations (what engines report), and :meth:`world_matrices` gives the
        exact transform.
        """
        out, shape = self._call(t, self._native.world, False)
        return tuple(a.reshape(shape + a.shape[1:]) for a in out)  # type: ignore[return-value]

    def world_matrices(self, t: Any) -> np.ndarray:
        """World transforms ``W = W_parent · T·R·S`` of every node as 4×4 matrices,
        ``S + (nodes, 4, 4)`` (column vectors: ``W[..., :3, 3]`` is the position)."""
        out, shape = self._call(t, self._native.world, True)
        return out[0].reshape(shape + out[0].shape[1:])


def _from_state(nodes: List[str], parents: np.ndarray, rest: List[RestTransform], channels: List[ClipChannel],
                name: Optional[str]) -> AnimationClip:
    """Unpickling: the clip rebuilt from what it was built from."""
    return AnimationClip.from_channels(nodes, parents, rest, channels, name)
