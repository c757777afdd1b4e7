"""The ``quatcurve`` command line: eval output, plots, help, and malformed-file reporting."""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc
from quatcurve.cli import build_parser, main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def read_out(path):
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    header = Path(path).read_text().splitlines()[0]
    assert header == "t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az"
    return data


def test_eval_csv_matches_the_api(tmp_path):
    out = tmp_path / "o.csv"
    assert main(["eval", str(EXAMPLES / "keyframes.csv"), "--samples", "50", "--out", str(out)]) == 0
    d = read_out(out)
    keys = np.loadtxt(EXAMPLES / "keyframes.csv", delimiter=",", comments="#", skiprows=2)
    c = qc.BSpline(keys[:, 1:], t0=keys[0, 0], dt=keys[1, 0] - keys[0, 0])
    assert d.shape == (50, 11)
    assert np.allclose(d[:, 0], np.linspace(*c.domain, 50))
    k = c.kinematics(d[:, 0], 2)
    assert np.allclose(d[:, 1:5], k.q, atol=1e-13)
    assert np.allclose(d[:, 5:8], k.omega, atol=1e-12)
    assert np.allclose(d[:, 8:11], k.alpha, atol=1e-11)


def test_eval_json_slerp_world_dt_to_stdout(capsys):
    assert main(["eval", str(EXAMPLES / "keyframes.json"), "--curve", "slerp", "--dt", "0.25",
                 "--rate-frame", "world"]) == 0
    lines = capsys.readouterr().out.splitlines()
    d = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    assert np.allclose(d[:, 0], np.append(np.arange(0, 3.0, 0.25), 3.0))
    rv = [[0.0, 0.0, 0.0], [0.3, 0.9, 0.1], [1.2, 0.8, -0.4], [1.4, -0.2, -0.9], [0.6, -1.1, -0.3], [-0.4, -0.9, 0.5]]
    c = qc.PiecewiseSlerp([0, 0.4, 1.0, 1.5, 2.3, 3.0], Rotation.from_rotvec(rv))
    assert np.allclose(d[:, 5:8], c.angular_velocity(d[:, 0], frame="world"), atol=1e-12)
    assert np.allclose(d[:, 8:11], 0.0, atol=1e-12)


@pytest.mark.parametrize("curve,extra", [("bezier", []), ("bspline", ["--order", "3", "--knots", "0,0,0,1,2,3,4,5,6,6,6"]),
                                         ("bspline", ["--form", "global", "--order", "5"])])
def test_eval_other_curves(tmp_path, curve, extra):
    out = tmp_path / "o.csv"
    assert main(["eval", str(EXAMPLES / "keyframes.csv"), "--curve", curve, "--samples", "7", "--out", str(out)] + extra) == 0
    d = read_out(out)
    assert d.shape == (7, 11) and np.allclose(np.linalg.norm(d[:, 1:5], axis=1), 1.0)


def test_eval_hermite(tmp_path):
    f = tmp_path / "h.csv"
    f.write_text("t,rx,ry,rz,wx,wy,wz\n0,0,0,0,0,0,20\n2,0,1,0,5,0,0\n")
    out = tmp_path / "o.csv"
    assert main(["eval", str(f), "--curve", "hermite", "--revolutions", "2", "--samples", "5", "--out", str(out)]) == 0
    d = read_out(out)
    assert np.allclose(d[0, 5:8], [0, 0, 20], atol=1e-9) and np.allclose(d[-1, 5:8], [5, 0, 0], atol=1e-9)


