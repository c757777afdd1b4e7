r"""Animation clips: the node channels of a glTF 2.0 animation, evaluated as the specification does.

Every channel is evaluated exactly as glTF 2.0 specifies (Appendix C), with exact rates, and
the local and world poses of every node at once. :class:`AnimationClip` (also
``quatcurve.AnimationClip``) reads a ``.gltf``/``.glb`` file (:meth:`AnimationClip.read`) or is
built from :class:`ClipChannel` lists (:meth:`AnimationClip.from_channels`);
:func:`quatcurve.export.write_gltf_animation` writes one back. Quaternions are scalar-last
``(x, y, z, w)``, times in seconds.

The samplers, with keys :math:`t_1 < \dots < t_n`, :math:`t_d = t_{k+1} - t_k` and
:math:`u = (t - t_k)/t_d` on :math:`t_k \le t < t_{k+1}`:

- ``STEP``: :math:`v = v_k`;
- ``LINEAR``: :math:`v = (1 - u)\,v_k + u\,v_{k+1}`; rotations by the spec's slerp

  .. math::

     q = \frac{\sin(a(1 - u))}{\sin a}\,v_k + s\,\frac{\sin(a u)}{\sin a}\,v_{k+1}

  with :math:`a = \arccos|v_k \cdot v_{k+1}|` and :math:`s = \operatorname{sign}(v_k \cdot
  v_{k+1})`: the short way. A negative dot product turns towards :math:`-v_{k+1}` (the same rotation),
  so a :math:`q`/:math:`-q` pair holds still and keys more than 180° apart turn the other way
  round;
- ``CUBICSPLINE`` (per key in-tangent :math:`a_k`, value :math:`v_k`, out-tangent :math:`b_k`,
  tangents per second):

  .. math::

     v = (2u^3 - 3u^2 + 1)\,v_k + t_d(u^3 - 2u^2 + u)\,b_k + (-2u^3 + 3u^2)\,v_{k+1}
         + t_d(u^3 - u^2)\,a_{k+1},

  rotations normalised after.

A key's own value is used at its time; before the first key and after the last a channel holds
its end value (the spec's clamping), so a clip is defined at every time. Properties without a
channel hold the node's rest value. The evaluation of all nodes runs in the Rust core
(``quatcurve::clip``).

>>> import numpy as np, quatcurve as qc
>>> s = np.sqrt(0.5)
>>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0], [[0, 0, 0, 1], [0, 0, s, s]])
>>> lift = qc.ClipChannel(1, "translation", "STEP", [1.0], [[1.0, 0, 0]])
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

    A named tuple; :meth:`AnimationClip.from_channels` takes these (or plain 5-tuples) and
    :attr:`AnimationClip.channels` returns them.

    Parameters
    ----------
    node : int
        The index of the animated node.
    path : {"translation", "rotation", "scale"}
        The animated property of the node's local transform ``T·R·S``.
    interpolation : {"STEP", "LINEAR", "CUBICSPLINE"}
        How values between keys are made (the formulas: :mod:`quatcurve.clip`).
    times : array_like, shape (k,)
        Key times (s), finite and strictly increasing.
    values : array_like, shape (k, w) or (k, 3, w)
        Key values, w = 4 for rotations (quaternions, scalar-last ``x, y, z, w``, non-zero) and
        3 otherwise; for ``CUBICSPLINE`` (k, 3, w), ``[in-tangent, value, out-tangent]`` per key
        (tangents per second).

    See Also
    --------
    AnimationClip.from_channels : A clip from channels.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> up = qc.ClipChannel(0, "translation", "LINEAR", [0.0, 1.0], [[0, 0, 0], [0, 0, 2.0]])
    >>> clip = qc.AnimationClip.from_channels(["box"], [-1], None, [up])
    >>> clip.local_translation(0.25, "box").tolist(), clip.channels[0].times.tolist()
    ([0.0, 0.0, 0.5], [0.0, 1.0])
    """

    node: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray


