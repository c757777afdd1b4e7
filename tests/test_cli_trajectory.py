"""quatcurve interpolate / fit: trajectory files in the published layouts, through the command
line, against the same job done with the Python API."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve import dynamics
from quatcurve.cli import main

EPOCH_NS = 1_403_636_579_758_555_392


def _truth(t):
    return R.from_rotvec(np.c_[0.8 * np.sin(0.9 * t), 0.5 * np.cos(0.6 * t + 1), 0.3 * t])


def _write_tum(path, t, rot, pos):
    ns = EPOCH_NS + np.rint(t * 1e9).astype(np.int64)
    q = rot.as_quat()
    with open(path, "w") as f:
        f.write("# ground truth trajectory\n# timestamp tx ty tz qx qy qz qw\n")
        for v, p, a in zip(ns.tolist(), pos.tolist(), q.tolist()):
            f.write(f"{v // 10**9}.{v % 10**9:09d} {p[0]!r} {p[1]!r} {p[2]!r} {a[0]!r} {a[1]!r} {a[2]!r} {a[3]!r}\n")
    return ns


def _read_csv(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    stamps = [line.split(",")[0] for line in open(path).read().splitlines()[1:]]
    return names, data, stamps


@pytest.fixture
def keys_tum(tmp_path):
    rng = np.random.default_rng(2)
    t = np.cumsum(rng.uniform(0.2, 1.0, 12)) - 0.2
    t[0] = 0.0
    rot = _truth(t)
    pos = np.c_[np.sin(t), np.cos(t), 0.1 * t]
    p = tmp_path / "keys.txt"
    ns = _write_tum(p, t, rot, pos)
    return p, t, rot, pos, ns


def test_interpolate_matches_the_api_at_the_files_own_stamps(tmp_path, keys_tum, capsys):
    p, t, rot, pos, ns = keys_tum
    out = tmp_path / "o.csv"
    assert main(["interpolate", str(p), "--out", str(out), "--inertia", "1,2,3,0.1,0,0"]) == 0
    err = capsys.readouterr().err
    assert "12 keyframes" in err and "peak |tau|" in err and "integral |tau|^2 dt" in err
    names, data, stamps = _read_csv(out)
    assert names[:8] == ["t", "qx", "qy", "qz", "qw", "x", "y", "z"] and names[-3:] == ["tx", "ty", "tz"]
    assert stamps == [f"{v // 10**9}.{v % 10**9:09d}".rstrip("0") for v in ns.tolist()]  # exact absolute stamps
    tr = qc.io.read_trajectory(p)
    c = qc.BSpline.interpolate(tr.times, tr.rotations)
    k = c.kinematics(tr.times, 2)
    col = {n: data[:, i] for i, n in enumerate(names)}
    assert np.allclose(np.c_[col["wx"], col["wy"], col["wz"]], k.omega, rtol=1e-12, atol=1e-12)
    assert np.allclose(np.c_[col["ax"], col["ay"], col["az"]], k.alpha, rtol=1e-12, atol=1e-12)
    assert np.abs((R.from_quat(data[:, 1:5]).inv() * rot).magnitude()).max() < 1e-9
    assert np.allclose(data[:, 5:8], pos, atol=1e-12)
    inertia = np.array([[1, 0.1, 0], [0.1, 2, 0], [0, 0, 3]])
    assert np.allclose(np.c_[col["tx"], col["ty"], col["tz"]], dynamics.torque(c, tr.times, inertia), rtol=1e-12, atol=1e-12)
    peak = dynamics.peak_torque(c, inertia)[0]
    assert f"peak |tau| {peak:.6g}" in err


def test_interpolate_sampling_ends_and_pose_formats(tmp_path, keys_tum, capsys):
    p, t, rot, pos, ns = keys_tum
    at = tmp_path / "cam.txt"
    stamps = [EPOCH_NS + 1_000_000_123, EPOCH_NS + 2_500_000_000]
    at.write_text("# camera stamps\n" + "".join(f"{v // 10**9}.{v % 10**9:09d}\n" for v in stamps))
    out = tmp_path / "at.csv"
    assert main(["interpolate", str(p), "--at", str(at), "--out", str(out), "--start", "clamped:0,0,0.5",
                 "--end", "clamped:0,0,0"]) == 0
    names, data, text = _read_csv(out)
    assert text == [f"{v // 10**9}.{v % 10**9:09d}" for v in stamps]
    tr = qc.io.read_trajectory(p)
    c = qc.BSpline.interpolate(tr.times, tr.rotations, start=("clamped", [0, 0, 0.5]), end=("clamped", [0, 0, 0]))
    assert np.allclose(data[:, 8:11], c(np.array([1.000000123, 2.5]), 1), rtol=1e-12, atol=1e-12)
    assert np.allclose(c(0.0, 1), [0, 0, 0.5], atol=1e-9)
    for fmt in ("tum", "euroc"):
        o = tmp_path / f"o.{fmt}"
        assert main(["interpolate", str(p), "--samples", "50", "--out", str(o), "--out-format", fmt]) == 0
        back = qc.io.read_trajectory(o, format=fmt)
        assert len(back) == 50 and back.offset_ns == ns[0]
        plain = qc.BSpline.interpolate(tr.times, tr.rotations)
        assert np.abs((back.rotations.inv() * plain(back.times)).magnitude()).max() < 1e-8
    bad = tmp_path / "late.txt"
    bad.write_text(f"{(EPOCH_NS + 10**12) // 10**9}.0\n")
    capsys.readouterr()
    assert main(["interpolate", str(p), "--at", str(bad)]) == 2
    assert f"{bad}:1:1: --at: time" in capsys.readouterr().err


def test_rows_with_duplicate_stamps_name_the_line(tmp_path, keys_tum, capsys):
    p = keys_tum[0]
    lines = p.read_text().splitlines()
    lines.insert(6, lines[5])
    d = tmp_path / "dup.txt"
    d.write_text("\n".join(lines) + "\n")
    assert main(["interpolate", str(d)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"{d}:7:1: duplicate time stamp: the same as line 6") and len(err.splitlines()) == 1
    assert main(["interpolate", str(d), "--duplicates", "drop", "--samples", "3"]) == 0


def test_pose_formats_need_positions(tmp_path, capsys):
    p = tmp_path / "k.csv"
    p.write_text("t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n2,0,1,1\n")
    assert main(["interpolate", str(p), "--out-format", "tum", "--out", str(tmp_path / "o.txt")]) == 2
    assert "no positions" in capsys.readouterr().err
    assert not (tmp_path / "o.txt").exists()


def _mocap(tmp_path, name="gt.txt", seed=0, n_gap=(8.0, 11.0)):
    """300 Hz motion capture with 0.01 rad noise and a 3 s gap, as a TUM file."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, 16, 1 / 300)
    t = t[(t < n_gap[0]) | (t > n_gap[1])]
    rot = _truth(t) * R.from_rotvec(rng.normal(0, 0.01, (len(t), 3)))
    pos = np.c_[np.sin(t), np.cos(t), 0.1 * t]
    p = tmp_path / name
    _write_tum(p, t, rot, pos)
    return p