def test_eval_plot(tmp_path):
    png = tmp_path / "c.png"
    assert main(["eval", str(EXAMPLES / "keyframes.json"), "--curve", "slerp", "--samples", "60",
                 "--out", str(tmp_path / "o.csv"), "--plot", str(png), "--axis", "z"]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 20000


BAD_FILES = [
    # (name, content, extra args, expected "LINE:COL", message fragment)
    ("notnum.csv", "t,qx,qy,qz,qw\n0,0,0,0,1\n1,x,0,0,1\n", [], "3:3", "qx is not a number"),
    ("fields.csv", "t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,1\n", [], "3:8", "expected 5 fields (t,qx,qy,qz,qw), got 4"),
    ("fields2.csv", "t,qx,qy,qz,qw\n0,0,0,0,1,7\n", [], "2:11", "expected 5 fields (t,qx,qy,qz,qw), got 6"),
    ("nocols.csv", "t,a,b,c\n0,0,0,0\n", [], "1:1", "need rotation columns"),
    ("not.csv", "time,qx,qy,qz,qw\n0,0,0,0,1\n", [], "1:1", "missing column 't'"),
    ("header.csv", "t,q x,qy,qz,qw\n", [], "1:3", "bad column name"),
    ("empty.csv", "# nothing\n", [], "1:1", "empty file"),
    ("norows.csv", "t,rx,ry,rz\n", [], "1:1", "no rows"),
    ("zero.csv", "t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,0,0\n", [], "3:3", "zero quaternion"),
    ("inf.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,inf,0\n", [], "3:5", "ry is not finite"),
    ("nonuniform.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n3,0,1,0\n", [], "4:1", "not uniformly spaced"),
    ("unsorted.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n0.5,0,1,0\n", ["--curve", "slerp"], "4:1", "strictly increasing: times[2]"),
    ("hermite3.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n2,0,1,0\n", ["--curve", "hermite"], "4:1", "exactly 2 rows"),
    ("one.csv", "t,rx,ry,rz\n0,0,0,0\n", ["--curve", "bezier"], "2:1", "need at least 2 rows, got 1"),
    ("syntax.json", '[{"t": 0, "rx": 0, "ry": 0, "rz": 0},\n {"t": 1 "rx": 0}]', [], "2:10", "Expecting ','"),
    ("missing.json", '[{"t": 0, "rx": 0, "ry": 0, "rz": 0},\n  {"t": 1, "rx": 0, "rz": 1}]', [], "2:3", "[1]: missing key 'ry'"),
    ("string.json", '{"keyframes": [\n {"t": 0, "qx": 0, "qy": 0, "qz": 0, "qw": 1},\n {"t": 1, "qx": 0, "qy": "a", "qz": 0, "qw": 1}]}',
     [], "3:26", "keyframes[1].qy is not a number"),
    ("bool.json", '[{"t": true, "rx": 0, "ry": 0, "rz": 0}]', [], "1:8", "[0].t must be a number, got true"),
    ("object.json", '{"frames": []}', [], "1:1", "'keyframes'"),
    ("list.json", '[1, 2]', [], "1:2", "[0]: each keyframe must be a JSON object"),
]


@pytest.mark.parametrize("name,content,extra,where,fragment", BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_malformed_file_one_line_and_status_2(tmp_path, capsys, name, content, extra, where, fragment):
    f = tmp_path / name
    f.write_text(content)
    assert main(["eval", str(f)] + extra) == 2
    err = capsys.readouterr().err
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert re.match(rf"^{re.escape(str(f))}:\d+:\d+: ", lines[0]), lines[0]
    assert lines[0].startswith(f"{f}:{where}"), lines[0]
    assert fragment in lines[0], lines[0]


def test_bad_knots_argument(capsys):
    assert main(["eval", str(EXAMPLES / "keyframes.csv"), "--knots", "0,1,2"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert err == ["quatcurve eval: --knots: knots has 3 elements, expected 12"]
    assert main(["eval", str(EXAMPLES / "keyframes.csv"), "--knots", "0,a"]) == 2
    assert "--knots" in capsys.readouterr().err
    for args, fragment in [(["--order", "1"], "quatcurve eval: --order: order = 1 is out of range"),
                           (["--samples", "0"], "quatcurve eval: error: argument --samples: must be at least 1"),
                           (["--dt", "-1"], "quatcurve eval: error: argument --dt: must be positive")]:
        assert main(["eval", str(EXAMPLES / "keyframes.csv")] + args) == 2
        err = capsys.readouterr().err.splitlines()
        assert len(err) == 1 and err[0].startswith(fragment), err


def test_missing_file(capsys, tmp_path):
    f = tmp_path / "nope.csv"
    assert main(["eval", str(f)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(f"{f}: cannot read: No such file")


def test_console_script_help_and_status(tmp_path):
    exe = Path(sys.executable).parent / "quatcurve"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "quatcurve.cli"]
    r = subprocess.run(cmd + ["--help"], capture_output=True, text=True)
    assert r.returncode == 0 and "eval" in r.stdout and "subcommands" in r.stdout
    r = subprocess.run(cmd + ["eval", "--help"], capture_output=True, text=True)
    assert r.returncode == 0
    for word in ["qx,qy,qz,qw", "rx,ry,rz", "--curve", "--order", "--knots", "--form", "--samples", "--dt",
                 "--out", "--plot", "t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az", "FILE:LINE:COL"]:
        assert word in r.stdout, word
    bad = tmp_path / "b.csv"
    bad.write_text("t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,0\n")
    r = subprocess.run(cmd + ["eval", str(bad)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.count("\n") == 1 and r.stderr.startswith(f"{bad}:3:")


def test_subcommands_are_discovered():
    p = build_parser()
    sub = next(a for a in p._actions if a.dest == "command")
    assert "eval" in sub.choices


def test_eval_frame_option_names_form_and_rate_frame(capsys):
    assert main(["eval", str(EXAMPLES / "keyframes.csv"), "--frame", "global"]) == 2
    err = capsys.readouterr().err
    assert "--form local|global" in err and "--rate-frame" in err