class RestTransform(NamedTuple):
    """A node's rest transform ``T·R·S``, held when no channel animates a property.

    A named tuple, as :attr:`AnimationClip.rest` returns them.

    Parameters
    ----------
    translation : ndarray, shape (3,)
        Local translation ``T``.
    rotation : ndarray, shape (4,)
        Local rotation ``R``, a quaternion, scalar-last (as given, not normalised).
    scale : ndarray, shape (3,)
        Local scale ``S`` per axis.

    See Also
    --------
    AnimationClip.from_channels : Takes rest transforms as ``(translation, rotation, scale)``.

    Examples
    --------
    >>> import numpy as np, quatcurve as qc
    >>> up = qc.ClipChannel(0, "translation", "LINEAR", [0.0, 1.0], [[0, 0, 0], [0, 0, 2.0]])
    >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]), ([1, 0, 0], [0, 0, 0, 1], [2, 2, 2])]
    >>> clip = qc.AnimationClip.from_channels(["box", "lid"], [-1, 0], rest, [up])
    >>> clip.rest[1].translation.tolist(), clip.rest[1].scale.tolist()
    ([1.0, 0.0, 0.0], [2.0, 2.0, 2.0])
    """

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
    """The channels of one animation over a hierarchy of nodes, evaluated as glTF 2.0 does.

    A clip holds the nodes of a glTF file (or given ones) with their parents and rest
    transforms, and the channels of one animation. It evaluates every channel exactly as the
    glTF 2.0 specification does (Appendix C; the formulas: :mod:`quatcurve.clip`), with exact
    rates, and composes the local poses into world poses down the hierarchy, in the Rust core.

    Build one with :meth:`read` (a ``.gltf``/``.glb`` file) or :meth:`from_channels`; the
    constructor itself is not for use. A node is named by its index or its name (a name two
    nodes share is refused: use the index). Times ``t`` are a scalar or an array of any shape
    ``S`` (s; every time is valid: before the first key and after the last a channel holds its
    end value); results have shape ``S + (...)``. Clips pickle.

    Parameters
    ----------
    *args, **kwargs
        Not accepted: construct with :meth:`read` or :meth:`from_channels`.

    Attributes
    ----------
    name : str or None
        The animation's name.

    Raises
    ------
    TypeError
        Always, from the constructor.

    See Also
    --------
    quatcurve.export.write_gltf_animation : Write a clip to a glTF file.
    quatcurve.export.read_gltf_animation : The keyframes of one node only.

    Examples
    --------
    An arm turning 90° about z over 2 s, and a hand one unit along it:

    >>> import numpy as np, quatcurve as qc
    >>> s = np.sqrt(0.5)
    >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
    ...                       [[0, 0, 0, 1], [0, 0, s, s]])
    >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
    ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
    >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn], name="wave")
    >>> clip
    AnimationClip('wave', 2 nodes, 1 channels, domain [0, 2] s)
    >>> positions, quats = clip.world_poses([0.0, 1.0, 2.0])
    >>> positions[:, 1].round(6).tolist()     # the hand swings from x to y
    [[1.0, 0.0, 0.0], [0.707107, 0.707107, 0.0], [0.0, 1.0, 0.0]]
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
        """Build a clip from nodes, their hierarchy and rest transforms, and channels.

        Parameters
        ----------
        nodes : sequence of str
            The node names, in node order (names may repeat; such nodes are then named by index).
        parents : array_like of int, shape (n,)
            The parent index of each node, −1 for a root; the hierarchy must be a forest.
        rest : sequence of tuple or None
            ``None``: the identity for every node; else per node a tuple ``(translation,
            rotation, scale)``: translation (3,), rotation (4,) scalar-last (or a ``Rotation``),
            scale (3,), finite, the rotation non-zero (kept as given, not normalised).
        channels : sequence of ClipChannel
            At least one; :class:`ClipChannel` or 5-tuples ``(node, path, interpolation,
            times, values)``, at most one per node and path.
        name : str, optional
            The animation's name.

        Returns
        -------
        AnimationClip
            The clip (its arrays are read-only copies).

        Raises
        ------
        ValueError
            Naming the argument and the first offending index:

            - `parents` of another length than `nodes`, a parent that is not a node, or a cycle
              (``parents[i]``);
            - a rest entry that is not ``(translation, rotation, scale)``, of the wrong shape,
              not finite or with a zero rotation (``rest[i]``);
            - no channels; a channel whose node is not a node, whose path or interpolation is
              not one of the choices, whose times are empty, not finite or not strictly
              increasing, or whose values have the wrong shape, are not finite or hold a zero
              rotation key (``channels[c]``); two channels for one node and path.
        TypeError
            If `nodes` is not a sequence of str, `parents` is not a 1-D integer array, or a
            channel is not a 5-tuple.

        See Also
        --------
        read : A clip from a glTF file.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> up = qc.ClipChannel(0, "translation", "STEP", [0.0, 1.0], [[0, 0, 0], [0, 0, 1.0]])
        >>> clip = qc.AnimationClip.from_channels(["a", "b"], [-1, 0], None, [up])
        >>> clip.local_translation([0.5, 1.0, 5.0], "a")[:, 2].tolist()   # STEP, then held
        [0.0, 1.0, 1.0]

        A node that is its own ancestor is refused, naming it:

        >>> qc.AnimationClip.from_channels(["a", "b"], [1, 0], None, [up])
        Traceback (most recent call last):
        ...
        ValueError: parents[0]: the parents form a cycle through this node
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
        """Read one animation of a ``.gltf`` or ``.glb`` file, with every node of the file.

        Every node of the file is a node of the clip: its name (``'node7'`` for an unnamed node
        7), its parent and its rest transform (from ``translation``/``rotation``/``scale``, or a
        ``matrix`` decomposed into them; it must have no shear). Channels of morph ``weights``
        (and ``pointer``) are skipped. Rotation key values must have a norm within 1e-2 of 1.

        The file is untrusted: every size, offset and index it declares is checked against what
        is present before anything is allocated; buffer URIs resolve only inside the file's
        folder (``data:`` URIs or relative paths without ``..``; no absolute path, no other
        scheme, never the network); float values must be finite.

        Parameters
        ----------
        path : str or pathlib.Path
            A ``.gltf`` or ``.glb`` file.
        animation : int, optional
            The index of the animation in the file's ``animations`` (default 0).

        Returns
        -------
        AnimationClip
            The clip, named after the animation (``None`` if it has no name).

        Raises
        ------
        ValueError
            If the file cannot be read or is damaged, or `animation` is not an index into its
            animations; the message names the file and the JSON path, such as
            ``animations[0].samplers[2].input: times must be strictly increasing: times[3] <=
            times[2]``.

        See Also
        --------
        quatcurve.export.write_gltf_animation : Write a clip.

        Examples
        --------
        >>> import os, tempfile
        >>> import numpy as np, quatcurve as qc
        >>> from quatcurve.export import write_gltf_animation
        >>> tmp = tempfile.TemporaryDirectory()
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], None, [turn], name="wave")
        >>> out = write_gltf_animation(os.path.join(tmp.name, "wave.glb"), clip)
        >>> back = qc.AnimationClip.read(out.path)
        >>> back, back.nodes, back.parents.tolist()
        (AnimationClip('wave', 2 nodes, 1 channels, domain [0, 2] s), ['arm', 'hand'], [-1, 0])
        >>> round(float(back.local_rotation(1.0, "arm").magnitude()), 6)   # half of 90°, rad
        0.785398
        >>> tmp.cleanup()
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
        """Node names in node order (``'node7'`` for an unnamed node 7 of a file).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.nodes
        ['arm', 'hand']
        """
        return list(self._nodes)

    @property
    def parents(self) -> np.ndarray:
        """The parent index of each node (int64, −1 for roots; read-only).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.parents.tolist()
        [-1, 0]
        """
        return self._parents

    @property
    def domain(self) -> Tuple[float, float]:
        """``(earliest first key, latest last key)`` over the channels (s).

        glTF plays an animation from ``t = 0``; the clip is defined at every time (clamped).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.domain
        (0.0, 2.0)
        """
        return self._native.domain()

    @property
    def channels(self) -> List[ClipChannel]:
        """The channels as stored, a list of :class:`ClipChannel` (read-only arrays).

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> [(c.node, c.path, c.interpolation, len(c.times)) for c in clip.channels]
        [(0, 'rotation', 'LINEAR', 2)]
        """
        return list(self._channels)

    @property
    def rest(self) -> List[RestTransform]:
        """Each node's rest transform, a list of :class:`RestTransform` (read-only arrays).

        The rotation is as given, not normalised.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.rest[1].translation.tolist()
        [1.0, 0.0, 0.0]
        """
        r = self._rest
        return [RestTransform(r[i, :3], r[i, 3:7], r[i, 7:]) for i in range(len(self._nodes))]

    def node_index(self, node: NodeRef) -> int:
        """The index of a node given by index or name.

        Parameters
        ----------
        node : int or str
            A node index, or a name only one node has.

        Returns
        -------
        int
            The node's index.

        Raises
        ------
        ValueError
            If `node` is not a node's name, names several nodes, or is not an index.
        TypeError
            If `node` is neither an int nor a str.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.node_index("hand"), clip.node_index(0)
        (1, 0)
        >>> clip.node_index("leg")
        Traceback (most recent call last):
        ...
        ValueError: node = 'leg' is not a node of the clip (nodes: ['arm', 'hand'])
        """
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
        """The local rotation of a node, or its body angular velocity or acceleration.

        The rotation is relative to the node's parent (its ``R`` in ``T·R·S``), as the glTF
        specification interpolates it, or its rest rotation without a rotation channel. The
        rates are exact and physical, in the node's local (body) frame: ``LINEAR`` (slerp)
        rotates at the constant ``Ω = 2 log(v_k⁻¹ s v_{k+1}) / t_d``; ``CUBICSPLINE`` with
        ``q = p/|p|`` at ``Ω = 2 vec(p̄ p′)/|p|²``; ``STEP`` and the clamped ends have zero
        rates. On a key the rate is that of the segment starting there (at the last key, of the
        last segment).

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.
        node : int or str
            The node, by index or unique name.
        order : {0, 1, 2}, optional
            0 (default): the rotation; 1: the body angular velocity ``Ω = 2 q⁻¹ q′`` (rad/s);
            2: the body angular acceleration ``Ω̇`` (rad/s²).

        Returns
        -------
        scipy.spatial.transform.Rotation or ndarray
            For order 0 a ``Rotation`` of shape ``S``; else an array of shape ``S + (3,)``.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`), `node` is
            not a node (or names several), or `order` is not 0, 1 or 2.
        TypeError
            If `node` is neither an int nor a str.

        See Also
        --------
        world_poses : Every node's world rotation.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.local_rotation(1.0, "arm").as_rotvec().round(6).tolist()   # half of 90° about z
        [0.0, 0.0, 0.785398]
        >>> clip.local_rotation([1.0, 3.0], "arm", order=1).round(6).tolist()   # rad/s; held after the end
        [[0.0, 0.0, 0.785398], [0.0, 0.0, 0.0]]
        """
        out, _ = self._sample(t, node, "rotation", order)
        return Rotation.from_quat(out) if as_order(order) == 0 else out

    def local_translation(self, t: Any, node: NodeRef, order: int = 0) -> np.ndarray:
        """The local translation of a node, or its velocity or acceleration.

        The translation is in the parent's frame (the ``T`` in ``T·R·S``), or the rest
        translation without a translation channel. Rates are exact, with the conventions of
        :meth:`local_rotation` (zero for ``STEP`` and at the clamped ends; on a key, of the
        segment starting there).

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.
        node : int or str
            The node, by index or unique name.
        order : {0, 1, 2}, optional
            0 (default): the translation; 1: its velocity (per second); 2: its acceleration
            (per second squared).

        Returns
        -------
        ndarray, shape ``S + (3,)``
            The translation or its derivative.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`), `node` is
            not a node (or names several), or `order` is not 0, 1 or 2.
        TypeError
            If `node` is neither an int nor a str.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.local_translation([0.0, 2.0], "hand").tolist()   # not animated: the rest value
        [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
        >>> lift = qc.ClipChannel(0, "translation", "LINEAR", [0.0, 2.0], [[0, 0, 0], [0, 0, 3.0]])
        >>> lifted = qc.AnimationClip.from_channels(["box"], [-1], None, [lift])
        >>> lifted.local_translation(0.5, 0, order=1).tolist()   # 1.5 per second up z
        [0.0, 0.0, 1.5]
        """
        return self._sample(t, node, "translation", order)[0]

    def local_scale(self, t: Any, node: NodeRef, order: int = 0) -> np.ndarray:
        """The local scale of a node, or its first or second time derivative.

        The scale per axis (the ``S`` in ``T·R·S``), or the rest scale without a scale channel;
        rates as :meth:`local_translation`.

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.
        node : int or str
            The node, by index or unique name.
        order : {0, 1, 2}, optional
            0 (default): the scale; 1 or 2: its first or second time derivative.

        Returns
        -------
        ndarray, shape ``S + (3,)``
            The scale or its derivative.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`), `node` is
            not a node (or names several), or `order` is not 0, 1 or 2.
        TypeError
            If `node` is neither an int nor a str.

        Examples
        --------
        >>> import quatcurve as qc
        >>> grow = qc.ClipChannel(0, "scale", "LINEAR", [0.0, 1.0], [[1, 1, 1], [2, 2, 2.0]])
        >>> clip = qc.AnimationClip.from_channels(["box"], [-1], None, [grow])
        >>> clip.local_scale(0.5, "box").tolist(), clip.local_scale(0.5, "box", order=1).tolist()
        ([1.5, 1.5, 1.5], [1.0, 1.0, 1.0])
        """
        return self._sample(t, node, "scale", order)[0]

    def local_poses(self, t: Any) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The local translation, rotation and scale of every node at once.

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.

        Returns
        -------
        translations : ndarray, shape ``S + (nodes, 3)``
            Local translations, in node order.
        rotations : ndarray, shape ``S + (nodes, 4)``
            Local rotations as quaternions, scalar-last.
        scales : ndarray, shape ``S + (nodes, 3)``
            Local scales.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`).

        See Also
        --------
        world_poses : The poses composed down the hierarchy.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> translations, rotations, scales = clip.local_poses([0.0, 1.0, 2.0])
        >>> translations.shape, rotations.shape
        ((3, 2, 3), (3, 2, 4))
        >>> rotations[1].round(6).tolist()   # at t = 1: the arm half-way, the hand at rest
        [[0.0, 0.0, 0.382683, 0.92388], [0.0, 0.0, 0.0, 1.0]]
        """
        out, shape = self._call(t, self._native.local)
        return tuple(a.reshape(shape + a.shape[1:]) for a in out)  # type: ignore[return-value]

    def world_poses(self, t: Any) -> Tuple[np.ndarray, np.ndarray]:
        """The world position and rotation of every node, composed down the hierarchy.

        The world transform is ``W = W_parent · T·R·S``. Positions are exact for any scales:
        ``p = p_parent + A_parent t_local`` with the parent's world linear part ``A`` (its
        rotations and scales). Rotations are ``q_parent q_local``: the world rotation when the
        ancestors' scales are uniform. With a non-uniform ancestor scale the world matrix has
        shear and no rotation factor; the rotation returned is then still the product of the
        local rotations (what engines report), and :meth:`world_matrices` gives the exact
        transform.

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.

        Returns
        -------
        positions : ndarray, shape ``S + (nodes, 3)``
            World positions, in node order.
        rotations : ndarray, shape ``S + (nodes, 4)``
            World rotations as quaternions, scalar-last.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`).

        See Also
        --------
        world_matrices : The full 4×4 world transforms.
        local_poses : The poses before composition.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> positions, rotations = clip.world_poses([0.0, 2.0])
        >>> positions[:, 1].round(6).tolist()   # the hand, 1 along the arm's x, which turns to y
        [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        >>> rotations[1, 1].round(6).tolist()   # it turns with the arm
        [0.0, 0.0, 0.707107, 0.707107]
        """
        out, shape = self._call(t, self._native.world, False)
        return tuple(a.reshape(shape + a.shape[1:]) for a in out)  # type: ignore[return-value]

    def world_matrices(self, t: Any) -> np.ndarray:
        """The world transform of every node as a 4×4 matrix.

        ``W = W_parent · T·R·S`` down the hierarchy, for column vectors: ``W[..., :3, :3]`` is
        the linear part (rotation and scale, with shear under a non-uniform ancestor scale) and
        ``W[..., :3, 3]`` the position.

        Parameters
        ----------
        t : float or array_like
            Times (s), finite, of any shape ``S``; times outside the domain are clamped.

        Returns
        -------
        ndarray, shape ``S + (nodes, 4, 4)``
            The world matrices, in node order.

        Raises
        ------
        ValueError
            If a time is not finite (``t[i]``, the index into the flattened `t`).

        See Also
        --------
        world_poses : Positions and rotations only.

        Examples
        --------
        >>> import numpy as np, quatcurve as qc
        >>> s = np.sqrt(0.5)
        >>> turn = qc.ClipChannel(0, "rotation", "LINEAR", [0.0, 2.0],   # 90° about z
        ...                       [[0, 0, 0, 1], [0, 0, s, s]])
        >>> rest = [([0, 0, 0], [0, 0, 0, 1], [1, 1, 1]),      # (translation, rotation, scale)
        ...         ([1, 0, 0], [0, 0, 0, 1], [1, 1, 1])]
        >>> clip = qc.AnimationClip.from_channels(["arm", "hand"], [-1, 0], rest, [turn])
        >>> clip.world_matrices(2.0)[1].round(6)   # the hand at the end: turned 90°, at (0, 1, 0)
        array([[ 0., -1.,  0.,  0.],
               [ 1.,  0.,  0.,  1.],
               [ 0.,  0.,  1.,  0.],
               [ 0.,  0.,  0.,  1.]])
        """
        out, shape = self._call(t, self._native.world, True)
        return out[0].reshape(shape + out[0].shape[1:])


def _from_state(nodes: List[str], parents: np.ndarray, rest: List[RestTransform], channels: List[ClipChannel],
                name: Optional[str]) -> AnimationClip:
    """Unpickling: the clip rebuilt from what it was built from."""
    return AnimationClip.from_channels(nodes, parents, rest, channels, name)