def test_fit_matches_the_api_and_many_files_in_parallel_equal_serial(tmp_path, capsys):
    files = [_mocap(tmp_path, f"gt{i}.txt", seed=i) for i in range(3)]
    out = tmp_path / "one.csv"
    assert main(["fit", str(files[0]), "--dt", "0.1", "--smoothing", "1e-3", "--out", str(out)]) == 0
    tr = qc.io.read_trajectory(files[0])
    n = int(np.ceil(tr.times[-1] / 0.1 - 1e-9)) + 3
    c, rep = qc.BSpline.fit(tr.times, tr.rotations, num_control=n, smoothing=1e-3)
    names, data, _ = _read_csv(out)
    assert np.abs((R.from_quat(data[:, 1:5]).inv() * c(tr.times)).magnitude()).max() < 1e-12
    assert f"rms {rep.rms_orientation:.3g} rad" in capsys.readouterr().err
    serial, parallel = tmp_path / "serial", tmp_path / "parallel"
    serial.mkdir()
    parallel.mkdir()
    args = ["--dt", "0.1", "--smoothing", "1e-3", "--samples", "200"]
    assert main(["fit", *map(str, files), *args, "--out-dir", str(serial)]) == 0
    assert main(["fit", *map(str, files), *args, "--out-dir", str(parallel), "--jobs", "2"]) == 0
    for i in range(3):
        assert (serial / f"gt{i}.csv").read_text() == (parallel / f"gt{i}.csv").read_text()
    assert main(["fit", *map(str, files), *args]) == 2  # several inputs need --out-dir
    assert "--out-dir" in capsys.readouterr().err


def test_fit_with_a_gyro_file_at_its_own_rate_estimates_the_bias(tmp_path, capsys):
    gt = _mocap(tmp_path)
    tg = np.arange(0, 16, 1 / 200)
    h = 1e-6
    bias = np.array([0.01, -0.02, 0.005])
    w = (_truth(tg).inv() * _truth(tg + h)).as_rotvec() / h + bias
    imu = tmp_path / "imu0.csv"
    with open(imu, "w") as f:
        f.write("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
                "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n")
        for v, x in zip((EPOCH_NS + np.rint(tg * 1e9).astype(np.int64)).tolist(), w.tolist()):
            f.write(f"{v},{x[0]!r},{x[1]!r},{x[2]!r},0,0,9.81\n")
    assert main(["fit", str(gt), "--dt", "0.05", "--gyro", str(imu), "--estimate-gyro-bias", "--samples", "10"]) == 0
    err = capsys.readouterr().err
    got = np.array(eval(err.split("gyro bias ")[1].split(" rad/s")[0]))
    assert np.abs(got - bias).max() < 2e-3


