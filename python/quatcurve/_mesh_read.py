"""Reading untrusted triangle-mesh files: Wavefront OBJ, PLY (ASCII or binary) and the first
mesh of a glTF 2.0 file (through :mod:`quatcurve._gltf_read`).

Every reader returns ``(vertices (n, 3) float64, faces (m, 3) int64)`` with polygons fanned into
triangles, checks declared counts against the bytes present before allocating, and refuses faces
that point at vertices that do not exist; every failure is a ``ValueError`` naming the file (and
the line or face).
"""

from __future__ import annotations

from pathlib import Path
from typing import List, Tuple

import numpy as np

from ._gltf_read import GltfDocument

__all__ = ["read_obj", "read_ply", "read_gltf_mesh"]


def _text(path: Path) -> List[str]:
    """The lines of a text mesh file (``ValueError`` naming the file when it is not text)."""
    try:
        return path.read_bytes().decode("utf-8").splitlines()
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror or e})") from None
    except UnicodeDecodeError as e:
        raise ValueError(f"{path}: not a text file (byte {e.start} is not UTF-8)") from None


def _checked_faces(path: Path, faces: np.ndarray, nv: int, what: str = "face") -> np.ndarray:
    """``faces`` (m, 3) with every index a vertex of the ``nv`` read (``ValueError`` naming the first
    face that is not)."""
    out = ((faces < 0) | (faces >= nv)).any(axis=1)
    if out.any():
        k = int(np.argmax(out))
        raise ValueError(f"{path}: {what} {k} refers to vertex {int(faces[k][(faces[k] < 0) | (faces[k] >= nv)][0])}, "
                         f"but the file has {nv} vertices (0-based)")
    return faces


