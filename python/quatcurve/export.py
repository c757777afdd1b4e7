"""Meshes and motions out to the tools animators use, and keyframes back in.

Three kinds of file:

**Meshes** (for example a swept solid from :func:`quatcurve.sweep`): Wavefront OBJ, PLY (ASCII
or binary) and glTF 2.0 (``.glb`` binary, or ``.gltf`` JSON with the buffer embedded).
:func:`write_mesh` picks the format by the file's suffix and :func:`read_mesh` reads all three
back; :func:`box_mesh` makes a small box to carry an animation.

**Animations** (glTF 2.0): :func:`write_gltf_animation` writes an orientation curve, a rigid
motion or an :class:`quatcurve.AnimationClip` as a glTF animation, with ``LINEAR`` or
``CUBICSPLINE`` keys placed adaptively until the file's curve (as the glTF specification
interpolates it) is within a tolerance of the source, either into a new file (a node carrying a
mesh) or into a copy of an existing model (animating its named nodes).
:func:`read_gltf_animation` reads the keyframes of one node of any glTF file (``LINEAR``,
``STEP`` or ``CUBICSPLINE`` samplers; float or normalised-integer rotations).

**CSV**: :func:`write_motion_csv` samples a motion as ``quatcurve eval`` does (one pose and its
rates per row, ``t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz``); :func:`write_poses_csv` writes
keyframe poses; :func:`read_motion_csv` reads keyframe poses back (CSV or JSON in the format of
:mod:`quatcurve.keyframes`, with position columns ``x,y,z``).

Conventions: quaternions are scalar-last ``(x, y, z, w)``; times are in seconds (or the
curve's time unit); triangles are counter-clockwise seen from outside (glTF's front faces).

Precision: glTF stores single-precision floats, so poses read back agree with the written ones
to float32 rounding (about 6e-8 relative; 1e-6 absolute for coordinates up to about 10). OBJ,
PLY and CSV files written here keep every float64 digit.

Files are untrusted when read: every count, offset and length a glTF, PLY or OBJ file declares is
checked against the bytes present before anything is allocated; glTF buffer URIs resolve only
inside the file's own folder (``data:`` URIs or relative paths without ``..``; no absolute path,
no other scheme, never the network); faces must refer to vertices that exist. Every failure is
a ``ValueError`` naming the file and the field, line or face.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

import numpy as np
from scipy.spatial.transform import Rotation

from ._gltf_animation import MAX_ANIMATION_SAMPLES, ExportedChannel, GltfExport, write_gltf_animation
from ._gltf_read import ROTATION_NORM_TOLERANCE, AnimatedChannel, GltfDocument, _animation, _check_unit  # noqa: F401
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


def _mesh_arrays(vertices: Any, faces: Any, name: str = "vertices",
                 float32: bool = False) -> Tuple[np.ndarray, np.ndarray]:
    """Checked ``(vertices (n, 3) float64, faces (m, 3) int64)``; ``float32`` for a glTF file,
    whose float32 positions must stay finite."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise ValueError(f"{name} must have shape (n, 3), got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3 or (f.size and f.dtype.kind not in "iu"):
        raise ValueError(f"faces must be an integer array of shape (m, 3), got {f.shape} {f.dtype}")
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        raise ValueError(f"{name}[{int(np.argmax(bad))}] is not finite (NaN or infinity)")
    big = (np.abs(v) > np.finfo(np.float32).max).any(axis=1) if float32 else bad
    if big.any():
        raise ValueError(f"{name}[{int(np.argmax(big))}] is beyond float32 range (glTF stores float32)")
    out = (f < 0) | (f >= len(v))
    if out.any():
        raise ValueError(f"faces[{int(np.argmax(out.any(axis=1)))}] refers to a vertex that does not exist")
    return v, f.astype(np.int64)


