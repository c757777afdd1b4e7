"""Writing glTF 2.0 files as their JSON document plus binary data: new files, and copies of
existing files with data added and everything that was there left as it was.

A :class:`GltfWriter` holds the document (a ``dict``) and the bytes new accessors go to:

- a new file (:meth:`GltfWriter.new`): buffer 0, stored as the GLB ``BIN`` chunk (``.glb``) or
  as a base64 ``data:`` URI (``.gltf``);
- a copy of a ``.glb`` (:meth:`GltfWriter.copy_of`): new data is appended to the ``BIN`` chunk
  (buffer 0) after its bytes, 4-byte aligned, and ``buffers[0].byteLength`` grows — the only
  existing value that changes; a ``.glb`` without a ``BIN`` chunk for buffer 0 gets a new
  ``data:`` buffer; other chunks are kept, in order, byte for byte;
- a copy of a ``.gltf``: new data goes to a new buffer with a ``data:`` URI, so every existing
  JSON object is unchanged and no file but the output is written.

New objects (buffer views, accessors, animations) are appended to their arrays, so every
existing index stays valid. The target is read with :class:`quatcurve._gltf_read.GltfDocument`
(sizes and URIs checked; every buffer is read once to prove it is whole).
"""

from __future__ import annotations

import base64
import json
import struct
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from ._gltf_read import GltfDocument

__all__ = ["GltfWriter", "FLOAT", "UNSIGNED_INT", "ARRAY_BUFFER", "ELEMENT_ARRAY_BUFFER"]

FLOAT, UNSIGNED_INT = 5126, 5125
ARRAY_BUFFER, ELEMENT_ARRAY_BUFFER = 34962, 34963
_TYPES = {1: "SCALAR", 2: "VEC2", 3: "VEC3", 4: "VEC4"}
_DATA_URI = "data:application/octet-stream;base64,"
_JSON, _BIN = 0x4E4F534A, 0x004E4942


def _align(n: int) -> int:
    return (n + 3) & ~3


def _glb_chunks(data: bytes) -> List[Tuple[int, bytes]]:
    """The chunks ``(type, bytes)`` of a GLB file whose layout :class:`GltfDocument` has checked."""
    length = struct.unpack_from("<I", data, 8)[0]
    pos, out = 12, []
    while pos + 8 <= length:
        size, kind = struct.unpack_from("<II", data, pos)
        out.append((kind, data[pos + 8: pos + 8 + size]))
        pos += 8 + size
    return out


