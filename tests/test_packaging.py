"""The wheel `maturin build` makes holds the whole package: every Python module, the native
extension and the bundled viewer script (built by `make web` and gitignored, so maturin skips it
unless pyproject.toml includes it), and declares only the runtime dependencies."""

import os
import pathlib
import shutil
import subprocess
import sys
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "python" / "quatcurve"


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    maturin = shutil.which("maturin", path=str(pathlib.Path(sys.executable).parent)) or shutil.which("maturin")
    if maturin is None:
        pytest.skip("maturin is not installed (make test installs it)")
    if not (PACKAGE / "_viewer" / "viewer.js").exists():
        pytest.skip("the viewer bundle is not built (make web)")
    out = tmp_path_factory.mktemp("wheel")
    env = dict(os.environ, PYO3_PYTHON=sys.executable)
    proc = subprocess.run([maturin, "build", "--release", "--out", str(out), "--interpreter", sys.executable],
                          cwd=ROOT, env=env, capture_output=True, text=True, timeout=3000)
    assert proc.returncode == 0, proc.stderr[-3000:]
    (whl,) = out.glob("*.whl")
    return zipfile.ZipFile(whl)


def test_the_wheel_holds_every_module_and_the_viewer_bundle(wheel):
    names = set(wheel.namelist())
    sources = {p.relative_to(PACKAGE.parent).as_posix() for p in PACKAGE.rglob("*.py")}
    assert sources, "no package sources found"
    assert sources - names == set()
    assert "quatcurve/_viewer/viewer.js" in names
    assert any(n.startswith("quatcurve/_native") for n in names)
    bundled = wheel.read("quatcurve/_viewer/viewer.js")
    assert bundled == (PACKAGE / "_viewer" / "viewer.js").read_bytes()


def test_the_wheel_declares_only_runtime_dependencies(wheel):
    (meta,) = [n for n in wheel.namelist() if n.endswith(".dist-info/METADATA")]
    requires = [line.split(":", 1)[1].strip() for line in wheel.read(meta).decode().splitlines()
                if line.startswith("Requires-Dist:") and "extra ==" not in line]
    names = sorted(r.split(">")[0].split("=")[0].split("<")[0].strip().lower() for r in requires)
    assert names == ["numpy", "pillow", "scipy"]
