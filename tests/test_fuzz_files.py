"""Byte-level fuzzing of the file readers (hypothesis): glTF animation (.gltf JSON and .glb), glTF,
OBJ and PLY meshes, motion CSV. Valid files written by our own writers are damaged (truncated, bits
flipped, JSON fields edited: counts, offsets, strides, indices, URIs with ``..``, absolute paths,
``http:``), then read: each read either gives a sound result (finite, strictly increasing times,
unit quaternions, faces pointing at vertices that exist) or raises ``ValueError`` naming the file;
never another exception, never a file outside the folder, never the network.

Bounded by the hypothesis profile of conftest.py (``QUATCURVE_FUZZ=long`` for a long run).
"""

import json
import shutil
import socket
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, note
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve import export as ex

# -- valid files, written once ------------------------------------------------------------------
_DIR = Path(tempfile.mkdtemp(prefix="quatcurve-fuzz-files-"))
_MOTION = qc.RigidMotion.bspline(np.cumsum(np.ones((5, 3)), axis=0),
                                 Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 1, 2.5], [1, 1, 1]]))
_VERTS, _FACES = ex.box_mesh()


def _valid(name):
    path = _DIR / "valid" / name
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        suffix = path.suffix
        if name.startswith("anim"):
            ex.write_gltf_animation(path, _MOTION, times=np.linspace(0, 4, 9))
        elif name.startswith("ascii"):
            ex.write_ply(path, _VERTS, _FACES, binary=False)
        elif suffix == ".csv":
            t, p, q = _MOTION.sample(7)
            ex.write_poses_csv(path, t, p, q)
        else:
            ex.write_mesh(path, _VERTS, _FACES)
    return path.read_bytes()


ANIMATIONS = ["anim.glb", "anim.gltf"]
MESHES = ["mesh.glb", "mesh.gltf", "mesh.obj", "mesh.ply", "ascii.ply"]


@pytest.fixture(autouse=True)
def no_network(monkeypatch):
    """Readers never touch the network: any socket is a test failure."""

    def refuse(*args, **kwargs):
        raise AssertionError("a reader opened a network socket")

    monkeypatch.setattr(socket, "socket", refuse)
    monkeypatch.setattr(socket, "create_connection", refuse)


# -- mutations ----------------------------------------------------------------------------------
def _split_glb(data):
    """(json dict, bin bytes) of a valid GLB."""
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    rest = data[20 + n:]
    return doc, rest[8:8 + struct.unpack_from("<I", rest, 0)[0]] if len(rest) >= 8 else b""


def _join_glb(doc, blob):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    blob += b"\0" * (-len(blob) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(blob), 0x004E4942) + blob
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


FIELD_VALUES = [-1, 0, 1, 3, 7, 2**31, 2**64, 10**12, 5130, 5126, "SCALAR", "VEC4", "x", None, 1.5, True, [], {},
                float("nan")]
BAD_URIS = ["../outside.bin", "../../etc/passwd", "/etc/passwd", "http://example.com/x.bin", "https://x/y.bin",
            "file:///etc/passwd", "C:\\\\x.bin", "%2e%2e/outside.bin", "sub/../../outside.bin", "data:,abc",
            "data:application/octet-stream;base64,!!!", "missing.bin", "", "inside.bin"]


@st.composite
def edited_json(draw, doc):
    """``doc`` with 1-3 fields of its accessors / bufferViews / buffers / samplers / channels /
    meshes / nodes set to odd values (or a buffer URI set to an escaping, remote or missing one)."""
    doc = json.loads(json.dumps(doc))
    uri_edit = None
    for _ in range(draw(st.integers(1, 3))):
        section = draw(st.sampled_from(["accessors", "bufferViews", "buffers", "animations", "meshes", "nodes",
                                        "buffers-uri"]))
        if section == "buffers-uri":
            uri_edit = draw(st.sampled_from(BAD_URIS))
            doc["buffers"][0]["uri"] = uri_edit
            continue
        items = doc.get(section) or [{}]
        item = items[draw(st.integers(0, len(items) - 1))]
        if section == "animations":
            sub = draw(st.sampled_from(["samplers", "channels"]))
            arr = item.get(sub) or [{}]
            item = arr[draw(st.integers(0, len(arr) - 1))]
        elif section == "meshes":
            item = item.get("primitives", [{}])[0]
        keys = sorted(item) + ["count", "byteOffset", "byteStride", "bufferView", "componentType", "type",
                               "normalized", "byteLength", "input", "output", "interpolation", "sampler",
                               "indices", "rotation", "translation", "mode"]
        key = draw(st.sampled_from(keys))
        value = draw(st.sampled_from(FIELD_VALUES + ["STEP", "CUBICSPLINE", "BOGUS", [0, 0, 0, 0], [1, 0, 0]]))
        if value is None:
            item.pop(key, None)
        else:
            item[key] = value
    return doc, uri_edit


