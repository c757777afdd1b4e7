"""Every gallery example (``docs/gallery/plot_*.py``) runs to the end and draws, without the docs.

The examples run one after the other in one fresh interpreter, as sphinx-gallery runs them (one
process, matplotlib reset between examples), but with the Agg backend, each in its own temporary
working directory with ``TMPDIR`` pointing into the test's, and its own output folder as its first
argument (the one example that writes files takes it). After each, the runner saves every figure
still open — what sphinx-gallery's scraper would take. Then one test per example checks that it
exited normally, drew at least one figure and each is a drawn image (not blank); and that no
example wrote into the source folder.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

GALLERY = Path(__file__).resolve().parents[1] / "docs" / "gallery"
EXAMPLES = sorted(GALLERY.glob("plot_*.py"))

# argv: the results file, then the examples. Each runs as __main__ in <its stem>/ with argv[1] =
# <its stem>/out; the figures left open are saved there as figure_<n>.png.
RUNNER = """
import json, os, runpy, sys, time, traceback, warnings
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
warnings.filterwarnings("ignore", "FigureCanvasAgg is non-interactive", UserWarning)  # plt.show()
results, root = {}, Path.cwd()
results_file = root / sys.argv[1]
for example in sys.argv[2:]:
    here = root / Path(example).stem
    here.mkdir()
    os.chdir(here)
    sys.argv = [example, str(here / "out")]
    start, error = time.perf_counter(), None
    try:
        runpy.run_path(example, run_name="__main__")
    except BaseException:
        error = traceback.format_exc()
    for n in plt.get_fignums():
        plt.figure(n).savefig(f"figure_{n}.png", dpi=40)
    plt.close("all")
    matplotlib.rcdefaults()
    results[Path(example).stem] = {"error": error, "seconds": time.perf_counter() - start}
os.chdir(root)
results_file.write_text(json.dumps(results))
"""


@pytest.fixture(scope="module")
def gallery_run(tmp_path_factory):
    """Runs every example once; ``(folder, results)`` with one results entry per example stem."""
    root = tmp_path_factory.mktemp("gallery")
    before = sorted(p.name for p in GALLERY.iterdir())
    env = {**os.environ, "MPLBACKEND": "Agg", "TMPDIR": str(root)}
    r = subprocess.run([sys.executable, "-c", RUNNER, "results.json", *map(str, EXAMPLES)], cwd=root, env=env,
                       capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"the gallery runner failed:\n{r.stderr[-4000:]}"
    assert sorted(p.name for p in GALLERY.iterdir()) == before, f"an example wrote into {GALLERY}"
    return root, json.loads((root / "results.json").read_text())


def test_the_gallery_has_its_examples():
    assert (GALLERY / "README.rst").is_file()  # sphinx-gallery needs the gallery's title page
    assert len(EXAMPLES) >= 8, [p.name for p in EXAMPLES]


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs_and_draws(example, gallery_run):
    root, results = gallery_run
    result = results[example.stem]
    assert result["error"] is None, f"{example.name} failed:\n{result['error']}"
    figures = sorted((root / example.stem).glob("figure_*.png"))
    assert figures, f"{example.name} drew no figure"
    for f in figures:
        pixels = np.asarray(Image.open(f).convert("L"), dtype=float)
        assert pixels.std() > 5.0, f"{example.name}: {f.name} is blank"