# --------------------------------------------------------------------------------------------
# OBJ / PLY
# --------------------------------------------------------------------------------------------
def write_obj(path: PathLike, vertices: Any, faces: Any) -> Path:
    """Write a triangle mesh as a Wavefront OBJ file.

    The file has one ``v x y z`` line per vertex (all 17 significant digits, so the coordinates
    read back exactly), then one ``f a b c`` line per triangle with 1-based vertex indices in the
    given winding order.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (overwritten if it exists).
    vertices : array_like, shape (n, 3)
        Vertex coordinates, finite.
    faces : array_like of int, shape (m, 3)
        Triangles as 0-based indices into `vertices`.

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ValueError
        If `vertices` is not (n, 3) or has a non-finite row (``vertices[i]``), or `faces` is not
        an integer (m, 3) array or refers to a vertex that does not exist (``faces[j]``).
    OSError
        If the file cannot be written (for example, its folder does not exist).

    See Also
    --------
    write_mesh : Choose the format by the suffix.
    read_mesh : Read the mesh back.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import box_mesh, write_obj
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = write_obj(os.path.join(tmp.name, "box.obj"), *box_mesh((2, 1, 0.5)))
    >>> lines = path.read_text().splitlines()
    >>> lines[1], lines[9]
    ('v -1 -0.5 -0.25', 'f 1 2 4')
    >>> tmp.cleanup()
    """
    v, f = _mesh_arrays(vertices, faces)
    path = Path(path)
    with open(path, "w", encoding="ascii") as fh:
        fh.write("# quatcurve sweep mesh\n")
        np.savetxt(fh, v, fmt="v %.17g %.17g %.17g")
        np.savetxt(fh, f + 1, fmt="f %d %d %d")
    return path


def write_ply(path: PathLike, vertices: Any, faces: Any, binary: bool = True) -> Path:
    """Write a triangle mesh as a PLY file (binary little-endian or ASCII).

    The file has a ``vertex`` element (``double`` properties ``x, y, z``) and a ``face``
    element (a ``uchar`` count and ``int`` vertex indices), so coordinates read back exactly.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (overwritten if it exists).
    vertices : array_like, shape (n, 3)
        Vertex coordinates, finite.
    faces : array_like of int, shape (m, 3)
        Triangles as 0-based indices into `vertices`.
    binary : bool, optional
        ``True`` (default) for ``binary_little_endian``, ``False`` for ``ascii`` (17
        significant digits).

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ValueError
        If `vertices` is not (n, 3) or has a non-finite row (``vertices[i]``), or `faces` is not
        an integer (m, 3) array or refers to a vertex that does not exist (``faces[j]``).
    TypeError
        If `binary` is not a bool.
    OSError
        If the file cannot be written.

    See Also
    --------
    write_mesh : Choose the format by the suffix.
    read_mesh : Read the mesh back.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import box_mesh, read_mesh, write_ply
    >>> tmp = tempfile.TemporaryDirectory()
    >>> v, f = box_mesh()
    >>> path = write_ply(os.path.join(tmp.name, "box.ply"), v, f, binary=False)
    >>> path.read_text().splitlines()[:4]
    ['ply', 'format ascii 1.0', 'comment quatcurve sweep mesh', 'element vertex 8']
    >>> v2, f2 = read_mesh(path)
    >>> bool((v2 == v).all() and (f2 == f).all())
    True
    >>> tmp.cleanup()
    """
    from ._convert import as_flag

    binary = as_flag(binary, "binary")
    v, f = _mesh_arrays(vertices, faces)
    if binary and len(v) > 2**31 - 1:  # the face records hold int32 indices
        raise ValueError(f"vertices: {len(v)} vertices are more than a binary PLY's int32 indices reach")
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
    """Write a triangle mesh as a glTF 2.0 file with one mesh node.

    Positions are stored as float32 (with exact ``min``/``max`` bounds) and indices as uint32;
    the triangle winding is kept, and glTF front faces are counter-clockwise, as
    :func:`quatcurve.sweep` makes them. A ``.glb`` suffix writes the binary container; any other
    (``.gltf``) writes JSON with the buffer embedded as a base64 ``data:`` URI, so the file
    stands alone either way.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (overwritten if it exists); ``.glb`` or ``.gltf``.
    vertices : array_like, shape (n, 3)
        Vertex coordinates, finite (stored as float32).
    faces : array_like of int, shape (m, 3)
        Triangles as 0-based indices into `vertices`.
    name : str, optional
        The name of the node and of its mesh (default ``"sweep"``).

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ValueError
        If `vertices` is not (n, 3) or has a row that is not finite or beyond float32 range
        (``vertices[i]``), or `faces` is not an integer (m, 3) array or refers to a vertex that
        does not exist (``faces[j]``).
    OSError
        If the file cannot be written.

    See Also
    --------
    write_gltf_animation : A mesh that moves.
    quatcurve.viewer.write_viewer : An HTML page that shows a ``.glb``.

    Examples
    --------
    >>> import json, os, tempfile
    >>> from quatcurve.export import box_mesh, write_glb
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = write_glb(os.path.join(tmp.name, "box.gltf"), *box_mesh((2, 1, 0.5)), name="box")
    >>> doc = json.loads(path.read_text())
    >>> doc["nodes"], doc["accessors"][0]["max"], doc["buffers"][0]["uri"][:37]
    ([{'name': 'box', 'mesh': 0}], [1.0, 0.5, 0.25], 'data:application/octet-stream;base64,')
    >>> tmp.cleanup()
    """
    from ._gltf_animation import add_mesh

    v, f = _mesh_arrays(vertices, faces, float32=True)
    path = Path(path)
    w = GltfWriter.new(path.suffix.lower() != ".gltf")
    node = w.add("nodes", {"name": name, "mesh": add_mesh(w, v, f, name)})
    w.doc["scenes"], w.doc["scene"] = [{"nodes": [node]}], 0
    return w.save(path)


