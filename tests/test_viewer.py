"""``quatcurve view``: the self-contained three.js page, rendered in headless Chromium (Debian's
``chromium``, installed by ``make test``) at two animation times; the animated node's world pose
from the page's hook (three.js's own AnimationMixer and scene graph) against the keys we wrote and
the curve they sample; the screenshots drawn and different; no console errors."""

import base64
import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation, Slerp

import quatcurve as qc
from quatcurve import export as ex
from quatcurve import viewer
from quatcurve.cli import main

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",  # WebGL on the CPU
    "--host-resolver-rules=MAP * ~NOTFOUND",  # no name resolves: the page must need no network
    "--enable-logging=stderr", "--v=0",  # console messages on stderr as INFO:CONSOLE lines
    "--window-size=640,480", "--virtual-time-budget=3000",
]
STATE = re.compile(r'<pre id="state">(.*?)</pre>', re.S)
CONSOLE = re.compile(r":CONSOLE[^\]]*\] (.*)")
# Chromium's own notice when the screenshot reads the WebGL canvas back (its GPU process, not the
# page, writes it to the console): performance advice, not an error of the page.
BROWSER_NOTICE = re.compile(r"GL Driver Message \(OpenGL, Performance, .*\): GPU stall due to ReadPixels")


@pytest.fixture(scope="module")
def chromium(tmp_path_factory):
    """The chromium executable, after a probe: a skip (with Chromium's words) only when it cannot
    run here at all; once it runs, anything wrong with the page is a failure."""
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium is not installed (`make test` installs Debian's chromium package)")
    d = tmp_path_factory.mktemp("probe")
    (d / "p.html").write_text("<p id=probe>ok</p>")
    try:
        proc = subprocess.run([exe, *CHROMIUM_FLAGS, f"--user-data-dir={d / 'profile'}", "--dump-dom",
                               (d / "p.html").as_uri()], capture_output=True, text=True, timeout=180)
    except subprocess.TimeoutExpired:
        pytest.skip("chromium did not render a one-line page within 180 s")
    if '<p id="probe">ok</p>' not in proc.stdout:
        tail = " | ".join(proc.stderr.strip().splitlines()[-3:])
        pytest.skip(f"chromium cannot run here (status {proc.returncode}): {tail}")
    return exe


def render(exe, page, times, folder):
    """Renders ``page?t=T`` for each time at once (one Chromium each, fresh profiles); returns per
    time the page's state (JSON hook), the console lines and the screenshot (RGB array)."""
    procs = []
    for i, t in enumerate(times):
        shot = folder / f"shot{i}.png"
        cmd = [exe, *CHROMIUM_FLAGS, f"--user-data-dir={folder / f'profile{i}'}", f"--screenshot={shot}",
               "--dump-dom", f"{page.as_uri()}?t={t!r}"]
        procs.append((subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True), shot))
    out = []
    for proc, shot in procs:
        try:
            dom, err = proc.communicate(timeout=300)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.communicate()
            raise AssertionError("chromium did not finish rendering the page within 300 s")
        m = STATE.search(dom)
        assert m, f"the page published no state (status {proc.returncode}); stderr: {err[-2000:]}"
        console = [c for c in CONSOLE.findall(err) if not BROWSER_NOTICE.search(c)]
        out.append((json.loads(html.unescape(m.group(1))), console, np.asarray(Image.open(shot).convert("RGB"))))
    return out


def motion():
    """A head-turn-like motion: 0°, 50°, 120°, 170° about a tilted axis over 3 s while moving."""
    times = np.array([0.0, 1.0, 2.0, 3.0])
    axis = np.array([0.3, 0.2, 1.0]) / np.linalg.norm([0.3, 0.2, 1.0])
    rots = Rotation.from_rotvec(np.radians([0, 50, 120, 170])[:, None] * axis)
    pos = np.array([[0, 0, 0], [0.5, 0.2, 0], [1.2, 0.3, 0.1], [1.5, 0.0, 0.3]])
    return qc.RigidMotion.interpolate(times, pos, rots)


