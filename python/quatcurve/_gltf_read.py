"""Reading untrusted glTF 2.0 files (``.gltf`` JSON or ``.glb`` binary): the JSON document, its
buffers and checked accessors.

Everything a file declares is checked against what is present before anything is allocated:
GLB chunk lengths against the file size, ``buffer.byteLength`` against the bytes of its URI or
BIN chunk, every buffer view inside its buffer, and every accessor's
``byteOffset + stride·(count − 1) + element size`` inside its buffer view. Buffer URIs resolve only
inside the file's own folder: ``data:`` URIs (base64) or relative paths without ``..``; absolute
paths and any other scheme (``http:``, ``file:``) are refused, so reading never touches the
network. Float components must be finite. Every failure is a ``ValueError`` whose message starts
with the file's path and names the object and field (``accessors[3].count``).

Used by :mod:`quatcurve.export` (meshes, animation keyframes) and :mod:`quatcurve.clip` (the node
hierarchy and animation channels, every index checked and named by its JSON path such as
``animations[0].samplers[2].input``); self-contained (numpy; scipy to decompose a node matrix).
"""

from __future__ import annotations

import base64
import binascii
import json
import re
import struct
import urllib.parse
from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Tuple, Union

import numpy as np

__all__ = ["GltfDocument", "COMPONENT_DTYPES", "TYPE_WIDTHS"]

#: glTF ``componentType`` → little-endian numpy dtype.
COMPONENT_DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
#: glTF accessor ``type`` → components per element (MAT2/MAT3 only for 4-byte components: the
#: column padding of 1- and 2-byte matrices is not supported).
TYPE_WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
#: Divisors of normalised integer components (``max(c / d, -1)`` for signed ones).
_NORMALISED = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}

_GLB_MAGIC = b"glTF"
_CHUNK_JSON = 0x4E4F534A
_CHUNK_BIN = 0x004E4942
_SCHEME = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")


