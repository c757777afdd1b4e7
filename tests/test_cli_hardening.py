"""The command line's boundary (issue 16): every error is one line on stderr and an exit status
(2 bad input, 1 internal error), never a traceback; caps on sizes; strict numbers; no output
file left behind by a failed run; a closed stdout ends quietly.

Most cases call ``quatcurve.cli.main`` (what the console script runs: ``sys.exit(main())``) in
this process and read file descriptor 2 (capfd), because importing scipy makes every process
take seconds on the shared test machine; the cases that depend on a real process (exit at the
console script, the broken pipe, the traceback of an internal error) run it in a subprocess.
"""

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quatcurve.cli.eval_cmd as eval_cmd
import quatcurve.keyframes as keyframes
from quatcurve.cli import main
from quatcurve.keyframes import KeyframeError, parse_keyframes, read_keyframes

ROOT = Path(__file__).resolve().parents[1]
KEYS = str(ROOT / "examples" / "keyframes.csv")
POSES = str(ROOT / "examples" / "poses.csv")
HERMITE_HUGE = "t,rx,ry,rz,wx,wy,wz\n0,0,0,0,1e160,0,0\n1,0,1,0,0,0,0\n"


def cli(capfd, *argv):
    """(exit status, stderr lines, stdout) of ``quatcurve ARGV`` run in this process."""
    status = main([str(a) for a in argv])
    out, err = capfd.readouterr()
    return status, err.splitlines(), out


def one_line(err, pattern):
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    assert re.search(pattern, err[0]), err[0]
    return err[0]


def files(folder):
    return sorted(p.name for p in Path(folder).iterdir())


# --- numeric flags: strict syntax, finite, in range, caps named in the error -----------------

FLAG_CASES = [
    (["eval", KEYS, "--samples", str(10**30)], r"argument --samples: out of range"),
    (["eval", KEYS, "--samples", str(10**12)], r"argument --samples: must be at most 1000000, got 1000000000000"),
    (["eval", KEYS, "--samples", "1_5"], r"argument --samples: not an integer: '1_5'"),
    (["eval", KEYS, "--samples", "0"], r"argument --samples: must be at least 1"),
    (["eval", KEYS, "--samples", "-3"], r"argument --samples: must be at least 1"),
    (["eval", KEYS, "--samples", " 7"], r"argument --samples: not an integer"),
    (["eval", KEYS, "--dt", "nan"], r"argument --dt: must be finite"),
    (["eval", KEYS, "--dt", "inf"], r"argument --dt: must be finite"),
    (["eval", KEYS, "--dt", "1e999"], r"argument --dt: must be finite"),
    (["eval", KEYS, "--dt", "0"], r"argument --dt: must be positive"),
    (["eval", KEYS, "--dt", "-0.5"], r"argument --dt: must be positive"),
    (["eval", KEYS, "--dt", "0_1"], r"argument --dt: not a number: '0_1'"),
    (["eval", KEYS, "--dt", "1e-300"], r"^quatcurve eval: --dt 1e-300 gives more than 1000000 samples"),
    (["eval", KEYS, "--order", "1_0"], r"argument --order: not an integer"),
    (["eval", KEYS, "--order", "4.0"], r"argument --order: not an integer"),
    (["eval", KEYS, "--revolutions", "1.5"], r"argument --revolutions: not an integer"),
    (["eval", KEYS, "--knots", "0,nan,1"], r"argument --knots: item 1: must be finite"),
    (["eval", KEYS, "--knots", "0,1_0"], r"argument --knots: item 1: not a number"),
    (["eval", KEYS, "--curve", "bogus"], r"argument --curve: invalid choice"),
    (["eval", KEYS, "--samples", "3", "--dt", "0.1"], r"argument --dt: not allowed with argument --samples"),
    (["eval"], r"the following arguments are required: FILE"),
    (["eval", KEYS, "--out", ""], r"^--out: empty path"),
    (["animate", POSES, "--out", "o.gif", "--frames", "10000000"], r"argument --frames: must be at most 1000"),
    (["animate", POSES, "--out", "o.gif", "--frames", "1"], r"argument --frames: must be at least 2"),
    (["animate", POSES, "--out", "o.glb", "--fps", "nan"], r"argument --fps: must be finite"),
    (["animate", POSES, "--out", "o.glb", "--fps", "0"], r"argument --fps: must be positive"),
    (["animate", POSES, "--out", "o.glb", "--fps", "3_0"], r"argument --fps: not a number"),
    (["animate", POSES, "--out", "o.glb", "--fps", "1e12"], r"^quatcurve animate: --fps 1e\+12 over \[0, 5\] gives more than 1000000"),
    (["animate", POSES, "--out", "o.glb", "--order", "1"], r"^quatcurve animate: --order: order = 1 is out of range"),
    (["animate", POSES, "--out", "o.txt"], r"--out must end in .glb, .gltf or .gif"),
    (["paper", "--out", "r", "--trials", "0"], r"argument --trials: must be at least 1"),
    (["paper", "--out", "r", "--seed", "-1"], r"argument --seed: must be at least 0"),
    (["nosuchcommand"], r"argument SUBCOMMAND: invalid choice"),
]