def test_the_page_plays_the_animation_in_headless_chromium(chromium, tmp_path):
    m = motion()
    glb, page = tmp_path / "turn.glb", tmp_path / "turn.html"
    keys = ex.write_gltf_animation(glb, m, fps=30)
    assert main(["view", str(glb), "--out", str(page), "--no-open"]) == 0
    times = [0.75, 2.25]
    frames = render(chromium, page, times, tmp_path)

    slerp = Slerp(keys.times, Rotation.from_quat(keys.quats))
    poses = []
    for t, (state, console, _) in zip(times, frames):
        assert state["ready"] and state["errors"] == [] and console == [], (state["errors"], console)
        assert state["clips"] == [{"name": "body_motion", "duration": pytest.approx(3.0, abs=1e-6)}]
        [node] = state["nodes"]
        assert node["name"] == "body" and node["animated"] and state["time"] == t
        p, q = np.array(node["position"]), np.array(node["quaternion"])
        # three.js samples the keys as the glTF spec says for LINEAR: lerp and slerp (float32 keys)
        lerp = np.array([np.interp(t, keys.times, keys.positions[:, j]) for j in range(3)])
        assert np.abs(p - lerp).max() < 1e-5
        assert (Rotation.from_quat(q).inv() * slerp(t)).magnitude() < 1e-5
        # ... and the keys sample our curve: within the chord error of 1/30 s steps
        p_curve, r_curve = m.pose(np.array([t]))
        assert np.abs(p - p_curve[0]).max() < 1e-3
        assert (Rotation.from_quat(q).inv() * r_curve[0]).magnitude() < 1e-3
        poses.append((p, Rotation.from_quat(q)))
    # the node moved between the frames as the curve says
    (p0, r0), (p1, r1) = poses
    pc, rc = m.pose(np.array(times))
    assert np.linalg.norm(p1 - p0) > 0.5 and (r0.inv() * r1).magnitude() > np.radians(60)
    assert abs(np.linalg.norm(p1 - p0) - np.linalg.norm(pc[1] - pc[0])) < 2e-3
    assert abs((r0.inv() * r1).magnitude() - (rc[0].inv() * rc[1]).magnitude()) < 2e-3

    # WebGL drew the scene: the canvas (the image above the 40 px bar) is not one colour, and the
    # two frames differ there (the box moved; grid and axes stay)
    a, b = (f[2][:-40].astype(int) for f in frames)
    assert a.shape == b.shape and a.shape[0] > 300
    for img in (a, b):
        background = np.median(img.reshape(-1, 3), axis=0)
        assert (np.abs(img - background).max(axis=2) > 40).sum() > 500, "nothing drawn on the canvas"
    assert (np.abs(a - b).max(axis=2) > 40).sum() > 100, "the two frames look the same"


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.tags, self.refs = [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        self.refs += [(tag, k, v) for k, v in attrs if k in ("src", "href", "srcset", "data", "action")]


def test_the_page_is_self_contained(tmp_path):
    glb = tmp_path / "m.glb"
    ex.write_gltf_animation(glb, motion(), fps=10)
    assert main(["view", str(glb), "--no-open"]) == 0  # default: m.html beside m.glb
    text = (tmp_path / "m.html").read_text()
    parser = _Refs()
    parser.feed(text)
    assert parser.refs == [] and parser.tags.count("script") == 2  # nothing loaded from anywhere
    blob = re.search(r'<script id="glb" type="application/octet-stream">(.*?)</script>', text, re.S).group(1)
    assert base64.b64decode("".join(blob.split())) == glb.read_bytes()


def test_view_opens_the_page_in_the_browser(tmp_path, monkeypatch, capfd):
    glb = tmp_path / "m.glb"
    ex.write_gltf_animation(glb, motion(), fps=10)
    opened = []
    monkeypatch.setattr("webbrowser.open", lambda url: opened.append(url) or True)
    assert main(["view", str(glb), "--out", str(tmp_path / "p.html")]) == 0
    assert opened == [(tmp_path / "p.html").resolve().as_uri()]
    assert capfd.readouterr().err == f"quatcurve view: wrote {tmp_path / 'p.html'}\n"
    monkeypatch.setattr("webbrowser.open", lambda url: False)  # no browser: say where the page is
    assert main(["view", str(glb), "--out", str(tmp_path / "p.html")]) == 0
    assert capfd.readouterr().err.splitlines()[-1] == f"quatcurve view: no web browser found; open {opened[0]}"


def _glb_with_external_buffer(folder):
    """A valid .glb (no content) whose one buffer is the file x.bin beside it."""
    import struct

    (folder / "x.bin").write_bytes(bytes(4))
    doc = json.dumps({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 4, "uri": "x.bin"}]}).encode()
    doc += b" " * (-len(doc) % 4)
    (folder / "ext.glb").write_bytes(struct.pack("<4sII", b"glTF", 2, 20 + len(doc))
                                     + struct.pack("<II", len(doc), 0x4E4F534A) + doc)
    return folder / "ext.glb"


@pytest.mark.invalid_gltf("bad.glb")  # garbage on purpose
@pytest.mark.parametrize("make,args,message", [
    (lambda d: d / "none.glb", [], r"^none\.glb: cannot be read \(No such file or directory\)$"),
    (lambda d: (d / "a.gltf").write_text('{"asset": {"version": "2.0"}}') and d / "a.gltf", [],
     r"^a\.gltf: not a glTF binary \(\.glb\): it does not start with 'glTF'$"),
    (lambda d: (d / "bad.glb").write_bytes(b"glTF\x02\x00\x00\x00\xff\xff\x00\x00") and d / "bad.glb", [],
     r"^bad\.glb: GLB file of 12 bytes is shorter than its 20-byte header$"),
    (_glb_with_external_buffer, [], r"^ext\.glb: buffers\[0\]\.uri 'x\.bin' is a separate file; the page embeds only"),
    (lambda d: ex.write_glb(d / "m.glb", *ex.box_mesh()), ["--out", "m.txt"], r"^quatcurve view: --out must end in \.html"),
    (lambda d: ex.write_glb(d / "m.glb", *ex.box_mesh()), ["--out", "no/m.html"], r"^--out no/m\.html: no such folder"),
])
def test_view_errors_are_one_line_status_2(tmp_path, monkeypatch, capfd, make, args, message):
    monkeypatch.chdir(tmp_path)
    path = Path(make(tmp_path)).name
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["view", path, "--no-open", *args]) == 2
    err = capfd.readouterr().err
    assert len(err.splitlines()) == 1 and re.match(message, err.strip()), err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing written


def test_the_page_escapes_its_title():
    page = viewer.viewer_page(b"glTF", title='</title><script>alert("x")</script>')
    assert "<script>alert" not in page and "&lt;/title&gt;&lt;script&gt;" in page