class GltfDocument:
    """One glTF file: ``json`` (the parsed document), :meth:`item` (a checked reference),
    :meth:`accessor` (checked data as float64).

    >>> import os, tempfile, json
    >>> p = os.path.join(tempfile.mkdtemp(), "a.gltf")
    >>> data = "data:application/octet-stream;base64," + base64.b64encode(struct.pack("<3f", 0, 1, 2)).decode()
    >>> doc = {"asset": {"version": "2.0"}, "buffers": [{"byteLength": 12, "uri": data}],
    ...        "bufferViews": [{"buffer": 0, "byteLength": 12}],
    ...        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "SCALAR"}]}
    >>> _ = open(p, "w").write(json.dumps(doc))
    >>> GltfDocument(p).accessor(0)
    array([[0.],
           [1.],
           [2.]])
    >>> doc["accessors"][0]["count"] = 4; _ = open(p, "w").write(json.dumps(doc))
    >>> GltfDocument(p).accessor(0)
    Traceback (most recent call last):
    ...
    ValueError: ...a.gltf: accessors[0] needs bytes 0..16 of bufferViews[0], which has 12
    """

    def __init__(self, path: Union[str, Path]) -> None:
        self.path = Path(path)
        try:
            data = self.path.read_bytes()
        except OSError as e:
            raise ValueError(f"{self.path}: cannot be read ({e.strerror or e})") from None
        self._bin: Optional[bytes] = None
        if data[:4] == _GLB_MAGIC:
            text = self._split_glb(data)
        else:
            text = data
        try:
            doc = json.loads(text.decode("utf-8"))
        except UnicodeDecodeError as e:
            raise self.error(f"the JSON is not UTF-8 (byte {e.start})") from None
        except json.JSONDecodeError as e:
            raise self.error(f"not valid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
        except RecursionError:
            raise self.error("the JSON is nested too deeply") from None
        if not isinstance(doc, dict):
            raise self.error(f"the JSON document must be an object, got {type(doc).__name__}")
        self.json: Dict[str, Any] = doc
        self._buffers: Dict[int, bytes] = {}

    # -- errors and references ---------------------------------------------------------------
    def error(self, message: str) -> ValueError:
        """A ``ValueError`` ``"<path>: <message>"``."""
        return ValueError(f"{self.path}: {message}")

    def array(self, key: str) -> List[Any]:
        """The top-level array ``key`` (empty when absent)."""
        a = self.json.get(key, [])
        if not isinstance(a, list):
            raise self.error(f"{key} must be an array, got {type(a).__name__}")
        return a

    def item(self, key: str, index: Any, where: str = "") -> Dict[str, Any]:
        """``json[key][index]``, an object; ``index`` must be an int in range (``where`` names the
        field that referred to it in the message)."""
        items = self.array(key)
        ref = where or f"{key} index"
        if isinstance(index, bool) or not isinstance(index, int):
            raise self.error(f"{ref} must be an integer index into {key}, got {index!r:.40}")
        if not 0 <= index < len(items):
            raise self.error(f"{ref} = {index} is not an index into {key} (it has {len(items)})")
        obj = items[index]
        if not isinstance(obj, dict):
            raise self.error(f"{key}[{index}] must be an object, got {type(obj).__name__}")
        return obj

    def integer(self, obj: Dict[str, Any], field: str, where: str, default: Optional[int] = None,
                low: int = 0) -> int:
        """``obj[field]`` as an int ``>= low`` (``default`` when absent; required when ``None``)."""
        v = obj.get(field, default)
        if v is None:
            raise self.error(f"{where}.{field} is missing")
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"{where}.{field} must be an integer, got {v!r:.40}")
        if v < low:
            raise self.error(f"{where}.{field} = {v} is out of range (must be >= {low})")
        return v

    # -- containers --------------------------------------------------------------------------
    def _split_glb(self, data: bytes) -> bytes:
        """The JSON chunk of a GLB file (and its BIN chunk into ``self._bin``)."""
        if len(data) < 20:
            raise self.error(f"GLB file of {len(data)} bytes is shorter than its 20-byte header")
        _, version, length = struct.unpack_from("<4sII", data, 0)
        if version != 2:
            raise self.error(f"GLB version {version}, only 2 is read")
        if length > len(data):
            raise self.error(f"GLB header declares {length} bytes, the file has {len(data)}")
        pos, json_chunk = 12, None
        while pos + 8 <= length:
            size, kind = struct.unpack_from("<II", data, pos)
            if pos + 8 + size > length:
                raise self.error(f"GLB chunk at byte {pos} declares {size} bytes, only {length - pos - 8} follow")
            chunk = data[pos + 8: pos + 8 + size]
            if json_chunk is None:
                if kind != _CHUNK_JSON:
                    raise self.error(f"the first GLB chunk must be JSON, got type 0x{kind:08x}")
                json_chunk = chunk
            elif kind == _CHUNK_BIN and self._bin is None:
                self._bin = chunk
            pos += 8 + size  # chunk lengths include their padding to 4 bytes
        if json_chunk is None:
            raise self.error("the GLB file has no JSON chunk")
        return json_chunk

    def buffer(self, index: Any, where: str = "") -> bytes:
        """The first ``byteLength`` bytes of buffer ``index`` (from its URI or the GLB BIN chunk)."""
        b = self.item("buffers", index, where)
        if index in self._buffers:
            return self._buffers[index]
        name = f"buffers[{index}]"
        length = self.integer(b, "byteLength", name, low=1)
        uri = b.get("uri")
        if uri is None:
            if self._bin is None or index != 0:
                raise self.error(f"{name} has no uri and the file has no GLB binary chunk for it")
            data = self._bin
        elif not isinstance(uri, str):
            raise self.error(f"{name}.uri must be a string, got {type(uri).__name__}")
        elif uri.startswith("data:"):
            data = self._data_uri(uri, name)
        else:
            data = self._file_uri(uri, name, length)
        if len(data) < length:
            raise self.error(f"{name}.byteLength = {length}, but only {len(data)} bytes are present")
        self._buffers[index] = data[:length]
        return self._buffers[index]

    def _data_uri(self, uri: str, name: str) -> bytes:
        head, sep, payload = uri.partition(",")
        if not sep or not head.endswith(";base64"):
            raise self.error(f"{name}.uri: only base64 data: URIs are read")
        try:
            return base64.b64decode(payload, validate=True)
        except (binascii.Error, ValueError):
            raise self.error(f"{name}.uri: the base64 data is damaged") from None

    def _file_uri(self, uri: str, name: str, length: int) -> bytes:
        """A relative URI inside the file's folder (no scheme, no absolute path, no ``..``)."""
        if _SCHEME.match(uri):
            raise self.error(f"{name}.uri {uri[:60]!r}: only data: URIs and relative file names are read "
                             "(no other scheme, never the network)")
        rel = urllib.parse.unquote(uri)
        parts = re.split(r"[/\\]", rel)
        if rel.startswith(("/", "\\")) or ".." in parts or "\x00" in rel or not rel.strip():
            raise self.error(f"{name}.uri {uri[:60]!r} must be a relative path inside the file's folder")
        folder = self.path.resolve().parent
        target = (folder / rel).resolve()
        if folder not in target.parents:
            raise self.error(f"{name}.uri {uri[:60]!r} resolves outside the file's folder")
        try:
            size = target.stat().st_size
            if size < length:
                raise self.error(f"{name}.byteLength = {length}, but {rel} has {size} bytes")
            with open(target, "rb") as fh:
                return fh.read(length)
        except OSError as e:
            raise self.error(f"{name}.uri {rel!r} cannot be read ({e.strerror or e})") from None

    # -- accessors ---------------------------------------------------------------------------
    def accessor(self, index: Any, where: str = "") -> np.ndarray:
        """Accessor ``index`` as float64 ``(count, width)`` (normalised integers mapped to
        [0, 1] / [-1, 1]), every bound checked before reading; float components must be finite."""
        acc = self.item("accessors", index, where)
        name = f"accessors[{index}]"
        if "sparse" in acc:
            raise self.error(f"{name} is sparse (not supported)")
        ctype = acc.get("componentType")
        if isinstance(ctype, bool) or not isinstance(ctype, int) or ctype not in COMPONENT_DTYPES:
            raise self.error(f"{name}.componentType = {ctype!r:.40} is not a glTF component type")
        kind = acc.get("type")
        if not isinstance(kind, str) or kind not in TYPE_WIDTHS:
            raise self.error(f"{name}.type = {kind!r:.40} is not a glTF accessor type")
        dt = np.dtype(COMPONENT_DTYPES[ctype])
        if kind in ("MAT2", "MAT3") and dt.itemsize < 4:
            raise self.error(f"{name}: {kind} of {dt.itemsize}-byte components (column padding) is not supported")
        width = TYPE_WIDTHS[kind]
        count = self.integer(acc, "count", name, low=1)
        offset = self.integer(acc, "byteOffset", name, default=0)
        if offset % dt.itemsize:
            raise self.error(f"{name}.byteOffset = {offset} is not a multiple of the component size {dt.itemsize}")
        normalized = acc.get("normalized", False)
        if not isinstance(normalized, bool):
            raise self.error(f"{name}.normalized must be true or false, got {normalized!r:.40}")
        if "bufferView" not in acc:
            raise self.error(f"{name} has no bufferView (all-zero accessors are not supported)")
        bv_index = acc["bufferView"]
        bv = self.item("bufferViews", bv_index, f"{name}.bufferView")
        bv_name = f"bufferViews[{bv_index}]"
        bv_offset = self.integer(bv, "byteOffset", bv_name, default=0)
        bv_length = self.integer(bv, "byteLength", bv_name, low=1)
        elem = dt.itemsize * width
        stride = self.integer(bv, "byteStride", bv_name, default=elem, low=1)
        if stride < elem:
            raise self.error(f"{bv_name}.byteStride = {stride} is smaller than the element size {elem} of {name}")
        need = offset + stride * (count - 1) + elem
        if need > bv_length:
            raise self.error(f"{name} needs bytes 0..{need} of {bv_name}, which has {bv_length}")
        buf_index = bv.get("buffer")
        self.item("buffers", buf_index, f"{bv_name}.buffer")
        buf_length = self.integer(self.json["buffers"][buf_index], "byteLength", f"buffers[{buf_index}]", low=1)
        if bv_offset + bv_length > buf_length:
            raise self.error(f"{bv_name} (bytes {bv_offset}..{bv_offset + bv_length}) is outside "
                             f"buffers[{buf_index}] ({buf_length} bytes)")
        buf = self.buffer(buf_index, f"{bv_name}.buffer")
        raw = np.ndarray((count, width), dtype=dt, buffer=buf, offset=bv_offset + offset, strides=(stride, dt.itemsize))
        with np.errstate(invalid="ignore"):  # a signalling NaN in the file: refused just below
            a = raw.astype(np.float64)
        if ctype == 5126:
            bad = ~np.isfinite(a).all(axis=1)
            if bad.any():
                raise self.error(f"{name}[{int(np.argmax(bad))}] is not finite (NaN or infinity)")
        elif normalized:
            a = np.maximum(a / _NORMALISED.get(ctype, 1.0), -1.0) if ctype in _NORMALISED else a
        return a