def read_obj(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices (``v`` lines) and triangles (``f`` lines, polygons fanned) of a Wavefront OBJ file;
    1-based or negative (relative) indices; ``ValueError`` naming ``FILE:LINE`` or the face."""
    verts: List[List[float]] = []
    faces: List[List[int]] = []
    for no, line in enumerate(_text(path), start=1):
        parts = line.split()
        if not parts or parts[0] not in ("v", "f"):
            continue
        try:
            if parts[0] == "v":
                xyz = [float(x) for x in parts[1:4]]
                if len(xyz) != 3 or not all(np.isfinite(xyz)):
                    raise ValueError("a vertex needs 3 finite coordinates")
                verts.append(xyz)
                continue
            idx = [int(p.split("/")[0]) for p in parts[1:]]
            if len(idx) < 3 or 0 in idx or max(abs(i) for i in idx) > 2**62:
                raise ValueError("a face needs at least 3 vertex indices, none of them 0 or out of range")
        except ValueError as e:
            raise ValueError(f"{path}:{no}: {e}: {line.strip()[:60]!r}") from None
        idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
        faces.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    v = np.array(verts, dtype=float).reshape(-1, 3)
    return v, _checked_faces(path, np.array(faces, dtype=np.int64).reshape(-1, 3), len(v))


_PLY_TYPES = {"char": "i1", "int8": "i1", "uchar": "u1", "uint8": "u1", "short": "i2", "int16": "i2",
              "ushort": "u2", "uint16": "u2", "int": "i4", "int32": "i4", "uint": "u4", "uint32": "u4",
              "float": "f4", "float32": "f4", "double": "f8", "float64": "f8"}


def _ply_header(path: Path, data: bytes) -> Tuple[str, List[Tuple[str, int, list]], int]:
    """``(format, [(element, count, [(property, type, list count type or None)])], body start)``."""
    fail = lambda msg: ValueError(f"{path}: {msg}")  # noqa: E731
    if not data.startswith(b"ply"):
        raise fail("not a PLY file (it must start with 'ply')")
    end = data.find(b"end_header")
    if end < 0:
        raise fail("the PLY header has no end_header line")
    stop = data.find(b"\n", end)
    stop = len(data) if stop < 0 else stop + 1
    try:
        lines = data[:end].decode("ascii").splitlines()
    except UnicodeDecodeError:
        raise fail("the PLY header is not ASCII") from None
    fmt, elements = None, []
    for no, line in enumerate(lines[1:], start=2):
        p = line.split()
        if not p or p[0] in ("comment", "obj_info"):
            continue
        if p[0] == "format" and len(p) == 3:
            fmt = p[1]
        elif p[0] == "element" and len(p) == 3 and p[2].isdigit():
            elements.append((p[1], int(p[2]), []))
        elif p[0] == "property" and elements and len(p) == 3 and p[1] in _PLY_TYPES:
            elements[-1][2].append((p[2], _PLY_TYPES[p[1]], None))
        elif (p[0] == "property" and elements and len(p) == 5 and p[1] == "list" and p[2] in _PLY_TYPES
              and p[3] in _PLY_TYPES and _PLY_TYPES[p[2]][0] in "iu" and _PLY_TYPES[p[3]][0] in "iu"):
            elements[-1][2].append((p[4], _PLY_TYPES[p[3]], _PLY_TYPES[p[2]]))
        else:
            raise fail(f"header line {no} is not a PLY declaration this reader knows: {line[:60]!r}")
    if fmt not in ("ascii", "binary_little_endian", "binary_big_endian"):
        raise fail(f"PLY format {fmt!r} is not ascii, binary_little_endian or binary_big_endian")
    return fmt, elements, stop


def read_ply(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    """Vertices (``x, y, z`` of the ``vertex`` element) and triangles (the ``face`` element's one
    list property, polygons fanned) of a PLY file, ASCII or binary; every count is checked against
    the bytes present before allocating (``ValueError`` naming the file)."""
    try:
        data = path.read_bytes()
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror or e})") from None
    fmt, elements, pos = _ply_header(path, data)
    names = [e[0] for e in elements]
    if "vertex" not in names:
        raise ValueError(f"{path}: the PLY file has no vertex element")
    order = "<" if fmt == "binary_little_endian" else ">"
    tokens = None if fmt != "ascii" else _Tokens(data[pos:].split())
    verts = np.zeros((0, 3))
    faces: List[np.ndarray] = []
    for name, count, props in elements:
        where = f"{path}: element {name}"
        lists = [p for p in props if p[2] is not None]
        if lists and (len(props) != 1 or name != "face"):
            raise ValueError(f"{where}: list properties are read only as the face element's one property")
        if not lists:
            cols = [p[0] for p in props]
            if name == "vertex" and not {"x", "y", "z"} <= set(cols):
                raise ValueError(f"{where} has no x, y, z properties")
            rec = np.dtype([(p[0], order + p[1]) for p in props]) if props else np.dtype([])
            if tokens is None:
                if pos + rec.itemsize * count > len(data):
                    raise ValueError(f"{where}: {count} records of {rec.itemsize} bytes need {rec.itemsize * count} "
                                     f"bytes, {len(data) - pos} remain")
                table = np.frombuffer(data, dtype=rec, count=count, offset=pos) if rec.itemsize else None
                pos += rec.itemsize * count
                if name == "vertex":
                    verts = np.stack([table[c].astype(float) for c in "xyz"], axis=1) if count else verts
            else:
                vals = _ply_ascii(path, tokens, count * len(props), where)
                if name == "vertex":
                    vals = vals.reshape(count, len(props))
                    verts = vals[:, [cols.index(c) for c in "xyz"]]
            continue
        # the face element: one list of vertex indices per face
        ctype, itype = np.dtype(order + lists[0][2]), np.dtype(order + lists[0][1])
        for k in range(count):
            if tokens is None:
                if pos + ctype.itemsize > len(data):
                    raise ValueError(f"{where}: face {k} is cut off (the file ends)")
                n = int(np.frombuffer(data, dtype=ctype, count=1, offset=pos)[0])
                pos += ctype.itemsize
                if n < 3 or pos + n * itype.itemsize > len(data):
                    raise ValueError(f"{where}: face {k} has {n} vertex indices (at least 3, and the file must hold them)")
                idx = np.frombuffer(data, dtype=itype, count=n, offset=pos).astype(np.int64)
                pos += n * itype.itemsize
            else:
                n = int(_ply_ascii(path, tokens, 1, where, integer=True)[0])
                if n < 3:
                    raise ValueError(f"{where}: face {k} has {n} vertex indices (at least 3)")
                idx = _ply_ascii(path, tokens, n, where, integer=True)
            faces.append(np.stack([np.full(n - 2, idx[0]), idx[1:-1], idx[2:]], axis=1))
    bad = ~np.isfinite(verts).all(axis=1)
    if bad.any():
        raise ValueError(f"{path}: vertex {int(np.argmax(bad))} is not finite (NaN or infinity)")
    f = np.concatenate(faces).astype(np.int64) if faces else np.zeros((0, 3), dtype=np.int64)
    return np.ascontiguousarray(verts, dtype=float), _checked_faces(path, f, len(verts))


class _Tokens:
    """The whitespace-separated words of an ASCII PLY body and a read position."""

    def __init__(self, words: List[bytes]) -> None:
        self.words, self.pos = words, 0


def _ply_ascii(path: Path, tokens: _Tokens, n: int, where: str, integer: bool = False) -> np.ndarray:
    """The next ``n`` numbers of an ASCII PLY body (``n`` checked against the words left first)."""
    if n > len(tokens.words) - tokens.pos:
        raise ValueError(f"{where}: the file ends before all its values ({n} more needed)")
    words = tokens.words[tokens.pos: tokens.pos + n]
    tokens.pos += n
    try:
        return np.array([int(w) for w in words] if integer else [float(w) for w in words],
                        dtype=np.int64 if integer else float)
    except (ValueError, OverflowError):
        raise ValueError(f"{where}: a value is not {'an integer' if integer else 'a number'}") from None


def read_gltf_mesh(path: Path) -> Tuple[np.ndarray, np.ndarray]:
    """The first primitive of the first mesh: float VEC3 positions, triangles (indexed by an
    unsigned integer SCALAR accessor, or consecutive vertices without one)."""
    doc = GltfDocument(path)
    mesh = doc.item("meshes", 0, "the first mesh")
    prims = mesh.get("primitives")
    if not isinstance(prims, list) or not prims or not isinstance(prims[0], dict):
        raise doc.error("meshes[0].primitives must be a non-empty array of objects")
    prim = prims[0]
    if prim.get("mode", 4) != 4:
        raise doc.error(f"meshes[0].primitives[0].mode = {prim.get('mode')!r:.20} is not TRIANGLES (4)")
    attrs = prim.get("attributes")
    if not isinstance(attrs, dict) or "POSITION" not in attrs:
        raise doc.error("meshes[0].primitives[0] has no POSITION attribute")
    v = doc.accessor(attrs["POSITION"], "meshes[0].primitives[0].attributes.POSITION")
    if v.shape[1] != 3:
        raise doc.error(f"the POSITION accessor has {v.shape[1]} components, not 3 (VEC3)")
    if "indices" in prim:
        idx_acc = doc.item("accessors", prim["indices"], "meshes[0].primitives[0].indices")
        if idx_acc.get("componentType") not in (5121, 5123, 5125) or idx_acc.get("type") != "SCALAR":
            raise doc.error(f"accessors[{prim['indices']}] (indices) must be unsigned integer SCALARs")
        flat = doc.accessor(prim["indices"], "meshes[0].primitives[0].indices")[:, 0].astype(np.int64)
    else:
        flat = np.arange(len(v), dtype=np.int64)
    if len(flat) % 3:
        raise doc.error(f"the triangle indices number {len(flat)}, not a multiple of 3")
    f = flat.reshape(-1, 3)
    out = (f >= len(v)).any(axis=1)
    if out.any():
        raise doc.error(f"face {int(np.argmax(out))} refers to a vertex that does not exist ({len(v)} vertices)")
    return v, f
