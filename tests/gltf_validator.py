"""The Khronos glTF validator, run from the test suite.

``web/validate.mjs`` runs the ``gltf-validator`` package pinned in ``web/package-lock.json``
(``make test`` installs it with ``npm ci``) on several files in one node process; :func:`validate`
returns its reports and :func:`problems` the errors and warnings in them, one line each.
``tests/conftest.py`` runs it after every test on the glTF files the test wrote.
"""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path
from typing import Dict, Iterable, List

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "web" / "validate.mjs"
PACKAGE = ROOT / "web" / "node_modules" / "gltf-validator"

#: The validator's severities: 0 error, 1 warning, 2 info, 3 hint. Errors and warnings fail.
SEVERITY = {0: "error", 1: "warning", 2: "info", 3: "hint"}
FAILING = (0, 1)
#: Issue codes not counted even at error or warning severity. None: every file the tests write
#: must pass clean. (An entry needs a comment saying why the validator is wrong for us.)
IGNORED: frozenset = frozenset()


def validate(paths: Iterable[Path]) -> List[Dict]:
    """The validator's report of each file, in order: ``path``, ``numErrors``, ``numWarnings``,
    ``numInfos``, ``numHints``, ``messages`` (``code``, ``severity``, ``pointer``, ``message``)."""
    paths = [str(p) for p in paths]
    node = shutil.which("node")
    if node is None or not PACKAGE.is_dir():
        raise RuntimeError(f"the glTF validator is not installed ({'no node' if node is None else PACKAGE} "
                           "missing): run `make web` (npm ci in web/)")
    proc = subprocess.run([node, str(SCRIPT), *paths], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        raise RuntimeError(f"{SCRIPT.name} exited with status {proc.returncode}: {proc.stderr.strip()}")
    results = json.loads(proc.stdout)["results"]
    if [r["path"] for r in results] != paths:
        raise RuntimeError(f"{SCRIPT.name} reported on {[r['path'] for r in results]}, asked for {paths}")
    return results


def problems(results: List[Dict]) -> List[str]:
    """Every error and warning of the reports (codes in ``IGNORED`` left out), as
    ``PATH: error CODE at POINTER: MESSAGE``."""
    return [f"{r['path']}: {SEVERITY[m['severity']]} {m['code']} at {m.get('pointer') or '/'}: {m['message']}"
            for r in results for m in r["messages"]
            if m["severity"] in FAILING and m["code"] not in IGNORED]
