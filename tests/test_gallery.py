"""Every gallery example (``docs/gallery/plot_*.py``) runs to the end and draws, without the docs.

Each runs in its own interpreter, as a reader would run it, with the Agg backend, a temporary
working directory and ``TMPDIR`` (so whatever it writes lands there), and its output folder as the
first argument (the one example that writes files takes it). The runner saves every figure still
open at the end — where sphinx-gallery's scraper would take them — and the test checks that there
is at least one, that each is a drawn image (not blank), and that the example wrote nothing into
the source tree.
"""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

GALLERY = Path(__file__).resolve().parents[1] / "docs" / "gallery"
EXAMPLES = sorted(GALLERY.glob("plot_*.py"))

# Runs argv[1] as __main__ with argv[2:] as its arguments, then saves the open figures here.
RUNNER = """
import runpy, sys, warnings
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
warnings.filterwarnings("ignore", "FigureCanvasAgg is non-interactive", UserWarning)  # plt.show()
sys.argv = sys.argv[1:]
runpy.run_path(sys.argv[0], run_name="__main__")
for n in plt.get_fignums():
    plt.figure(n).savefig(f"figure_{n}.png", dpi=40)
"""


def test_the_gallery_has_its_examples():
    assert (GALLERY / "README.rst").is_file()  # sphinx-gallery needs the gallery's title page
    assert len(EXAMPLES) >= 8, [p.name for p in EXAMPLES]


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs_and_draws(example, tmp_path):
    before = sorted(p.name for p in GALLERY.iterdir())
    env = {**os.environ, "MPLBACKEND": "Agg", "TMPDIR": str(tmp_path)}
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-c", RUNNER, str(example), str(out)], cwd=tmp_path, env=env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, f"{example.name} failed:\n{r.stdout[-2000:]}\n{r.stderr[-4000:]}"
    figures = sorted(tmp_path.glob("figure_*.png"))
    assert figures, f"{example.name} drew no figure"
    for f in figures:
        pixels = np.asarray(Image.open(f).convert("L"), dtype=float)
        assert pixels.std() > 5.0, f"{example.name}: {f.name} is blank"
    assert sorted(p.name for p in GALLERY.iterdir()) == before, f"{example.name} wrote into {GALLERY}"