@st.composite
def damaged_file(draw, name):
    """(bytes, description, uri edit) of the valid file ``name`` after one kind of damage."""
    data = _valid(name)
    kind = draw(st.sampled_from(["truncate", "flip", "fields", "fields", "splice"]))
    if kind == "truncate":
        return data[:draw(st.integers(0, max(len(data) - 1, 0)))], kind, None
    if kind == "flip":
        b = bytearray(data)
        for _ in range(draw(st.integers(1, 8))):
            i = draw(st.integers(0, len(b) - 1))
            b[i] ^= 1 << draw(st.integers(0, 7))
        return bytes(b), kind, None
    if kind == "splice":  # a run of bytes replaced by digits / junk (text formats: numbers edited)
        i = draw(st.integers(0, len(data)))
        junk = draw(st.sampled_from([b"-1", b"1e309", b"nan", b"99999999999", b"\xff\xfe", b"0", b" ", b"\n",
                                     b"4294967295", b"-2147483648"]))
        return data[:i] + junk + data[i + draw(st.integers(0, 6)):], kind, None
    if name.endswith(".glb"):
        doc, blob = _split_glb(data)
        doc, uri = draw(edited_json(doc))
        return _join_glb(doc, blob), "fields", uri
    if name.endswith(".gltf"):
        doc, uri = draw(edited_json(json.loads(data)))
        return json.dumps(doc).encode(), "fields", uri
    if name.endswith(".ply"):  # header counts edited
        text = data.replace(b"element vertex 8", b"element vertex " + str(draw(st.sampled_from(
            [0, 7, 9, 10**12, -1]))).encode())
        return text.replace(b"element face 12", b"element face " + str(draw(st.sampled_from(
            [0, 11, 13, 10**12]))).encode()), "fields", None
    if name.endswith(".obj"):  # a face index edited
        return data.replace(b"f 1 2 4", b"f 1 2 " + str(draw(st.sampled_from([0, 9, -9, 10**20]))).encode()), \
            "fields", None
    return data, "none", None


def _place(data, name):
    """The damaged file in a fresh folder whose parent holds ``outside.bin`` (a reader that
    escapes the folder would find it) and which itself holds ``inside.bin``."""
    root = Path(tempfile.mkdtemp(dir=_DIR))
    (root / "outside.bin").write_bytes(b"\0" * 4096)
    folder = root / "case"
    folder.mkdir()
    (folder / "inside.bin").write_bytes(b"\0" * 4096)
    path = folder / name
    path.write_bytes(data)
    return root, path


def _read_or_refuse(read, path):
    """``read(path)``, or ``None`` when it raised a ValueError naming the file; any other exception
    fails the test."""
    try:
        return read(path)
    except ValueError as e:
        note(f"ValueError: {e}")
        assert str(path) in str(e) or path.name in str(e), f"the error does not name the file: {e}"
        return None


ESCAPING = ("..", "/etc", "http", "file:", "C:")


# -- tests --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ANIMATIONS)
@given(data=st.data())
def test_fuzz_gltf_animation_reader(name, data):
    raw, kind, uri = data.draw(damaged_file(name))
    root, path = _place(raw, name)
    try:
        k = _read_or_refuse(ex.read_gltf_animation, path)
        if uri is not None and any(s in uri for s in ESCAPING):
            assert k is None, f"a buffer URI {uri!r} outside the folder was followed"
        if k is not None:
            n = len(k.times)
            assert n >= 1 and k.positions.shape == (n, 3) and k.quats.shape == (n, 4)
            assert np.isfinite(k.times).all() and (np.diff(k.times) > 0).all(), "times not finite and increasing"
            assert np.isfinite(k.positions).all()
            assert np.isfinite(k.quats).all() and np.allclose(np.linalg.norm(k.quats, axis=1), 1.0)
    finally:
        shutil.rmtree(root, ignore_errors=True)


@pytest.mark.parametrize("name", MESHES)
@given(data=st.data())
def test_fuzz_mesh_reader(name, data):
    raw, kind, uri = data.draw(damaged_file(name))
    root, path = _place(raw, name)
    try:
        out = _read_or_refuse(ex.read_mesh, path)
        if uri is not None and any(s in uri for s in ESCAPING):
            assert out is None, f"a buffer URI {uri!r} outside the folder was followed"
        if out is not None:
            v, f = out
            assert v.ndim == 2 and v.shape[1] == 3 and np.isfinite(v).all()
            assert f.ndim == 2 and f.shape[1] == 3 and f.dtype.kind == "i"
            assert f.size == 0 or (f.min() >= 0 and f.max() < len(v)), "a face points at a missing vertex"
    finally:
        shutil.rmtree(root, ignore_errors=True)


@given(data=st.data())
def test_fuzz_motion_csv_reader(data):
    raw, kind, _ = data.draw(damaged_file("poses.csv"))
    root, path = _place(raw, "poses.csv")
    try:
        out = _read_or_refuse(ex.read_motion_csv, path)
        if out is not None:
            t, p, q = out
            n = len(t)
            assert p.shape == (n, 3) and q.shape == (n, 4)
            assert np.isfinite(t).all() and (np.diff(t) > 0).all()
            assert np.isfinite(p).all() and np.isfinite(q).all() and (np.linalg.norm(q, axis=1) > 0).all()
    finally:
        shutil.rmtree(root, ignore_errors=True)
