import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import quatcurve as qc


def random_walk(n, step=0.4, seed=0):
    """n rotations, each a random step of about `step` rad from the previous one."""
    rng = np.random.default_rng(seed)
    steps = Rotation.from_rotvec(rng.normal(scale=step / np.sqrt(3), size=(n - 1, 3)))
    out = [Rotation.from_rotvec(rng.normal(size=3))]
    for s in steps:
        out.append(out[-1] * s)
    return Rotation.concatenate(out)


def all_curves(form="local"):
    """One curve of every kind (name, curve), with non-trivial shapes."""
    keys = random_walk(7, seed=1)
    return [
        ("bezier", qc.Bezier(keys[:5], times=(0.5, 2.0), form=form)),
        ("hermite", qc.Hermite(keys[0], keys[1], [0.3, -2.0, 1.0], [1.5, 0.2, -0.7],
                               times=(0.0, 1.5), revolutions=1, form=form)),
        ("bspline", qc.BSpline(keys, order=4, t0=1.0, dt=0.5, form=form)),
        ("bspline5", qc.BSpline(keys, order=5, form=form)),
        ("bspline_knots", qc.BSpline(keys, order=3, knots=[0, 0, 0, 0.4, 1.0, 1.1, 2.0, 3.0, 3.0, 3.0],
                                     form=form)),
        ("slerp", qc.PiecewiseSlerp([0.0, 0.3, 1.0, 1.2, 2.0, 2.5, 3.0], keys, form=form)),
    ]


@pytest.fixture(params=[name for name, _ in all_curves()])
def curve(request):
    return dict(all_curves())[request.param]


def interior_times(c, m=9, margin=0.03):
    """Times strictly inside the domain, away from knots of the fixtures above."""
    a, b = c.domain
    return a + (b - a) * (margin + (1 - 2 * margin) * (np.arange(m) + 0.37) / m)


# -- hypothesis profiles for the fuzz suites (tests/test_fuzz_*.py) --------------------------------
# "default" keeps the fuzz suite well under a minute and is deterministic (derandomize: the same
# examples on every run, so `make test` cannot fail on a lucky draw); QUATCURVE_FUZZ=long runs 50x
# more examples from a fresh random seed each time (`make fuzz`).
import os  # noqa: E402

from hypothesis import HealthCheck, settings  # noqa: E402

settings.register_profile(
    "default", max_examples=int(os.environ.get("QUATCURVE_FUZZ_EXAMPLES", 40)), deadline=None, derandomize=True,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
settings.register_profile(
    "long", max_examples=2000, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much],
)
settings.load_profile("long" if os.environ.get("QUATCURVE_FUZZ") == "long" else "default")


# -- every glTF file a test writes passes the Khronos glTF validator ------------------------------
# After each test that passed, every .gltf/.glb under its tmp_path is validated (one node process
# for all of them; none when the test wrote none); any error or warning fails the test (infos and
# hints are allowed; tests/gltf_validator.py lists the codes ignored: none). A test that writes
# broken glTF on purpose says so: @pytest.mark.invalid_gltf (all its files) or
# @pytest.mark.invalid_gltf("bad*.gltf", ...) (files whose path under tmp_path matches a pattern).
# Files written elsewhere (tempfile.mkdtemp in the hypothesis suites) are not seen here.
import fnmatch  # noqa: E402

import gltf_validator  # noqa: E402


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "invalid_gltf(*patterns): the test writes glTF files that are broken on purpose; the "
                   "validator skips them (all, or those whose path under tmp_path matches a pattern)")


def _gltf_files_to_validate(item):
    tmp = getattr(item, "funcargs", {}).get("tmp_path")
    if tmp is None or not tmp.is_dir():
        return []
    files = sorted(p for p in tmp.rglob("*") if p.suffix.lower() in (".gltf", ".glb") and p.is_file())
    marker = item.get_closest_marker("invalid_gltf")
    if marker is not None:
        if not marker.args:
            return []
        files = [p for p in files if not any(fnmatch.fnmatch(p.relative_to(tmp).as_posix(), pat)
                                             for pat in marker.args)]
    return files


@pytest.hookimpl(wrapper=True)
def pytest_runtest_call(item):
    result = yield  # a test that failed already is not validated
    files = _gltf_files_to_validate(item)
    if files:
        found = gltf_validator.problems(gltf_validator.validate(files))
        if found:
            pytest.fail(f"the Khronos glTF validator rejects {len(found)} issue(s) in the files this test "
                        "wrote:\n  " + "\n  ".join(found), pytrace=False)
    return result