def write_mesh(path: PathLike, vertices: Any, faces: Any) -> Path:
    """Write a triangle mesh in the format its suffix names.

    ``.obj``: :func:`write_obj`; ``.ply``: :func:`write_ply` (binary); ``.glb`` or ``.gltf``:
    :func:`write_glb`. The suffix is matched case-insensitively.

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (overwritten if it exists).
    vertices : array_like, shape (n, 3)
        Vertex coordinates, finite.
    faces : array_like of int, shape (m, 3)
        Triangles as 0-based indices into `vertices`, counter-clockwise seen from outside.

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ValueError
        If the suffix is none of the four, or the mesh is malformed (as the writers say).
    OSError
        If the file cannot be written.

    See Also
    --------
    read_mesh : The reverse.
    quatcurve.sweep : The solid a body's cross-section sweeps along a rigid motion.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import box_mesh, read_mesh, write_mesh
    >>> tmp = tempfile.TemporaryDirectory()
    >>> v, f = box_mesh()
    >>> for name in ("box.obj", "box.ply", "box.glb"):
    ...     v2, f2 = read_mesh(write_mesh(os.path.join(tmp.name, name), v, f))
    ...     print(name, v2.shape, f2.shape, f"{abs(v2 - v).max():.1e}")   # glTF: float32
    box.obj (8, 3) (12, 3) 0.0e+00
    box.ply (8, 3) (12, 3) 0.0e+00
    box.glb (8, 3) (12, 3) 3.0e-09
    >>> tmp.cleanup()
    """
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
    """Read a triangle mesh from an OBJ, PLY or glTF 2.0 file.

    Files written by :func:`write_mesh` read back as written (glTF: to float32 rounding), and so
    do most files other tools write: OBJ ``v``/``f`` lines with 1-based or negative (relative)
    indices, ``v/vt/vn`` references and polygons (fanned into triangles; other lines ignored);
    PLY ``ascii``, ``binary_little_endian`` or ``binary_big_endian`` with ``x, y, z`` vertex
    properties of any numeric type and a ``face`` list (polygons fanned); the first primitive of the first mesh of
    a ``.gltf``/``.glb`` file (``TRIANGLES``, with or without indices).

    The file is untrusted: declared counts and sizes are checked against the bytes present
    before anything is allocated, glTF buffer URIs resolve only inside the file's folder (no
    absolute path, no ``..``, no scheme but ``data:``), coordinates must be finite and faces must
    refer to vertices that exist.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.obj``, ``.ply``, ``.glb`` or ``.gltf`` file (suffix matched case-insensitively).

    Returns
    -------
    vertices : ndarray, shape (n, 3)
        Vertex coordinates (float64).
    faces : ndarray of int64, shape (m, 3)
        Triangles as 0-based indices into `vertices`.

    Raises
    ------
    ValueError
        If the suffix is none of the four, the file cannot be read, or it is malformed; the
        message names the file and the line, face or JSON field.

    See Also
    --------
    write_mesh : The reverse.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import read_mesh
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "quad.obj")
    >>> _ = open(path, "w").write("v 0 0 0\\nv 1 0 0\\nv 1 1 0\\nv 0 1 0\\nf 1 2 3 4\\n")
    >>> vertices, faces = read_mesh(path)       # the quad is fanned into two triangles
    >>> faces.tolist()
    [[0, 1, 2], [0, 2, 3]]
    >>> _ = open(path, "w").write("v 0 0 0\\nf 1 2 3\\n")
    >>> read_mesh(path)
    Traceback (most recent call last):
    ...
    ValueError: ...quad.obj: face 0 refers to vertex 1, but the file has 1 vertices (0-based)
    >>> tmp.cleanup()
    """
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
    """Make a box mesh centred at the origin, to show an orientation.

    The default edge lengths are unequal, so every turn of the box shows. The 12 triangles are
    counter-clockwise seen from outside (outward normals), as glTF expects.

    Parameters
    ----------
    size : tuple of 3 float, optional
        Edge lengths along the body x, y and z axes (default ``(1.0, 0.4, 0.15)``).

    Returns
    -------
    vertices : ndarray, shape (8, 3)
        The corners ``(±size[0]/2, ±size[1]/2, ±size[2]/2)``.
    faces : ndarray of int64, shape (12, 3)
        Two triangles per side.

    See Also
    --------
    write_gltf_animation : Uses this box when no mesh is given.

    Examples
    --------
    >>> import numpy as np
    >>> from quatcurve.export import box_mesh
    >>> v, f = box_mesh((2, 1, 0.5))
    >>> v.min(axis=0).tolist(), v.max(axis=0).tolist()
    ([-1.0, -0.5, -0.25], [1.0, 0.5, 0.25])
    >>> a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    >>> bool((np.cross(b - a, c - a) * (a + b + c)).sum(axis=1).min() > 0)   # all face outwards
    True
    """
    sx, sy, sz = (0.5 * float(s) for s in size)
    v = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [[a, b, c] for a, b, c, d in quads] + [[a, c, d] for a, b, c, d in quads]
    return v, np.array(f, dtype=np.int64)