@pytest.mark.parametrize("argv,pattern", FLAG_CASES, ids=[" ".join(a[:1] + a[2:])[:60] for a, _ in FLAG_CASES])
def test_bad_flag_values_are_one_line_status_2_and_write_nothing(tmp_path, capfd, monkeypatch, argv, pattern):
    monkeypatch.chdir(tmp_path)
    status, err, out = cli(capfd, *argv)
    assert status == 2
    one_line(err, pattern)
    assert out == "" and files(tmp_path) == []


def test_caps_are_stated_in_help(capfd):
    assert main(["eval", "--help"]) == 0
    text = capfd.readouterr().out
    assert "1..1000000" in text and "at most 1000000 samples" in text
    assert main(["animate", "--help"]) == 0
    text = capfd.readouterr().out
    assert "2..1000" in text and "at most 1000000 samples" in text


# --- damaged or hostile input files: PATH:LINE:COL, status 2 -----------------------------------

FILE_CASES = [
    ("deep.json", "[" * 100_000 + "]" * 100_000, ["eval"], r":1:65: JSON nested too deeply"),
    ("deep.json", "[" * 100_000 + "]" * 100_000, ["animate", "--out", "o.glb"], r":1:65: JSON nested too deeply"),
    ("dupkey.json", '[{"t": 0, "t": 1, "rx": 0, "ry": 0, "rz": 0}]', ["eval"], r":1:11: \[0\]: duplicate key 't'"),
    ("nan.json", '[{"t": 0, "rx": 0, "ry": 0, "rz": 0},\n {"t": 1, "rx": NaN, "ry": 0, "rz": 0}]', ["eval"],
     r":2:17: \[1\].rx is not finite"),
    ("bigint.json", '[{"t": 1' + "0" * 5000 + ', "rx": 0, "ry": 0, "rz": 0}]', ["eval"], r":1:8: \[0\].t is not finite"),
    ("empty.json", "", ["eval"], r":1:1: empty file"),
    ("under.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,1_5,0\n", ["eval"], r":3:5: ry is not a number: '1_5'"),
    ("nan.csv", "t,rx,ry,rz\n0,0,0,0\n1,0,nan,0\n", ["eval"], r":3:5: ry is not finite"),
    ("huge.csv", "t,rx,ry,rz\n0,0,0,0\n1e999,0,0,0\n", ["eval"], r":3:1: t is not finite"),
    ("dupcol.csv", "t,rx,ry,rz,t\n0,0,0,0,0\n", ["eval"], r":1:12: duplicate column 't'"),
    ("partial.csv", "t,rx,ry,rz,wx,wy\n0,0,0,0,0,0\n", ["eval"], r":1:1: incomplete columns wx,wy,wz: missing 'wz'"),
    ("utf8.csv", b"t,rx,ry,rz\n0,0,0,0\n1,0,\xff,0\n", ["eval"], r":3:5: not UTF-8 text: byte 0xff"),
    ("bigrot.csv", "t,rx,ry,rz\n0,1e200,1e200,1e200\n1,0,0,0\n", ["eval"], r":2:3: rotation vector rx,ry,rz is too large to convert"),
    ("span.csv", "t,rx,ry,rz\n-1e308,0,0,0\n1e308,0,0,1\n", ["eval", "--curve", "slerp"], r":3:1: times\[1\]: the range from the first value overflows"),
    ("one.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n", ["animate", "--out", "o.glb"], r":2:1: times has 1 elements"),
    ("dup.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n",
     ["animate", "--out", "o.glb"], r":3:1: times must be strictly increasing: times\[1\]"),
    ("sorted.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n2,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n",
     ["animate", "--out", "o.gltf"], r":4:1: times must be strictly increasing: times\[2\]"),
    ("f32.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,1e300,0,0,0,0,0,1\n2,0,0,0,0,0,0,1\n",
     ["animate", "--out", "o.glb"], r":3:3: x,y,z beyond the float32 range of glTF"),
    ("sub.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1e-310,1,0,0,0,0,0,1\n2e-310,0,0,0,0,0,0,1\n",
     ["animate", "--out", "o.glb"], r":3:1: times\[1\]: too close to the previous value"),
    ("nopos.csv", "t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,0,1\n", ["animate", "--out", "o.glb"], r":2:1: missing position columns"),
    ("bspline.csv", "t,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,1\n1,0,0,0,0,0,0,1\n3,0,0,0,0,0,0,1\n",
     ["animate", "--out", "o.glb", "--curve", "bspline"], r":4:1: times must be uniformly spaced"),
    ("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", ["animate", "--out", "o.glb", "--mesh", "m.obj"],
     r"^m\.obj: face 0 refers to vertex 8, but the file has 3 vertices"),
    ("m.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ["animate", "--out", "o.glb", "--mesh", "m.obj"],
     r"^m\.obj:1: a vertex needs 3 finite coordinates"),
    ("garbage.glb", b"glTF\x02\x00\x00\x00\xff\xff\x00\x00", ["animate", "--out", "o.glb"], r"garbage\.glb: cannot read a glTF animation"),
    ("noanim.gltf", '{"asset": {"version": "2.0"}}', ["animate", "--out", "o.glb"], r"noanim\.gltf: cannot read a glTF animation"),
]