class GltfWriter:
    """A glTF document being written (see the module doc). ``doc``: the JSON document;
    ``accessor`` adds data, ``save`` writes the file."""

    def __init__(self, doc: Dict[str, Any], binary: bool, bin_chunk: Optional[bytes], buffer: int,
                 other_chunks: List[Tuple[int, bytes]], own: bool) -> None:
        self.doc, self.binary, self.own = doc, binary, own
        self.buffer = buffer  # the buffer new data goes to
        self.data = bytearray(bin_chunk if bin_chunk is not None else b"")
        self.in_bin = bin_chunk is not None  # new data extends the GLB BIN chunk (buffer 0)
        self.other_chunks = other_chunks
        self.start = len(self.data)

    @classmethod
    def new(cls, binary: bool) -> "GltfWriter":
        """An empty document (``asset`` only) whose buffer 0 will hold all data."""
        doc = {"asset": {"version": "2.0", "generator": "quatcurve"}, "buffers": [{"byteLength": 0}]}
        return cls(doc, binary, b"", 0, [], own=True)

    @classmethod
    def copy_of(cls, path: Path) -> "GltfWriter":
        """The document of the existing file ``path`` (``.glb`` or ``.gltf``), checked by
        :class:`GltfDocument`, ready to have data appended."""
        gd = GltfDocument(path)
        for i in range(len(gd.array("buffers"))):
            gd.buffer(i)  # every size and URI checked; external files read once
        doc = gd.json
        raw = path.read_bytes()
        binary = raw[:4] == b"glTF"
        chunks = _glb_chunks(raw) if binary else []
        buffers = doc.get("buffers")
        bin_index = next((i for i, (k, _) in enumerate(chunks) if k == _BIN), None)
        if binary and bin_index is not None and buffers and isinstance(buffers[0], dict) and "uri" not in buffers[0]:
            bin_chunk = chunks[bin_index][1]
            others = [c for i, c in enumerate(chunks) if i not in (0, bin_index)]
            return cls(doc, True, bin_chunk, 0, others, own=False)
        if binary and bin_index is None and not buffers:
            doc["buffers"] = [{"byteLength": 0}]  # a GLB without data: buffer 0 becomes its BIN chunk
            return cls(doc, True, b"", 0, chunks[1:], own=False)
        doc.setdefault("buffers", []).append({"byteLength": 0})
        writer = cls(doc, binary, None, len(doc["buffers"]) - 1, chunks[1:], own=False)
        writer.in_bin = False
        return writer

    def _append(self, key: str, obj: Dict[str, Any]) -> int:
        items = self.doc.setdefault(key, [])
        items.append(obj)
        return len(items) - 1

    def accessor(self, arr: np.ndarray, component: int = FLOAT, target: Optional[int] = None,
                 minmax: bool = False) -> int:
        """Adds ``arr`` (count, width) or (count,) as a new buffer view and accessor (float32 or
        uint32 little-endian; ``minmax`` records exact ``min``/``max``); returns the accessor index."""
        dtype = "<f4" if component == FLOAT else "<u4"
        a = np.ascontiguousarray(arr, dtype=dtype)
        flat = a.reshape(len(a), -1)
        while len(self.data) % 4:
            self.data.append(0)
        view = {"buffer": self.buffer, "byteOffset": len(self.data), "byteLength": a.nbytes}
        if target is not None:
            view["target"] = target
        self.data += a.tobytes()
        acc: Dict[str, Any] = {"bufferView": self._append("bufferViews", view), "componentType": component,
                               "count": len(a), "type": _TYPES[flat.shape[1]]}
        if minmax:
            py = float if component == FLOAT else int
            acc["min"] = [py(x) for x in flat.min(axis=0)]
            acc["max"] = [py(x) for x in flat.max(axis=0)]
        return self._append("accessors", acc)

    def add(self, key: str, obj: Dict[str, Any]) -> int:
        """Appends ``obj`` to the top-level array ``key``; returns its index."""
        return self._append(key, obj)

    def encode(self) -> bytes:
        """The file's bytes (GLB or JSON text)."""
        doc = self.doc
        buf = doc["buffers"][self.buffer]
        buf["byteLength"] = len(self.data)
        embed = not self.in_bin or (self.own and not self.binary)
        if embed:
            buf["uri"] = _DATA_URI + base64.b64encode(bytes(self.data)).decode("ascii")
        if not self.binary:
            return json.dumps(doc, indent=1, ensure_ascii=False).encode("utf-8")
        text = json.dumps(doc, separators=(",", ":"), ensure_ascii=False).encode("utf-8")
        chunks = [(_JSON, text + b" " * (_align(len(text)) - len(text)))]
        if self.in_bin:
            chunks.append((_BIN, bytes(self.data) + b"\0" * (_align(len(self.data)) - len(self.data))))
        chunks += self.other_chunks
        body = b"".join(struct.pack("<II", len(c), kind) + c for kind, c in chunks)
        return struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body

    def save(self, path: Path) -> Path:
        path.write_bytes(self.encode())
        return path


def relative_uris(doc: Dict[str, Any]) -> List[str]:
    """``"buffers[i].uri"`` / ``"images[i].uri"`` entries that name files (not ``data:`` URIs)."""
    out = []
    for key in ("buffers", "images"):
        items = doc.get(key)
        for i, item in enumerate(items if isinstance(items, list) else []):
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                out.append(f"{key}[{i}].uri {uri[:60]!r}")
    return out


def check_written(path: Path, expected: Dict[int, np.ndarray]) -> None:
    """Reads ``path`` back with :class:`GltfDocument` and checks that accessor ``i`` holds
    ``expected[i]`` exactly (as float32); ``RuntimeError`` otherwise (a writer bug)."""
    doc = GltfDocument(path)
    for index, want in expected.items():
        got = doc.accessor(index)
        w = np.asarray(want, dtype=np.float32).astype(np.float64).reshape(got.shape[0], -1)
        if got.shape != w.shape or not np.array_equal(got, w):
            raise RuntimeError(f"{path}: accessors[{index}] read back differs from what was written")