class GltfKeyframes(NamedTuple):
    """The keyframes of one animated node of a glTF file, as :func:`read_gltf_animation` returns them.

    A named tuple; its ``rotations`` property gives `quats` as one
    ``scipy.spatial.transform.Rotation``.

    Parameters
    ----------
    times : ndarray, shape (m,)
        Key times (s in glTF; float32 values), strictly increasing.
    positions : ndarray, shape (m, 3)
        The node's local translation at each key (its rest translation when the animation has
        no translation channel for it).
    quats : ndarray, shape (m, 4)
        The node's local rotation at each key, unit quaternions, scalar-last (its rest rotation
        when there is no rotation channel).
    node : int
        The node's index in the file.
    name : str or None
        The node's name (``None`` when it has none).

    See Also
    --------
    quatcurve.AnimationClip.read : Every channel of every node, evaluated as glTF does.

    Examples
    --------
    >>> import numpy as np
    >>> from quatcurve.export import GltfKeyframes
    >>> k = GltfKeyframes(np.array([0.0, 1.0]), np.zeros((2, 3)),
    ...                   np.array([[0, 0, 0, 1], [0, 0, np.sin(0.25), np.cos(0.25)]]), 0, "body")
    >>> k.rotations.magnitude().round(6).tolist()   # rotation angles, rad
    [0.0, 0.5]
    """

    times: np.ndarray
    positions: np.ndarray
    quats: np.ndarray
    node: int
    name: Optional[str]

    @property
    def rotations(self) -> Rotation:
        """The keyframe orientations `quats` as one ``Rotation`` of m rotations."""
        return Rotation.from_quat(self.quats)