# --------------------------------------------------------------------------------------------
# Node hierarchy and animation channels (read by quatcurve.clip)
# --------------------------------------------------------------------------------------------
#: The channel paths that animate a node's transform (``weights``, morph targets, and
#: ``pointer``, KHR_animation_pointer, are skipped).
TRS_PATHS = ("translation", "rotation", "scale")
#: The glTF sampler interpolations.
INTERPOLATIONS = ("STEP", "LINEAR", "CUBICSPLINE")
#: How far from 1 the norm of a rotation (a key value or a node's rest rotation) may be in a file
#: (float32 and normalised 8-bit storage round to well within this).
ROTATION_NORM_TOLERANCE = 1e-2
#: How far from orthonormal a node matrix's rotation part may be (JSON decimals round it).
MATRIX_TOLERANCE = 1e-4
_FLOAT = 5126


class AnimatedChannel(NamedTuple):
    """One channel of an animation as stored: ``times`` (k,), ``values`` (k, w) or for
    ``CUBICSPLINE`` (k, 3, w) = [in-tangent, value, out-tangent]; ``sampler`` is the JSON path of its
    sampler (``animations[0].samplers[2]``), for messages."""

    node: int
    path: str
    interpolation: str
    times: np.ndarray
    values: np.ndarray
    sampler: str


