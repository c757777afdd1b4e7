"""Fuzz of the CSV/JSON keyframe readers and of the command line's argument handling (issue 16).

Readers: valid files mutated (truncation, byte flips, inserted tokens, huge and non-finite
numbers, deep nesting, BOMs, CRLF) must read correctly (finite times, unit quaternions, one
position per row) or raise :class:`KeyframeError` (a ValueError) whose message starts with
``PATH:LINE:COL:`` (a line of the file) or ``PATH:`` for the file as a whole; any other
exception fails. Command line: ``main(argv)`` in this process with hostile flag values returns 0
or 2 with one line on stderr, never 1 (an internal error) or an exception.

Bounded by default (about 10 s in all here); ``QUATCURVE_FUZZ=long`` runs 20 times as many
examples, randomised. The settings are local to this file (not a profile in conftest.py).
"""

import atexit
import contextlib
import io
import os
import re
import shutil
import tempfile
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import quatcurve.cli.animate as animate_cmd
import quatcurve.cli.eval_cmd as eval_cmd
from quatcurve.cli import main
from quatcurve.keyframes import KeyframeError, read_keyframes

LONG = os.environ.get("QUATCURVE_FUZZ") == "long"


def fuzz_settings(default):
    return settings(max_examples=default * (20 if LONG else 1), deadline=None, derandomize=not LONG,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


WORK = Path(tempfile.mkdtemp(prefix="quatcurve-fuzz-"))  # hypothesis examples cannot take tmp_path
atexit.register(shutil.rmtree, WORK, ignore_errors=True)

VALID = {
    "quat.csv": "# comment\nt,qx,qy,qz,qw\n0,0,0,0,1\n0.5,0.1,0.2,0.3,0.9\n1,-0.5,0.5,0.5,0.5\n1.5,0,0,1,0\n",
    "rotvec.csv": "t,rx,ry,rz,wx,wy,wz\n0,0,0,0,0,0,1\n1,0.3,-0.2,1.5,2,0,0\n",
    "pose.csv": "t,x,y,z,qx,qy,qz,qw,extra\r\n0,0,0,0,0,0,0,1,a\r\n\r\n1,1,2,3,0,0.6,0,0.8,b\r\n2,0,1,0,0,0,0.6,0.8,c\r\n",
    "list.json": '[{"t": 0, "rx": 0, "ry": 0, "rz": 0},\n {"t": 1.5, "rx": 0.1, "ry": -2e-3, "rz": 1}]',
    "object.json": '{"keyframes": [\n  {"t": 0, "qx": 0, "qy": 0, "qz": 0, "qw": 1, "x": 1, "y": 2, "z": 3},\n'
                   '  {"t": 2, "qx": 0.6, "qy": 0, "qz": 0, "qw": 0.8, "x": 0, "y": 0, "z": 0}\n], "note": "ok"}',
}

TOKENS = [",", "\n", "\r\n", "\r", " ", "nan", "NaN", "inf", "-inf", "Infinity", "1e999", "-1e308", "1e-400",
          "4e-320", "1_0", "0x10", "١", "[", "]", "{", "}", '"', ":", "\\", "\ufeff", "\x00", "#", "t", "qx",
          "rx", "wz", "x", '"t"', '"t": 1,', "true", "null", "[1]", "{}", "1" * 400, "9" * 5000, "[" * 3000,
          "{\"a\":" * 1500, "é", "\ud800", "\u2028", "\x85", "\x0c"]


@st.composite
def mutated(draw):
    name = draw(st.sampled_from(sorted(VALID)))
    data = VALID[name].encode("utf-8")
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["truncate", "flip", "insert", "insert", "number", "delete", "nest", "bom"]))
        at = draw(st.integers(0, len(data)))
        if op == "truncate":
            data = data[:at]
        elif op == "flip" and data:
            i = min(at, len(data) - 1)
            data = data[:i] + bytes([data[i] ^ draw(st.integers(1, 255))]) + data[i + 1:]
        elif op == "insert":
            tok = draw(st.sampled_from(TOKENS)).encode("utf-8", "surrogatepass")
            data = data[:at] + tok + data[at:]
        elif op == "number":  # replace the next number with an extreme one
            m = re.compile(rb"-?[0-9]+(\.[0-9]+)?").search(data, at)
            if m:
                big = draw(st.sampled_from([b"1e308", b"-1.7e308", b"1e309", b"5e-324", b"0", b"-0", b"1e-310",
                                            b"123456789012345678901234567890", b"1e160"]))
                data = data[:m.start()] + big + data[m.end():]
        elif op == "delete":
            end = draw(st.integers(at, min(len(data), at + 20)))
            data = data[:at] + data[end:]
        elif op == "nest":
            depth = draw(st.sampled_from([2, 50, 2000]))
            data = b"[" * depth + data + b"]" * depth
        elif op == "bom":
            data = b"\xef\xbb\xbf" + data
    return name, data