@pytest.mark.invalid_gltf("garbage.glb")  # a damaged GLB header, on purpose
@pytest.mark.parametrize("name,content,cmd,pattern", FILE_CASES, ids=[f"{c[2][0]}-{c[0]}" for c in FILE_CASES])
def test_damaged_files_name_the_position_status_2(tmp_path, capfd, monkeypatch, name, content, cmd, pattern):
    monkeypatch.chdir(tmp_path)
    (tmp_path / name).write_bytes(content if isinstance(content, bytes) else content.encode())
    status, err, out = cli(capfd, cmd[0], POSES if "--mesh" in cmd else name, *cmd[1:])
    assert status == 2
    line = one_line(err, pattern)
    if name.endswith((".csv", ".json")):
        assert re.match(rf"^{re.escape(name)}:\d+(:\d+)?: ", line), line  # PATH:LINE:COL
    assert files(tmp_path) == [name]  # nothing written


def test_missing_folder_checked_before_any_work(tmp_path, capfd):
    status, err, _ = cli(capfd, "eval", KEYS, "--out", tmp_path / "no" / "o.csv")
    assert status == 2
    one_line(err, r"^--out .*: no such folder")
    status, err, _ = cli(capfd, "animate", POSES, "--out", tmp_path / "o.glb", "--csv", tmp_path / "no" / "o.csv")
    assert status == 2
    one_line(err, r"^--csv .*: no such folder")
    assert files(tmp_path) == []


def test_unknown_plot_format_refused_before_computing(tmp_path, capfd, monkeypatch):
    def must_not_run(*a, **k):
        raise AssertionError("read the keyframes before checking --plot")

    monkeypatch.setattr(eval_cmd, "read_keyframes", must_not_run)
    for plot, what in [("out.xyz", r"\('\.xyz'\)"), ("out", r"\(no suffix\)")]:
        status, err, _ = cli(capfd, "eval", KEYS, "--plot", tmp_path / plot, "--out", tmp_path / "o.csv")
        assert status == 2
        one_line(err, rf"^quatcurve eval: --plot .*: unknown image format {what}; use one of .*\.png")
    assert files(tmp_path) == []


# --- outputs: whole or nothing, never non-finite ---------------------------------------------

