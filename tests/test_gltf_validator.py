"""The Khronos glTF validator as the suite runs it (tests/gltf_validator.py, web/validate.mjs) and
the conftest.py check built on it: it finds errors and warnings, reads external buffers only from
the file's own folder, and fails a test that leaves a broken glTF file in its tmp_path."""

import base64
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import gltf_validator as gv
import quatcurve as qc
from quatcurve import export as ex

pytest_plugins = ["pytester"]

MOTION = qc.RigidMotion.bspline(np.cumsum(np.ones((5, 3)), axis=0),
                                Rotation.from_rotvec([[0, 0, 0], [0, 0, 1], [0.5, 0, 2], [0, 1, 2.5], [1, 1, 1]]))


def codes(result):
    return sorted({m["code"] for m in result["messages"] if m["severity"] in gv.FAILING})


def animation(tmp_path, name="a.gltf"):
    path = tmp_path / name
    ex.write_gltf_animation(path, MOTION, times=np.linspace(0, 4, 6))
    return path


def test_our_writers_pass_and_many_files_share_one_run(tmp_path):
    files = [animation(tmp_path, "a.gltf"), animation(tmp_path, "a.glb")]
    files += [ex.write_glb(tmp_path / f"m{s}", *ex.box_mesh()) for s in (".glb", ".gltf")]
    results = gv.validate(files)
    assert [r["path"] for r in results] == [str(f) for f in files]
    assert gv.problems(results) == []
    assert all(r["numErrors"] == r["numWarnings"] == 0 for r in results)


@pytest.mark.invalid_gltf  # broken on purpose
def test_errors_and_warnings_are_found(tmp_path):
    bad = animation(tmp_path)
    doc = json.loads(bad.read_text())
    raw = bytearray(base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1]))
    rot = doc["accessors"][doc["animations"][0]["samplers"][1]["output"]]
    start = doc["bufferViews"][rot["bufferView"]]["byteOffset"]
    raw[start:start + 16] = np.array([0, 0, 0, 0.5], "<f4").tobytes()  # a half-length rotation key
    doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(raw).decode()
    bad.write_text(json.dumps(doc))
    odd = tmp_path / "odd.gltf"
    odd.write_text(json.dumps({"asset": {"version": "2.0", "colour": "blue"}}))  # unknown property
    broken = tmp_path / "broken.glb"
    broken.write_bytes(b"glTF\x02\x00\x00\x00\x0c\x00")
    r_bad, r_odd, r_broken = gv.validate([bad, odd, broken])
    assert codes(r_bad) == ["ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION"]
    assert r_odd["numErrors"] == 0 and codes(r_odd) == ["UNEXPECTED_PROPERTY"]
    assert r_broken["numErrors"] >= 1
    lines = gv.problems([r_bad, r_odd])
    assert len(lines) == 2 and lines[0].startswith(f"{bad}: error ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED")
    assert lines[1].startswith(f"{odd}: warning UNEXPECTED_PROPERTY")


@pytest.mark.invalid_gltf("outside/*")  # buffers out of reach on purpose
@pytest.mark.parametrize("uri,readable", [("sub/data%25.bin", True), ("../data.bin", False),
                                          ("%2e%2e/data.bin", False), ("/ABS/data.bin", False),
                                          ("file:///ABS/data.bin", False), ("link.bin", False)])
def test_external_buffers_only_from_the_files_folder(tmp_path, uri, readable):
    path = animation(tmp_path)
    doc = json.loads(path.read_text())
    raw = base64.b64decode(doc["buffers"][0]["uri"].split(",", 1)[1])
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "data%.bin").write_bytes(raw)
    (tmp_path / "data.bin").write_bytes(raw)  # present, but outside the glTF file's folder below
    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "link.bin").symlink_to(tmp_path / "data.bin")  # inside, leading out
    doc["buffers"][0]["uri"] = uri.replace("/ABS", str(tmp_path))
    target = tmp_path / ("outside/a.gltf" if not readable else "a.gltf")
    target.write_text(json.dumps(doc))
    [result] = gv.validate([target])
    if readable:
        assert gv.problems([result]) == []
    else:
        io = [m for m in result["messages"] if m["code"] == "IO_ERROR"]
        assert io and "refused external resource" in io[0]["message"], result["messages"]


CONFTEST = Path(__file__).with_name("conftest.py")

INNER_TESTS = '''
import json
import pytest

BROKEN = json.dumps({"asset": {"version": "2.0"}, "scene": 3})  # no scene 3: an error
ODD = json.dumps({"asset": {"version": "2.0", "colour": "blue"}})  # a warning only
GOOD = json.dumps({"asset": {"version": "2.0"}})

def test_writes_broken(tmp_path):
    (tmp_path / "deep" / "er").mkdir(parents=True)
    (tmp_path / "deep" / "er" / "x.GLTF").write_text(BROKEN)

def test_writes_good(tmp_path):
    (tmp_path / "x.gltf").write_text(GOOD)

@pytest.mark.invalid_gltf
def test_writes_broken_on_purpose(tmp_path):
    (tmp_path / "x.gltf").write_text(BROKEN)

@pytest.mark.invalid_gltf("bad*.gltf")
def test_other_files_still_checked(tmp_path):
    (tmp_path / "bad1.gltf").write_text(BROKEN)
    (tmp_path / "odd.gltf").write_text(ODD)

def test_fails_by_itself(tmp_path):
    (tmp_path / "x.gltf").write_text(BROKEN)
    assert False, "its own failure"
'''


def test_the_check_fails_tests_that_leave_invalid_gltf(pytester):
    pytester.makeconftest(CONFTEST.read_text())
    pytester.makepyfile(test_inner=INNER_TESTS)
    result = pytester.runpytest("-p", "no:cacheprovider", "-q")
    result.assert_outcomes(passed=2, failed=3)
    out = result.stdout.str()
    assert "FAILED test_inner.py::test_writes_broken -" in out
    assert "FAILED test_inner.py::test_other_files_still_checked -" in out
    assert "FAILED test_inner.py::test_fails_by_itself - AssertionError: its own failure" in out
    result.stdout.fnmatch_lines(["*deep/er/x.GLTF: error UNRESOLVED_REFERENCE at /scene*",
                                 "*odd.gltf: warning UNEXPECTED_PROPERTY*"])
    assert "bad1.gltf" not in out