def check_read(path: Path, data: bytes):
    path.write_bytes(data)
    try:
        kf = read_keyframes(str(path))
    except KeyframeError as e:
        msg = str(e)
        assert isinstance(e, ValueError)
        if e.line is None:
            assert msg.startswith(f"{path}: "), msg
        else:
            assert msg.startswith(f"{path}:{e.line}:{e.col}: "), msg
            assert 1 <= e.line <= data.count(b"\n") + 1, msg  # a line of the file
            assert e.col >= 1, msg
        assert "\n" not in msg and len(e.message) > 0
        return None
    n = len(kf)
    assert n >= 1 and kf.t.shape == (n,) and kf.quats.shape == (n, 4) and len(kf.positions) == n
    assert np.isfinite(kf.t).all() and np.isfinite(kf.quats).all()
    assert np.allclose(np.linalg.norm(kf.quats, axis=1), 1.0, atol=1e-12)
    for extra in (kf.omega, kf.xyz):
        assert extra is None or (extra.shape == (n, 3) and np.isfinite(extra).all())
    for row in range(n):  # every row knows where it came from
        _, line, col = kf.where(row, "t")
        assert 1 <= line <= data.count(b"\n") + 1 and col >= 1
    return kf


@pytest.mark.parametrize("name", sorted(VALID))
def test_valid_files_read(name):
    kf = check_read(WORK / name, VALID[name].encode())
    assert kf is not None and len(kf) >= 2


@fuzz_settings(400)
@given(mutated())
def test_mutated_keyframe_files_read_or_raise_a_located_value_error(case):
    name, data = case
    check_read(WORK / f"m_{name}", data)


@fuzz_settings(150)
@given(st.binary(max_size=300), st.sampled_from(["b.csv", "b.json", "b.txt"]))
def test_random_bytes(data, name):
    check_read(WORK / name, data)


# --- the command line's argument handling, in-process ------------------------------------------

KEYS = WORK / "keys.csv"
KEYS.write_text("t,x,y,z,rx,ry,rz,wx,wy,wz\n0,0,0,0,0,0,0,0,0,1\n1,1,0,0,0,0.5,0,1,0,0\n"
                "2,1,1,0,0.5,0.5,0,0,0,0\n3,0,1,1,0,0,1,0,2,0\n")

VALUES = st.one_of(
    st.integers(-3, 60).map(str),
    st.integers(-10**40, 10**40).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(1e-3, 10).map(lambda x: f"{x:.3g}"),
    st.sampled_from(["1_5", " 3", "3 ", "0x10", "", "-0", "1e-320", "nan", "+inf", "١٢", "1e999", "4.0", "2",
                     "0,0,0,0,1,2,3,3,3,3", "0,1,nan", "0,1_0", ",", "-", "--samples", "0" * 5000]),
    st.text(max_size=6),
)
EVAL_FLAGS = ["--curve", "--order", "--knots", "--form", "--revolutions", "--samples", "--dt", "--rate-frame",
              "--axis", "--out", "--plot", "--frame", "--debug", "--bogus"]
ANIMATE_FLAGS = ["--curve", "--order", "--fps", "--frames", "--csv", "--mesh", "--debug", "--bogus"]
CHOICES = {"--curve": ["bspline", "bezier", "hermite", "slerp", "interp", "x"], "--form": ["local", "global", "no"],
           "--rate-frame": ["body", "world", "wrold"], "--axis": ["x", "y", "z", "w"],
           "--out": ["o.csv", "o.glb", "o.gltf", "o.txt", "nodir/o.csv", "."], "--plot": ["o.xyz", "o", "nodir/o.png"],
           "--csv": ["m.csv", "nodir/m.csv"], "--mesh": ["nomesh.obj", str(KEYS)]}


@st.composite
def argv(draw):
    command = draw(st.sampled_from(["eval", "animate"]))
    flags = EVAL_FLAGS if command == "eval" else ANIMATE_FLAGS
    args = [command, draw(st.sampled_from([str(KEYS), str(KEYS), "missing.csv", ""]))]
    if command == "animate":
        args += ["--out", draw(st.sampled_from(["o.glb", "o.gltf", "o.txt", "nodir/o.glb"]))]
    for _ in range(draw(st.integers(0, 5))):
        flag = draw(st.sampled_from(flags))
        args.append(flag)
        if flag in ("--debug", "--bogus"):
            continue
        if draw(st.booleans()) and flag in CHOICES:
            args.append(draw(st.sampled_from(CHOICES[flag])))
        else:
            args.append(draw(VALUES))
    return args


@fuzz_settings(100)
@given(argv())
def test_cli_arguments_return_0_or_2_with_one_line(args):
    """Small caps keep each run short (the caps' own errors are tested in test_cli_hardening)."""
    out, err = io.StringIO(), io.StringIO()
    cwd = os.getcwd()
    os.chdir(WORK)
    try:
        with mock.patch.object(eval_cmd, "MAX_SAMPLES", 300), mock.patch.object(animate_cmd, "MAX_SAMPLES", 300), \
                contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            status = main(args)
    finally:
        os.chdir(cwd)
    lines = err.getvalue().splitlines()
    assert status in (0, 2), (args, lines)
    if status == 2 and "--debug" not in args:
        assert len(lines) == 1 and "Traceback" not in lines[0], (args, lines)