def test_non_finite_samples_are_never_written(tmp_path, capfd):
    """Hermite rates of 1e160: the library either refuses them (status 2, the file position of the
    rate) or the command line refuses to write the NaN rows it got (status 1, internal error)."""
    f = tmp_path / "h.csv"
    f.write_text(HERMITE_HUGE)
    for out in ([], ["--out", tmp_path / "o.csv"]):
        status, err, stdout = cli(capfd, "eval", f, "--curve", "hermite", *out)
        assert status in (1, 2) and stdout == ""
        if status == 1:
            one_line(err, r"^quatcurve eval: internal error \(RuntimeError: the sampled curve: row 0 is not finite")
        else:
            one_line(err, rf"^{re.escape(str(f))}:2:\d+: ")
        assert files(tmp_path) == ["h.csv"]


def test_failed_run_keeps_the_previous_output(tmp_path, capfd):
    out = tmp_path / "o.csv"
    out.write_text("previous\n")
    f = tmp_path / "h.csv"
    f.write_text(HERMITE_HUGE)
    status, _, _ = cli(capfd, "eval", f, "--curve", "hermite", "--out", out)
    assert status in (1, 2)
    assert out.read_text() == "previous\n" and files(tmp_path) == ["h.csv", "o.csv"]


def test_failing_plot_leaves_neither_plot_nor_csv(tmp_path, capfd, monkeypatch):
    import quatcurve.plot as plot

    def broken_plot(curve, path, **kw):
        Path(path).write_bytes(b"half a png")
        raise ValueError("the figure broke")

    monkeypatch.setattr(plot, "plot_curve", broken_plot)
    status, err, _ = cli(capfd, "eval", KEYS, "--out", tmp_path / "o.csv", "--plot", tmp_path / "o.png")
    assert status == 1
    one_line(err, r"internal error \(ValueError: the figure broke\)")
    assert files(tmp_path) == []


def test_output_files_get_the_usual_mode(tmp_path, capfd):
    out = tmp_path / "o.csv"
    assert cli(capfd, "eval", KEYS, "--samples", "3", "--out", out)[0] == 0
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask
    assert files(tmp_path) == ["o.csv"]


def test_animate_writes_glb_and_csv_together(tmp_path, capfd):
    status, err, _ = cli(capfd, "animate", POSES, "--out", tmp_path / "m.glb", "--csv", tmp_path / "m.csv")
    assert status == 0, err
    assert files(tmp_path) == ["m.csv", "m.glb"]
    d = np.loadtxt(tmp_path / "m.csv", delimiter=",", skiprows=1)
    assert np.isfinite(d).all() and len(d) >= 2


# --- internal errors: status 1, the exception type, a request to report; --debug -------------

def test_internal_error_is_one_line_status_1(capfd, monkeypatch):
    def bug(*a, **k):
        raise TypeError("unsupported operand")

    monkeypatch.setattr(eval_cmd, "sample_times", bug)
    status, err, _ = cli(capfd, "eval", KEYS)
    assert status == 1
    one_line(err, r"^quatcurve eval: internal error \(TypeError: unsupported operand\); this is a bug .*report")
    status = main(["--debug", "eval", KEYS])
    err = capfd.readouterr().err
    assert status == 1 and "Traceback (most recent call last)" in err and 'raise TypeError("unsupported operand")' in err
    assert err.splitlines()[-1].startswith("quatcurve eval: internal error (TypeError")
    assert main(["eval", KEYS, "--debug"]) == 1  # also after the subcommand
    assert "Traceback" in capfd.readouterr().err


def test_memory_error_and_interrupt(capfd, monkeypatch):
    def oom(*a, **k):
        raise MemoryError()

    monkeypatch.setattr(eval_cmd, "sample_times", oom)
    status, err, _ = cli(capfd, "eval", KEYS)
    assert status == 1
    one_line(err, r"^quatcurve eval: out of memory$")

    def interrupt(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(eval_cmd, "sample_times", interrupt)
    status, err, _ = cli(capfd, "eval", KEYS)
    assert status == 130
    one_line(err, r"^interrupted$")


def test_warnings_do_not_add_lines(tmp_path, capfd, monkeypatch):
    import warnings

    def noisy(*a, **k):
        warnings.warn("overflow encountered", RuntimeWarning)
        raise eval_cmd.CliError("quatcurve eval: the real error")

    monkeypatch.setattr(eval_cmd, "sample_times", noisy)
    status, err, _ = cli(capfd, "eval", KEYS)
    assert status == 2 and err == ["quatcurve eval: the real error"]


# --- real processes ---------------------------------------------------------------------------

def command():
    exe = Path(sys.executable).parent / "quatcurve"
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "quatcurve.cli"]