def read_gltf_animation(path: PathLike, animation: int = 0, node: Optional[Union[int, str]] = None) -> GltfKeyframes:
    """Read the translation and rotation keyframes of one node of a glTF 2.0 animation.

    Reads any ``.gltf`` or ``.glb`` file: ``LINEAR``, ``STEP`` and ``CUBICSPLINE`` samplers
    (of ``CUBICSPLINE`` the key values are returned, the tangents dropped), float or normalised
    integer rotations. A channel the node lacks is filled from its rest translation or
    rotation. The node's translation and rotation channels must share their key times (as
    :func:`write_gltf_animation` writes them). Rotation keys must be finite with a norm within
    ``1e-2`` of 1 (float32 and normalised 8-bit storage round well within this); they are then
    normalised, and a zero or far-from-unit quaternion is refused, not guessed at.

    The file is untrusted: every accessor, buffer view and buffer is checked against the bytes
    present before it is read, buffer URIs resolve only inside the file's folder (``data:`` URIs
    or relative paths without ``..``; no absolute path, no other scheme, never the network), and
    float values must be finite.

    Parameters
    ----------
    path : str or pathlib.Path
        A ``.gltf`` or ``.glb`` file.
    animation : int, optional
        The index of the animation in the file's ``animations`` (default 0).
    node : int or str, optional
        The node, by index or name; default the lowest-numbered node that has a translation or
        rotation channel in the animation.

    Returns
    -------
    GltfKeyframes
        ``times`` (m,) in the file's time (s), ``positions`` (m, 3), ``quats`` (m, 4) unit and
        scalar-last, the node's index and name.

    Raises
    ------
    ValueError
        If the file cannot be read or is damaged (the message names the file and the JSON
        object, such as ``animations[0].samplers[1].input``), `animation` is not an index into
        the file's animations, `node` is not in the file or not animated, the times are not
        strictly increasing, the node's two channels use different times, or a rotation key is
        not a unit quaternion (named by its sampler output and index).
    TypeError
        If `node` is neither an int nor a str.

    See Also
    --------
    quatcurve.AnimationClip.read : Every node and channel, with the glTF interpolation.
    write_gltf_animation : Write an animation.

    Examples
    --------
    >>> import os, tempfile
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.export import read_gltf_animation, write_gltf_animation
    >>> tmp = tempfile.TemporaryDirectory()
    >>> keys = R.from_rotvec([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]])
    >>> c = qc.PiecewiseSlerp([0, 1, 2, 3, 4], keys)
    >>> out = write_gltf_animation(os.path.join(tmp.name, "turn.glb"), c)
    >>> k = read_gltf_animation(out.path)
    >>> k.name, k.times.tolist()           # a piecewise slerp exports its own keys
    ('body', [0.0, 1.0, 2.0, 3.0, 4.0])
    >>> k.rotations[1].as_rotvec().round(6).tolist(), k.positions[1].tolist()   # rest position
    ([0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    >>> read_gltf_animation(out.path, node="arm")
    Traceback (most recent call last):
    ...
    ValueError: node = 'arm' is not in .../turn.glb (nodes: ['body'])
    >>> tmp.cleanup()
    """
    path = Path(path)
    doc = GltfDocument(path)
    by_node: Dict[int, Dict[str, AnimatedChannel]] = {}
    for ch in _animation(doc, animation)[1]:
        if ch.path != "scale":
            by_node.setdefault(ch.node, {})[ch.path] = ch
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
    tref = None
    for ch in chans.values():
        tk = ch.times
        wrong = np.diff(tk) <= 0
        if wrong.any():
            i = int(np.argmax(wrong)) + 1
            raise doc.error(f"{ch.sampler}.input: times must be strictly increasing, time {i} "
                            f"({float(tk[i])!r}) <= time {i - 1} ({float(tk[i - 1])!r})")
        if tref is not None and (len(tk) != len(tref) or np.abs(tk - tref).max() > 0):
            raise doc.error(f"the translation and rotation channels of node {nid} use different times")
        tref = tk

    def values(kind: str) -> np.ndarray:
        ch = chans[kind]
        return ch.values[:, 1] if ch.interpolation == "CUBICSPLINE" else ch.values

    def rest(field: str, default: List[float]) -> np.ndarray:
        v = nodes[nid].get(field, default)
        a = np.asarray(v, dtype=float) if isinstance(v, list) and all(
            isinstance(x, (int, float)) and not isinstance(x, bool) for x in v) else None
        if a is None or a.shape != (len(default),) or not np.isfinite(a).all():
            raise doc.error(f"nodes[{nid}].{field} must be {len(default)} finite numbers, got {v!r:.60}")
        return np.tile(a, (len(tref), 1))

    pos = values("translation") if "translation" in chans else rest("translation", [0.0, 0.0, 0.0])
    if "rotation" in chans:
        quat = values("rotation")  # (keys checked to be unit by _animation)
    else:
        quat = rest("rotation", [0.0, 0.0, 0.0, 1.0])
        _check_unit(doc, quat[:1], f"nodes[{nid}].rotation")
    norm = np.linalg.norm(quat, axis=1)
    name = nodes[nid].get("name")
    return GltfKeyframes(tref.copy(), pos, quat / norm[:, None], nid, name if isinstance(name, str) else None)


