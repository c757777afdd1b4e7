"""quatcurve.io: trajectory files in the published layouts (TUM RGB-D, EuRoC MAV), written here,
read by our reader and by evo's, and compared; exact absolute stamps; duplicates; hints."""

import os
from decimal import Decimal

import numpy as np
import pytest
from scipy.spatial.transform import Rotation as R

import quatcurve as qc
from quatcurve.io import Trajectory, read_trajectory, write_trajectory
from quatcurve.keyframes import KeyframeError

EPOCH_NS = 1_403_636_579_758_555_392  # a EuRoC MH_01 stamp: 1.4·10⁹ s in ns


def _motion(n, rate_hz, seed=0):
    """Smooth rotations and positions sampled at ``rate_hz`` (body rates up to ~3 rad/s)."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    w = np.stack([np.sin(0.7 * t + 1), 0.5 * np.cos(1.3 * t), 0.8 * np.sin(0.4 * t + 2)], axis=1) * 2.0
    rot = [R.identity()]
    for i in range(1, n):
        rot.append(rot[-1] * R.from_rotvec(w[i] / rate_hz))
    rot = R.concatenate(rot)
    pos = np.cumsum(rng.normal(0, 0.01, (n, 3)), axis=0)
    return t, rot, pos


def _tum_lines(stamps_s_text, rot, pos):
    q = rot.as_quat()
    return [f"{s} {p[0]:.6f} {p[1]:.6f} {p[2]:.6f} {a[0]:.9f} {a[1]:.9f} {a[2]:.9f} {a[3]:.9f}"
            for s, p, a in zip(stamps_s_text, pos, q)]


def _ns_text(ns):
    return [f"{v // 10**9}.{v % 10**9:09d}" for v in ns]


@pytest.fixture
def tum_file(tmp_path):
    """A TUM ground-truth file as the benchmark ships it: comment lines, 4-decimal stamps at
    100 Hz, a 2 s gap, and one duplicated stamp."""
    t, rot, pos = _motion(400, 100.0)
    keep = (t < 1.5) | (t >= 3.5)
    t, rot, pos = t[keep], rot[keep], pos[keep]
    ns = EPOCH_NS // 10**5 * 10**5 + np.rint(t * 1e9).astype(np.int64)
    lines = _tum_lines(_ns_text(ns), rot, pos)
    lines.insert(50, lines[49])  # a duplicate stamp (same row twice, as a logger repeats a pose)
    text = ("# ground truth trajectory\n# file: 'rgbd_dataset_freiburg1_xyz.bag'\n"
            "# timestamp tx ty tz qx qy qz qw\n" + "\n".join(lines) + "\n")
    p = tmp_path / "groundtruth.txt"
    p.write_text(text)
    return p, ns, rot, pos


def _euroc_text(ns, rot, pos, extra=True):
    header = ("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
              "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
              "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]")
    q = rot.as_quat(scalar_first=True)
    rows = [",".join([str(s)] + [repr(float(x)) for x in np.concatenate([p, a, [0.1 * i, 0.2, 0.3, -0.002, 0.02, 0.07, -0.01, 0.1, 0.08]])])
            for i, (s, p, a) in enumerate(zip(ns, pos, q))]
    return header + "\n" + "\n".join(rows) + "\n"


@pytest.fixture
def euroc_file(tmp_path):
    t, rot, pos = _motion(300, 200.0, seed=1)
    ns = EPOCH_NS + np.arange(300, dtype=np.int64) * 5_000_000
    p = tmp_path / "data.csv"
    p.write_text(_euroc_text(ns, rot, pos))
    return p, ns, rot, pos


def test_tum_with_comments_a_gap_and_a_duplicate(tum_file):
    p, ns, rot, pos = tum_file
    with pytest.raises(KeyframeError) as e:
        read_trajectory(p)
    assert f"{p}:54:1: duplicate time stamp: the same as line 53" in str(e.value)
    tr = read_trajectory(p, duplicates="drop")
    assert tr.offset_ns == ns[0] and np.array_equal(tr.stamps_ns(), ns)
    assert np.array_equal(tr.times, (ns - ns[0]) / 1e9)
    assert np.allclose(tr.positions, np.round(pos, 6), atol=0, rtol=0)
    assert np.abs((tr.rotations.inv() * rot).magnitude()).max() < 1e-8
    assert np.diff(tr.times).max() == pytest.approx(2.01)
    avg = read_trajectory(p, duplicates="average")  # the duplicate is the same row: the same result
    assert np.allclose(avg.rotations.as_quat(), tr.rotations.as_quat(), atol=1e-15)


def test_tum_agrees_with_evos_reader(tmp_path, tum_file):
    evo_fi = pytest.importorskip("evo.tools.file_interface")
    p, ns, rot, pos = tum_file
    text = p.read_text().splitlines()
    del text[53]  # evo keeps duplicates; compare on the file without one
    q = tmp_path / "nodup.txt"
    q.write_text("\n".join(text) + "\n")
    ours = read_trajectory(q)
    theirs = evo_fi.read_tum_trajectory_file(str(q))
    assert np.array_equal(ours.positions, theirs.positions_xyz)
    assert np.allclose(ours.rotations.as_quat(scalar_first=True), theirs.orientations_quat_wxyz, atol=1e-15)
    assert np.array_equal(ours.absolute_times(), theirs.timestamps) or np.abs(ours.absolute_times() - theirs.timestamps).max() < 5e-7
    back = qc.io.from_evo(qc.io.to_evo(ours))  # evo's float stamps cost at most ~0.24 µs here
    assert np.abs(back.stamps_ns() - ours.stamps_ns()).max() <= 240


def test_euroc_ground_truth_with_header_ns_and_extra_columns(euroc_file):
    evo_fi = pytest.importorskip("evo.tools.file_interface")
    p, ns, rot, pos = euroc_file
    tr = read_trajectory(p)  # auto: the #timestamp header
    assert tr.offset_ns == EPOCH_NS and np.array_equal(tr.stamps_ns(), ns)
    assert np.array_equal(tr.times, np.arange(300) * 5_000_000 / 1e9)  # correctly rounded ns / 1e9
    assert np.array_equal(tr.positions, pos)
    assert np.abs((tr.rotations.inv() * rot).magnitude()).max() < 1e-12
    assert sorted(tr.columns)[:3] == ["b_a_RS_S_x", "b_a_RS_S_y", "b_a_RS_S_z"]
    assert tr.columns["v_RS_R_x"][7] == pytest.approx(0.7)
    theirs = evo_fi.read_euroc_csv_trajectory(str(p))
    assert np.array_equal(tr.positions, theirs.positions_xyz)
    assert np.allclose(tr.rotations.as_quat(scalar_first=True) * np.sign(theirs.orientations_quat_wxyz[:, :1] * tr.rotations.as_quat(scalar_first=True)[:, :1]),
                       theirs.orientations_quat_wxyz, atol=1e-15)
    assert np.abs(tr.absolute_times() - theirs.timestamps).max() < 5e-7


def test_epoch_stamps_give_the_same_rates_as_relative_times(tmp_path):
    """The issue's case: at 1.4·10⁹ s a float64 stamp resolves 0.24 µs; read through io the
    relative times are exact, so Ω̇ of a curve through them equals Ω̇ on relative times."""
    t, rot, pos = _motion(200, 200.0, seed=3)
    ns_rel = np.arange(200, dtype=np.int64) * 5_000_000 + np.array([0, 300] * 100)  # 0.3 µs jitter
    for name, base in (("abs.csv", EPOCH_NS), ("rel.csv", 0)):
        (tmp_path / name).write_text(_euroc_text(base + ns_rel, rot, pos))
    a = read_trajectory(tmp_path / "abs.csv")
    b = read_trajectory(tmp_path / "rel.csv")
    ca = qc.BSpline.interpolate(a.times, a.rotations)
    cb = qc.BSpline.interpolate(b.times, b.rotations)
    ts = np.linspace(0, a.times[-1], 777)
    alpha_a, alpha_b = ca(ts, 2), cb(ts, 2)
    assert np.abs(alpha_a - alpha_b).max() <= 1e-9 * max(1.0, np.abs(alpha_b).max())
    naive = (EPOCH_NS + ns_rel) / 1e9  # what float stamps would give: a visible error
    cn = qc.BSpline.interpolate(naive - naive[0], rot)
    assert np.abs(cn(ts, 2) - alpha_b).max() > 1e3 * np.abs(alpha_a - alpha_b).max()


def test_euler_columns_against_scipy(tmp_path):
    rng = np.random.default_rng(5)
    ang = rng.uniform(-170, 170, (20, 3))
    ang[:, 1] = rng.uniform(-80, 80, 20)
    rows = "\n".join(f"{i * 0.1:.1f},{a:.12f},{b:.12f},{c:.12f}" for i, (a, b, c) in enumerate(ang))
    p = tmp_path / "euler.csv"
    p.write_text("t,yaw,pitch,roll\n" + rows + "\n")
    tr = read_trajectory(p, euler="ZYX", degrees=True, euler_columns=("yaw", "pitch", "roll"))
    want = R.from_euler("ZYX", np.round(ang, 12), degrees=True)
    assert np.abs((tr.rotations.inv() * want).magnitude()).max() < 1e-12
    out = tmp_path / "out.csv"
    write_trajectory(out, tr, euler="ZYX", degrees=True)
    back = read_trajectory(out, euler="ZYX", degrees=True)
    assert np.abs((back.rotations.inv() * want).magnitude()).max() < 1e-12
    with pytest.raises(ValueError, match="euler"):
        read_trajectory(p, euler="zyq")


@pytest.mark.parametrize("fmt,suffix", [("tum", ".txt"), ("euroc", ".csv"), ("csv", ".csv"), ("json", ".json")])
def test_write_then_read_round_trips(tmp_path, fmt, suffix):
    t, rot, pos = _motion(50, 100.0, seed=7)
    offset = EPOCH_NS if fmt != "json" else 1_000_000_000  # JSON times are floats (module docs)
    tr = Trajectory(t, rot, pos, offset_ns=offset, columns={"v_x": np.arange(50.0)} if fmt in ("euroc", "csv") else {})
    p = tmp_path / f"out{suffix}"
    write_trajectory(p, tr, format=fmt)
    back = read_trajectory(p, format=fmt)
    assert np.array_equal(back.stamps_ns(), tr.stamps_ns())
    assert np.array_equal(back.positions, tr.positions)
    assert np.abs((back.rotations.inv() * tr.rotations).magnitude()).max() < 1e-15
    if tr.columns:
        assert np.array_equal(back.columns["v_x"], tr.columns["v_x"])


def test_average_merges_duplicate_rows(tmp_path):
    p = tmp_path / "d.csv"
    p.write_text("t,rx,ry,rz,x,y,z\n0,0,0,0,0,0,0\n1,0,0,0.2,1,0,0\n1,0,0,0.4,3,0,0\n2,0,0,1,2,0,0\n")
    tr = read_trajectory(p, duplicates="average")
    assert tr.times.tolist() == [0.0, 1.0, 2.0]
    assert tr.rotations[1].as_rotvec()[2] == pytest.approx(0.3, abs=1e-12)
    assert tr.positions[1].tolist() == [2.0, 0.0, 0.0]
    drop = read_trajectory(p, duplicates="drop")
    assert drop.rotations[1].as_rotvec()[2] == pytest.approx(0.2, abs=1e-12)


def test_a_file_in_another_format_says_which(tmp_path, tum_file, euroc_file):
    tum, euroc = tum_file[0], euroc_file[0]
    with pytest.raises(KeyframeError, match=r"groundtruth.txt:4:1: no header line.*format='tum'"):
        read_trajectory(tum, format="csv")
    with pytest.raises(KeyframeError, match=r"data.csv:2:\d+: a TUM file is space-separated.*format='euroc'"):
        read_trajectory(euroc, format="tum")
    with pytest.raises(KeyframeError, match=r"groundtruth.txt:.*EuRoC header.*format='tum'"):
        read_trajectory(tum, format="euroc")


@pytest.mark.parametrize("text,fmt,where,what", [
    ("# c\n0 0 0 0 0 0 0 1\n1 0 0 nan 0 0 0 1\n", "tum", ":3:7:", "tz is not finite"),
    ("0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0\n", "tum", ":2:", "expected 8 fields"),
    ("0 0 0 0 0 0 0 0\n", "tum", ":1:9:", "zero quaternion"),
    ("0 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", "tum", ":3:1:", "goes backwards: before the one on line 2"),
    ("0 0 0 0 0 0 0 1\n1_0 0 0 0 0 0 0 1\n", "tum", ":2:1:", "timestamp is not a number"),
    ("t,qx,qy,qz,qw\n0,0,0,0,1\n1,0,0,x,1\n", "csv", ":3:7:", "qz is not a number"),
    ("t,qx,qy,qz\n0,0,0,0\n", "csv", ":1:1:", "need rotation columns"),
    ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]\n1,0,0,0\n", "euroc", ":1:1:", "an IMU file"),
    ("#timestamp,q_RS_w [],q_RS_x [],q_RS_y [],q_RS_z []\n1.5,1,0,0,0\n", "euroc", ":2:1:", "timestamp is not an integer number of nanoseconds"),
    ("", "auto", ":1:1:", "empty file"),
])
def test_malformed_files_name_line_and_column(tmp_path, text, fmt, where, what):
    p = tmp_path / "f.txt"
    p.write_text(text)
    with pytest.raises(KeyframeError) as e:
        read_trajectory(p, format=fmt)
    assert where in str(e.value) and what in str(e.value), str(e.value)


def test_arguments_are_checked_and_inputs_kept(tmp_path):
    p = tmp_path / "k.csv"
    p.write_text("t,rx,ry,rz\n0,0,0,0\n1,0,0,1\n")
    with pytest.raises(ValueError, match="format"):
        read_trajectory(p, format="tumm")
    with pytest.raises(ValueError, match="duplicates"):
        read_trajectory(p, duplicates="first")
    with pytest.raises(KeyframeError, match="cannot read"):
        read_trajectory(tmp_path / "missing.txt")
    t = np.array([0.0, 1.0])
    tr = Trajectory(t, R.from_rotvec([[0, 0, 0], [0, 0, 1]]))
    t[1] = 5.0  # the trajectory keeps its own read-only copy
    assert tr.times[1] == 1.0 and not tr.times.flags.writeable
    with pytest.raises(ValueError, match=r"times\[2\]"):
        Trajectory([0, 1, 1], R.identity(3))
    with pytest.raises(ValueError, match="rotations must hold 2"):
        Trajectory([0, 1], R.identity(3))
    with pytest.raises(ValueError, match="positions"):
        write_trajectory(tmp_path / "o.txt", tr, format="tum")
    with pytest.raises(TypeError, match="traj"):
        write_trajectory(tmp_path / "o.txt", {"times": t})


def test_exact_stamps_beyond_float_precision(tmp_path):
    """Nine decimals at 1.4·10⁹ s (19 significant digits) survive read and write exactly."""
    p = tmp_path / "k.csv"
    p.write_text("t,rx,ry,rz\n1403636579.758555392,0,0,0\n1403636579.758555393,0,0,1e-9\n1403636580,0,0,2e-9\n")
    tr = read_trajectory(p)
    assert tr.stamps_ns().tolist() == [1403636579758555392, 1403636579758555393, 1403636580000000000]
    assert tr.times[1] == 1e-9
    out = tmp_path / "o.csv"
    write_trajectory(out, tr)
    assert [ln.split(",")[0] for ln in out.read_text().splitlines()[1:]] == [
        "1403636579.758555392", "1403636579.758555393", "1403636580"]
    assert Decimal(out.read_text().splitlines()[2].split(",")[0]) * 10**9 == int(tr.stamps_ns()[1])


# -- write_trajectory never drops a column silently ----------------------------------------------
def _with_columns(columns, n=6):
    t, rot, pos = _motion(n, 10.0, seed=5)
    return Trajectory(t, rot, pos, offset_ns=EPOCH_NS, columns=columns)


@pytest.mark.parametrize("fmt", ["euroc", "csv"])
def test_write_trajectory_round_trips_every_column_csv_and_euroc_hold(tmp_path, fmt):
    rng = np.random.default_rng(2)
    cols = {"v_RS_R_x": rng.normal(size=6), "b_w": rng.normal(size=(6, 1)), "wx": rng.normal(size=6)}
    tr = _with_columns(cols)
    p = tmp_path / f"out.{fmt}"
    write_trajectory(p, tr, format=fmt)
    back = read_trajectory(p, format=fmt)
    assert sorted(back.columns) == sorted(cols)
    for k, v in cols.items():
        assert np.array_equal(back.columns[k], np.ravel(v)), k  # exact: shortest round-trip decimals


def test_write_trajectory_json_round_trips_angular_velocity_columns(tmp_path):
    w = np.random.default_rng(3).normal(size=(6, 3))
    tr = _with_columns({"wx": w[:, 0], "wy": w[:, 1], "wz": w[:, 2]})
    write_trajectory(tmp_path / "k.json", tr)
    back = read_trajectory(tmp_path / "k.json")
    assert all(np.array_equal(back.columns[k], w[:, j]) for j, k in enumerate(("wx", "wy", "wz")))


@pytest.mark.parametrize("fmt, columns, match", [
    ("tum", {"v_x": np.zeros(6)}, r"^traj\.columns\['v_x'\]: a TUM file has no other columns"),
    ("json", {"v_x": np.zeros(6)}, r"^traj\.columns\['v_x'\]: a JSON keyframe file keeps no other keys"),
    ("json", {"wx": np.zeros(6)}, r"^traj\.columns\['wx'\]: a JSON keyframe file holds wx, wy, wz together"),
    ("csv", {"acc": np.zeros((6, 3))}, r"^traj\.columns\['acc'\]: it has 3 values per row \(shape \(6, 3\)\)"),
    ("euroc", {"acc": np.zeros((6, 2))}, r"^traj\.columns\['acc'\]: it has 2 values per row"),
    ("csv", {"rx": np.zeros(6)}, r"^traj\.columns\['rx'\]: the CSV file has a column of its own by this name"),
    ("euroc", {"timestamp": np.zeros(6)}, r"^traj\.columns\['timestamp'\]: the EUROC file has a column of its own"),
    ("csv", {"a,b": np.zeros(6)}, r"^traj\.columns\['a,b'\]: not a column name the reader accepts"),
])
def test_write_trajectory_refuses_a_column_the_format_cannot_hold(tmp_path, fmt, columns, match):
    p = tmp_path / "out.txt"
    with pytest.raises(ValueError, match=match):
        write_trajectory(p, _with_columns(columns), format=fmt)
    assert not p.exists()
    write_trajectory(p, _with_columns(columns), format=fmt, columns="drop")  # the explicit opt-in
    back = read_trajectory(p, format=fmt)
    assert not set(columns) & set(back.columns)
    want = _with_columns(columns).stamps_ns()
    if fmt == "json":  # JSON stamps are float64 seconds (0.24 µs apart at this epoch)
        assert np.abs(back.stamps_ns() - want).max() < 500
    else:
        assert np.array_equal(back.stamps_ns(), want)


def test_write_trajectory_drop_keeps_what_the_format_holds(tmp_path):
    tr = _with_columns({"speed": np.arange(6.0), "acc": np.zeros((6, 3))})
    write_trajectory(tmp_path / "k.csv", tr, columns="drop")
    assert np.array_equal(read_trajectory(tmp_path / "k.csv").columns["speed"], np.arange(6.0))
    assert "acc" not in read_trajectory(tmp_path / "k.csv").columns


def test_write_trajectory_checks_column_values_and_choice(tmp_path):
    p = tmp_path / "k.csv"
    with pytest.raises(ValueError, match=r"^traj\.columns\['speed'\]\[2\] is not finite"):
        write_trajectory(p, _with_columns({"speed": [0, 1, np.nan, 3, 4, 5]}))
    with pytest.raises(ValueError, match=r"^columns must be one of \('raise', 'drop'\)"):
        write_trajectory(p, _with_columns({}), columns="ignore")
    assert not p.exists()


@pytest.mark.parametrize("tr, name, match", [
    (Trajectory([0.0, 1e-10], R.identity(2)), "k.csv", r"^traj\.times\[1\] and traj\.times\[0\] are the same stamp in nanoseconds"),
    (Trajectory([0.0, 1e-9], R.identity(2), offset_ns=EPOCH_NS), "k.json",
     r"^traj\.times\[1\] and traj\.times\[0\] are the same float64 absolute time in JSON"),
    (Trajectory(np.zeros(0), R.identity(2)[:0]), "k.csv", r"^traj has no poses"),
])
def test_write_trajectory_refuses_what_read_trajectory_would_refuse(tmp_path, tr, name, match):
    """Stamps that collide in the file (the reader: 'duplicate time stamp') or no poses at all
    ('no rows'): an error before writing, naming the times."""
    with pytest.raises(ValueError, match=match):
        write_trajectory(tmp_path / name, tr)
    assert not (tmp_path / name).exists()
    if len(tr):  # the same times a nanosecond apart from the epoch's float resolution are fine in CSV
        write_trajectory(tmp_path / "ok.csv", Trajectory([0.0, 1e-9], R.identity(2), offset_ns=EPOCH_NS))
        assert read_trajectory(tmp_path / "ok.csv").stamps_ns().tolist() == [EPOCH_NS, EPOCH_NS + 1]