def test_fit_that_does_not_converge_is_an_error(tmp_path, capsys):
    gt = _mocap(tmp_path)
    assert main(["fit", str(gt), "--dt", "0.02", "--smoothing", "1e-4", "--max-iterations", "1",
                 "--out", str(tmp_path / "o.csv")]) == 2
    err = capsys.readouterr().err
    assert "--allow-unconverged" in err and not (tmp_path / "o.csv").exists()
    assert main(["fit", str(gt), "--dt", "0.02", "--smoothing", "1e-4", "--max-iterations", "1", "--allow-unconverged",
                 "--samples", "5"]) == 0
    assert "NOT converged" in capsys.readouterr().err


def test_eval_says_rows_are_control_points_and_tolerates_stamp_jitter(tmp_path, capsys):
    t = np.arange(40) * 0.005 + np.tile([0.0, 3e-7], 20)  # 200 Hz with 0.3 µs of jitter
    p = tmp_path / "c.csv"
    p.write_text("t,rx,ry,rz\n" + "".join(f"{x!r},0,0,{0.1 * i}\n" for i, x in enumerate(t.tolist())))
    assert main(["eval", str(p), "--samples", "5", "--out", str(tmp_path / "o.csv")]) == 0
    assert "rows are its control points" in capsys.readouterr().err
    t[20:] += 0.005  # a dropped sample is not jitter
    p.write_text("t,rx,ry,rz\n" + "".join(f"{x!r},0,0,{0.1 * i}\n" for i, x in enumerate(t.tolist())))
    assert main(["eval", str(p)]) == 2
    assert f"{p}:22:1: times are not uniformly spaced" in capsys.readouterr().err


def test_glb_output_and_the_plot(tmp_path, keys_tum, capsys):
    from quatcurve import export

    p, t, rot, pos, ns = keys_tum
    glb = tmp_path / "o.glb"
    png = tmp_path / "o.png"
    assert main(["interpolate", str(p), "--out", str(glb), "--plot", str(png)]) == 0
    back = export.read_gltf_animation(glb)
    tr = qc.io.read_trajectory(p)
    c = qc.BSpline.interpolate(tr.times, tr.rotations)
    m = qc.motion.PositionCurve.interpolate(tr.times, tr.positions, ends="natural")
    bt = np.minimum(back.times, c.domain[1])  # float32 times in the file: the last may round past the end
    assert np.abs((R.from_quat(back.quats).inv() * c(bt)).magnitude()).max() < 1e-6
    assert np.abs(back.positions - m(bt)).max() < 1e-5
    assert png.stat().st_size > 20000
    k = tmp_path / "k.csv"  # orientation only: the node stays at the origin
    k.write_text("t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n2,0,1,1\n")
    assert main(["interpolate", str(k), "--out", str(tmp_path / "k.glb")]) == 0
    assert np.abs(export.read_gltf_animation(tmp_path / "k.glb").positions).max() == 0


def test_fit_fits_positions_on_the_same_knots(tmp_path, capsys):
    gt = _mocap(tmp_path)
    out = tmp_path / "o.csv"
    assert main(["fit", str(gt), "--dt", "0.1", "--smoothing", "1e-3", "--out", str(out)]) == 0
    assert "position rms" in capsys.readouterr().err
    names, data, _ = _read_csv(out)
    tr = qc.io.read_trajectory(gt)
    motion, rep = qc.RigidMotion.fit(tr.times, tr.positions, tr.rotations, num_control=163, smoothing=1e-3)
    col = {n: data[:, i] for i, n in enumerate(names)}
    assert np.allclose(np.c_[col["x"], col["y"], col["z"]], motion.position(tr.times), atol=1e-12)
    assert np.allclose(np.c_[col["vx"], col["vy"], col["vz"]], motion.velocity(tr.times), atol=1e-9)


@pytest.mark.parametrize("fmt", ["auto", "euroc"])
def test_euroc_input_reads_at_stamps_as_integer_ns(tmp_path, keys_tum, fmt):
    """A EuRoC trajectory (sniffed or named) takes --at stamps in integer ns, as its camera lists."""
    p, t, rot, pos, ns = keys_tum
    tr = qc.io.read_trajectory(p)
    e = tmp_path / "gt.csv"
    qc.io.write_trajectory(e, tr, format="euroc")
    at = tmp_path / "data.csv"
    stamps = [int(ns[0]) + 1_000_000_123, int(ns[0]) + 2_500_000_000]
    at.write_text("#timestamp [ns],filename\n" + "".join(f"{v},{v}.png\n" for v in stamps))
    out = tmp_path / "at.csv"
    assert main(["interpolate", str(e), "--format", fmt, "--at", str(at), "--out", str(out)]) == 0
    names, data, text = _read_csv(out)
    c = qc.BSpline.interpolate(tr.times, tr.rotations)
    rel = np.array([v - int(ns[0]) for v in stamps]) / 1e9
    assert np.allclose(data[:, names.index("wx"):names.index("wx") + 3], c(rel, 1), rtol=1e-12, atol=1e-12)
    assert len(text) == 2