# --------------------------------------------------------------------------------------------
# CSV
# --------------------------------------------------------------------------------------------
CSV_COLUMNS = ("t", "x", "y", "z", "qx", "qy", "qz", "qw")
RATE_COLUMNS = ("vx", "vy", "vz", "wx", "wy", "wz")


def write_motion_csv(path: Optional[PathLike], motion: Any, times: Any, rates: bool = True,
                     rate_frame: str = "body") -> Optional[Path]:
    """Sample a rigid motion into a CSV table, one pose and its rates per row.

    The table is what ``quatcurve eval`` prints: a header ``t,x,y,z,qx,qy,qz,qw`` (position,
    then the orientation as a scalar-last unit quaternion) followed, with `rates`, by
    ``vx,vy,vz`` (linear velocity ``dp/dt`` in the world frame) and ``wx,wy,wz`` (angular
    velocity, rad/s, in `rate_frame`). Numbers are written with ``%.17g``, so they read back
    exactly (times read back stay inside the domain). The file is itself a keyframe file for
    :func:`read_motion_csv` and ``quatcurve animate``.

    Parameters
    ----------
    path : str or pathlib.Path or None
        The file to write (overwritten if it exists); ``None`` writes to standard output.
    motion : quatcurve.RigidMotion
        The motion (anything with ``kinematics(t, order, frame)`` as :class:`quatcurve.RigidMotion`
        has it).
    times : array_like, shape (n,)
        Sample times, strictly increasing (as :func:`read_motion_csv` reads them), inside the
        motion's domain.
    rates : bool, optional
        Add the velocity and angular velocity columns (default ``True``).
    rate_frame : {"body", "world"}, optional
        The frame of the angular velocity: ``"body"`` (default) ``Ω = 2 q⁻¹ q′``, or
        ``"world"`` ``ω = R Ω``.

    Returns
    -------
    pathlib.Path or None
        `path`, or ``None`` when writing to standard output.

    Raises
    ------
    ValueError
        If `times` is empty, not finite, not strictly increasing or leaves the domain (the
        message names ``times[i]``), or `rate_frame` is not one of its choices.
    TypeError
        If `rates` is not a bool.
    OSError
        If the file cannot be written.

    See Also
    --------
    write_poses_csv : Poses only, from arrays.
    read_motion_csv : Read the poses back.

    Examples
    --------
    >>> import quatcurve as qc
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.export import write_motion_csv
    >>> m = qc.RigidMotion.interpolate([0, 1, 2], [[0, 0, 0], [1, 0, 0], [1, 1, 0]],
    ...                                R.from_rotvec([[0, 0, 0], [0, 0, 1], [0, 0, 2]]))
    >>> write_motion_csv(None, m, [0, 1, 2])     # turning at 1 rad/s about z
    t,x,y,z,qx,qy,qz,qw,vx,vy,vz,wx,wy,wz
    0,0,0,0,0,0,0,1,1.2499999999999998,-0.24999999999999994,0,0,0,0.99999999999999956
    1,1,2.7755575615628914e-17,0,0,0,0.47942553860420301,0.87758256189037276,0.50000000000000022,0.5,0,0,0,1.0000000000000002
    2,1,1,0,0,0,0.8414709848078965,0.54030230586813977,-0.25000000000000044,1.2500000000000002,0,0,0,0.99999999999999911
    """
    import sys

    from ._convert import as_choice, as_flag, as_sorted, rename_t_error

    rates = as_flag(rates, "rates")
    frame = as_choice(rate_frame, "rate_frame", ("body", "world"))
    t = as_sorted(np.asarray(times, dtype=float).reshape(-1), "times")  # as read_motion_csv will read them
    try:
        k = motion.kinematics(t, order=1 if rates else 0, frame=frame)
    except ValueError as e:  # the core names the times t[i]
        raise rename_t_error(e, "times") from None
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
    """Write keyframe poses as a CSV file ``t,x,y,z,qx,qy,qz,qw``.

    Every number is written as the shortest decimal that reads back to the same float64:
    :func:`read_motion_csv` returns the times and positions exactly and the quaternions
    renormalised (to within a unit in the last place of unit ones). The file is a keyframe file of
    :mod:`quatcurve.keyframes` (and for ``quatcurve animate``).

    Parameters
    ----------
    path : str or pathlib.Path
        The file to write (overwritten if it exists).
    times : array_like, shape (n,)
        Key times.
    positions : array_like, shape (n, 3)
        Positions.
    quats : scipy.spatial.transform.Rotation or array_like, shape (n, 4)
        Orientations: a ``Rotation`` of n, or quaternions, scalar-last (written as given).

    Returns
    -------
    pathlib.Path
        `path`.

    Raises
    ------
    ValueError
        If `times` is empty, not 1-D, not finite or not strictly increasing (``times[i]``),
        `positions` is not (n, 3) or not finite (``positions[i]``), `quats` is not (n, 4), not
        finite or a zero quaternion (``quats[i]``), or the three do not have the same number of
        rows: nothing is written that :func:`read_motion_csv` would refuse.
    TypeError
        If an argument is not numeric.
    OSError
        If the file cannot be written.

    See Also
    --------
    read_motion_csv : The reverse.
    write_motion_csv : Sample a motion, with rates.

    Notes
    -----
    The quaternions are written as given (any non-zero norm; the reader normalises them).

    Examples
    --------
    >>> import os, tempfile
    >>> from scipy.spatial.transform import Rotation as R
    >>> from quatcurve.export import read_motion_csv, write_poses_csv
    >>> tmp = tempfile.TemporaryDirectory()
    >>> rot = R.from_rotvec([[0, 0, 0], [0, 0, 0.1]])
    >>> path = write_poses_csv(os.path.join(tmp.name, "keys.csv"), [0, 1], [[0, 0, 0], [1, 2, 3]], rot)
    >>> print(path.read_text())
    t,x,y,z,qx,qy,qz,qw
    0.0,0.0,0.0,0.0,0.0,0.0,0.0,1.0
    1.0,1.0,2.0,3.0,0.0,0.0,0.04997916927067833,0.9987502603949663
    <BLANKLINE>
    >>> t, p, q = read_motion_csv(path)
    >>> t.tolist(), p.tolist(), bool(abs(q - rot.as_quat()).max() < 1e-15)
    ([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 2.0, 3.0]], True)
    >>> tmp.cleanup()
    """
    from ._convert import as_finite_quats, as_points, as_sorted

    # Checked as read_motion_csv will (it refuses such a file): the errors name the argument.
    t = as_sorted(times, "times")[:, None]
    p = as_points(positions, "positions")
    q = as_finite_quats(quats, "quats")
    if not (len(t) == len(p) == len(q)):
        raise ValueError(f"times, positions and quats must have the same length, got {len(t)}, {len(p)}, {len(q)}")
    path = Path(path)
    rows = [",".join(repr(float(x)) for x in row) for row in np.hstack([t, p, q])]  # shortest exact
    path.write_text(",".join(CSV_COLUMNS) + "\n" + "\n".join(rows) + "\n")
    return path