def test_closed_stdout_exits_quietly():
    """``quatcurve eval ... | head -1``: no BrokenPipeError traceback, status 1 (Python's SIGPIPE
    recipe), and head gets the header."""
    cmd = " ".join(f"'{c}'" for c in command() + ["eval", KEYS, "--samples", "200000"])
    r = subprocess.run(["bash", "-c", f"set -o pipefail; {cmd} | head -1"], capture_output=True, text=True)
    assert r.stdout == "t,qx,qy,qz,qw,wx,wy,wz,ax,ay,az\n"
    assert r.stderr == ""
    assert r.returncode == 1


def test_processes_without_traceback(tmp_path):
    """One process (scipy's import is slow) runs main() for several cases with stdout on a full
    disk; then the console script itself on deep JSON."""
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    h = tmp_path / "h.csv"
    h.write_text(HERMITE_HUGE)
    codes = tmp_path / "codes.txt"
    script = (
        "from quatcurve.cli import main\n"
        "codes = []\n"
        f"codes.append(main(['eval', {str(deep)!r}]))\n"
        f"codes.append(main(['eval', {KEYS!r}, '--samples', '1' + '0' * 30]))\n"
        f"codes.append(main(['eval', {str(h)!r}, '--curve', 'hermite']))\n"
        f"codes.append(main(['eval', {KEYS!r}, '--samples', '3']))\n"
        f"open({str(codes)!r}, 'w').write(repr(codes))\n"
    )
    with open("/dev/full", "w") as full:
        r = subprocess.run([sys.executable, "-c", script], stdout=full, stderr=subprocess.PIPE, text=True)
    assert r.returncode == 0, r.stderr
    got = eval(codes.read_text())
    assert got[:2] == [2, 2] and got[2] in (1, 2) and got[3] == 2
    err = r.stderr.splitlines()
    assert "Traceback" not in r.stderr and len(err) == 4, r.stderr
    assert err[3] == "quatcurve eval: standard output: cannot write: No space left on device"
    r = subprocess.run(command() + ["eval", str(deep)], capture_output=True, text=True)
    assert r.returncode == 2 and r.stderr.startswith(f"{deep}:1:65: JSON nested too deeply") and r.stderr.count("\n") == 1


# --- the keyframe readers directly ------------------------------------------------------------

def test_bom_crlf_and_extreme_quaternions():
    k = parse_keyframes("\ufefft,qx,qy,qz,qw\r\n0,1e-320,0,0,0\r\n\r\n1,1e300,1e300,0,0\r\n", "k.csv")
    assert np.allclose(k.quats, [[1, 0, 0, 0], [2**-0.5, 2**-0.5, 0, 0]], atol=1e-15)
    assert k.where(1, "qx") == ("k.csv", 4, 3)
    with pytest.raises(KeyframeError, match=r"^k.csv:3:3: zero quaternion"):
        parse_keyframes("t,qx,qy,qz,qw\r\n0,0,0,0,1\r\n1,0,0,0,-0\r\n", "k.csv")


def test_size_cap_checked_before_reading(tmp_path, monkeypatch):
    f = tmp_path / "big.csv"
    f.write_text("t,rx,ry,rz\n" + "0,0,0,0\n" * 100)
    monkeypatch.setattr(keyframes, "MAX_FILE_BYTES", 64)
    with pytest.raises(KeyframeError, match=rf"^{re.escape(str(f))}: file too large \(811 bytes\)"):
        read_keyframes(str(f))


def test_json_positions_name_the_key_path():
    text = '{"keyframes": [\n  {"t": 0, "rx": 0, "ry": 0, "rz": 0},\n  {"t": 1, "rx": 0, "ry": [1], "rz": 0}]}'
    with pytest.raises(KeyframeError, match=r"^k.json:3:27: keyframes\[1\].ry must be a number, got \[1\]"):
        parse_keyframes(text, "k.json")
    with pytest.raises(KeyframeError, match=r"^k.json:1:19: the top-level object: duplicate key 'keyframes'"):
        parse_keyframes('{"keyframes": [], "keyframes": []}', "k.json")
    with pytest.raises(KeyframeError, match=r"^k.json:1:15: keyframes must be a JSON list"):
        parse_keyframes('{"keyframes": 5}', "k.json")