def _numbers(doc: "GltfDocument", obj: Dict[str, Any], field: str, where: str, n: int) -> Optional[np.ndarray]:
    """``obj[field]`` as ``n`` finite numbers (``None`` when absent)."""
    if field not in obj:
        return None
    v = obj[field]
    ok = isinstance(v, list) and len(v) == n and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)
    a = np.asarray(v, dtype=float) if ok else None
    if a is None or not np.isfinite(a).all():
        raise doc.error(f"{where}.{field} must be {n} finite numbers, got {v!r:.80}")
    return a


def _check_unit(doc: "GltfDocument", q: np.ndarray, where: str) -> None:
    """Rows of ``q`` must have a norm within ``ROTATION_NORM_TOLERANCE`` of 1 (``where[i]`` names a bad one)."""
    norm = np.sqrt(np.einsum("...i,...i->...", q, q))
    off = ~(np.abs(norm - 1.0) <= ROTATION_NORM_TOLERANCE)
    if off.any():
        i = int(np.argmax(off))
        raise doc.error(f"{where}[{i}] has norm {norm[i]:.6g}, not a unit quaternion "
                        f"(|norm - 1| > {ROTATION_NORM_TOLERANCE})")


def _decompose(doc: "GltfDocument", m: np.ndarray, where: str) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A node ``matrix`` (16 numbers, column-major) as translation, rotation (x, y, z, w) and scale;
    it must be a TRS (no shear, no projection), as the spec requires."""
    from scipy.spatial.transform import Rotation

    M = m.reshape(4, 4).T
    if np.abs(M[3] - [0.0, 0.0, 0.0, 1.0]).max() > MATRIX_TOLERANCE:
        raise doc.error(f"{where}.matrix has last row {M[3].tolist()}, not (0, 0, 0, 1): not a TRS transform")
    L = M[:3, :3]
    scale = np.linalg.norm(L, axis=0)
    if not (scale > 0).all():
        raise doc.error(f"{where}.matrix has a zero column (scale 0): its rotation cannot be recovered")
    if np.linalg.det(L) < 0:
        scale[0] = -scale[0]
    R = L / scale
    if np.abs(R.T @ R - np.eye(3)).max() > MATRIX_TOLERANCE:
        raise doc.error(f"{where}.matrix has shear (its columns are not orthogonal): not a TRS transform")
    return M[:3, 3].copy(), Rotation.from_matrix(R).as_quat(), scale


def _hierarchy(doc: "GltfDocument") -> Tuple[List[str], np.ndarray, np.ndarray]:
    """Every node: names (``node{i}`` when unnamed), parents (−1 for roots; a node listed as the
    child of two nodes is refused) and rest transforms as rows ``(translation, rotation x y z w,
    scale)`` of shape (n, 10), from ``translation``/``rotation``/``scale`` or a ``matrix``."""
    nodes = doc.array("nodes")
    n = len(nodes)
    names, parents = [], np.full(n, -1, dtype=np.int64)
    rest = np.zeros((n, 10))
    rest[:, 6:10] = [1.0, 1.0, 1.0, 1.0]
    for i in range(n):
        node = doc.item("nodes", i)
        where = f"nodes[{i}]"
        name = node.get("name")
        names.append(name if isinstance(name, str) else f"node{i}")
        kids = node.get("children", [])
        if not isinstance(kids, list):
            raise doc.error(f"{where}.children must be an array of node indices")
        for j, c in enumerate(kids):
            doc.item("nodes", c, f"{where}.children[{j}]")
            if parents[c] != -1:
                raise doc.error(f"{where}.children[{j}] = {c}: nodes[{c}] is already a child of nodes[{parents[c]}] "
                                "(a node has at most one parent)")
            parents[c] = i
        m = _numbers(doc, node, "matrix", where, 16)
        if m is not None:
            if any(k in node for k in TRS_PATHS):
                raise doc.error(f"{where} has both a matrix and translation/rotation/scale")
            t, r, s = _decompose(doc, m, where)
        else:
            t, r, s = (_numbers(doc, node, k, where, w) for k, w in (("translation", 3), ("rotation", 4), ("scale", 3)))
            if r is not None:
                _check_unit(doc, r[None, :], f"{where}.rotation")
        for a, lo, hi in ((t, 0, 3), (r, 3, 7), (s, 7, 10)):
            if a is not None:
                rest[i, lo:hi] = a
    return names, parents, rest


def _animation(doc: "GltfDocument", animation: Any) -> Tuple[Optional[str], List[AnimatedChannel]]:
    """The name and node channels (translation, rotation, scale) of animation ``animation``, every
    reference and accessor checked and named by its JSON path; the values of the times and keys
    (order, counts against the interpolation) are the core's to check, named by the caller."""
    anims = doc.array("animations")
    if isinstance(animation, bool) or not isinstance(animation, (int, np.integer)) or not 0 <= animation < len(anims):
        raise ValueError(f"animation = {animation!r}: {doc.path} has {len(anims)} animation(s)")
    a = int(animation)
    anim = doc.item("animations", a)
    where = f"animations[{a}]"
    samplers, channels = anim.get("samplers", []), anim.get("channels", [])
    for key, v in (("samplers", samplers), ("channels", channels)):
        if not isinstance(v, list):
            raise doc.error(f"{where}.{key} must be an array")
    data: Dict[int, np.ndarray] = {}  # accessors read once (samplers share their inputs)

    def accessor(index: Any, field: str, kinds: Tuple[str, ...], rotation: bool) -> np.ndarray:
        acc = doc.item("accessors", index, field)
        ok = acc.get("type") in kinds and (acc.get("componentType") == _FLOAT or (
            rotation and acc.get("normalized", False) and acc.get("componentType") in _NORMALISED))
        if not ok:
            want = "float or normalized integer" if rotation else "float"
            raise doc.error(f"{field}: accessors[{index}] must be {' or '.join(kinds)} of {want} components, got "
                            f"{acc.get('type')} of componentType {acc.get('componentType')}")
        if index not in data:
            data[index] = doc.accessor(index, field)
        return data[index]

    out: List[AnimatedChannel] = []
    seen: Dict[Tuple[int, str], int] = {}
    for c, ch in enumerate(channels):
        cw = f"{where}.channels[{c}]"
        if not isinstance(ch, dict) or not isinstance(ch.get("target"), dict):
            raise doc.error(f"{cw} must be an object with a target object")
        target = ch["target"]
        path = target.get("path")
        if path in ("weights", "pointer"):
            continue
        if path not in TRS_PATHS:
            raise doc.error(f"{cw}.target.path = {path!r:.40} is not 'translation', 'rotation', 'scale' or 'weights'")
        if "node" not in target:  # the spec: such a channel is ignored
            continue
        node = target["node"]
        doc.item("nodes", node, f"{cw}.target.node")
        if (node, path) in seen:
            raise doc.error(f"{cw} animates nodes[{node}].{path}, as {where}.channels[{seen[node, path]}] does "
                            "(a target is animated at most once per animation)")
        seen[node, path] = c
        s = ch.get("sampler")
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < len(samplers):
            raise doc.error(f"{cw}.sampler = {s!r:.20} is not an index into {where}.samplers (it has {len(samplers)})")
        smp = samplers[s]
        sw = f"{where}.samplers[{s}]"
        if not isinstance(smp, dict):
            raise doc.error(f"{sw} must be an object")
        interp = smp.get("interpolation", "LINEAR")
        if interp not in INTERPOLATIONS:
            raise doc.error(f"{sw}.interpolation = {interp!r:.40} is not 'STEP', 'LINEAR' or 'CUBICSPLINE'")
        times = accessor(smp.get("input"), f"{sw}.input", ("SCALAR",), False)[:, 0]
        rot = path == "rotation"
        w = 4 if rot else 3
        values = accessor(smp.get("output"), f"{sw}.output", ("VEC4",) if rot else ("VEC3",), rot)
        per_key = 3 if interp == "CUBICSPLINE" else 1
        if len(values) != per_key * len(times):
            how = f"3 (in-tangent, value, out-tangent) x {len(times)}" if per_key == 3 else f"{len(times)}"
            raise doc.error(f"{sw}.output has {len(values)} elements; {interp} needs {how} = {per_key * len(times)} "
                            f"for the {len(times)} keys of {sw}.input")
        values = values.reshape(len(times), 3, w) if per_key == 3 else values
        if rot:
            _check_unit(doc, values[:, 1] if per_key == 3 else values, f"{sw}.output (key values)")
        out.append(AnimatedChannel(int(node), path, interp, times, values, sw))
    if not out:
        raise doc.error(f"{where} has no translation, rotation or scale channel")
    name = anim.get("name")
    return (name if isinstance(name, str) else None), out