def read_motion_csv(path: PathLike) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read keyframe poses (times, positions, orientations) from a CSV or JSON keyframe file.

    The file is a keyframe file of :mod:`quatcurve.keyframes` with position columns: ``t``,
    ``x,y,z`` and the rotation as ``qx,qy,qz,qw`` (quaternion, scalar-last, any non-zero norm)
    or ``rx,ry,rz`` (rotation vector, rad); other columns are ignored. The times must increase
    strictly. Files written by :func:`write_poses_csv` and :func:`write_motion_csv` are such
    files.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV or JSON file (by suffix, else by the first character).

    Returns
    -------
    times : ndarray, shape (n,)
        Key times, strictly increasing.
    positions : ndarray, shape (n, 3)
        Positions.
    quats : ndarray, shape (n, 4)
        Orientations as unit quaternions, scalar-last.

    Raises
    ------
    quatcurve.keyframes.KeyframeError
        A ``ValueError`` with the message ``FILE:LINE:COL: message`` (``FILE: message`` for the
        file as a whole: cannot be read, too large) if the file is malformed, has no ``x,y,z``
        columns, or its times do not increase strictly.

    See Also
    --------
    write_poses_csv : The reverse.
    quatcurve.RigidMotion.interpolate : A motion through the poses.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import read_motion_csv
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "keys.csv")
    >>> _ = open(path, "w").write("t,x,y,z,rx,ry,rz\\n0,0,0,0,0,0,0\\n2,1,0,0,0,0,1.5\\n")
    >>> t, p, q = read_motion_csv(path)
    >>> t.tolist(), p[1].tolist(), q[1].round(6).tolist()
    ([0.0, 2.0], [1.0, 0.0, 0.0], [0.0, 0.0, 0.681639, 0.731689])
    >>> _ = open(path, "w").write("t,x,y,z,rx,ry,rz\\n0,0,0,0,0,0,0\\n0,1,0,0,0,0,1.5\\n")
    >>> read_motion_csv(path)
    Traceback (most recent call last):
    ...
    quatcurve.keyframes.KeyframeError: ...keys.csv:3:1: times must be strictly increasing: t = 0.0 after 0.0
    >>> tmp.cleanup()
    """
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
