"""``quatcurve paper``: one HTML report reproducing the paper's figures and claims.

The report is a list of *sections*, each produced by a function ``f(ctx) -> Section`` and
registered with the :func:`section` decorator. Every module of this package (except those
starting with ``_``) is imported when the report is built, so adding a section is one file::

    # python/quatcurve/report/motion.py
    from . import Section, section

    @section("Rigid motions (Figures 7-10)", order=70)
    def rigid_motions(ctx):
        path = ctx.path("fig7.png")          # files go into the output folder
        ...                                  # draw, write CSVs with ctx.write_csv(...)
        return Section(html="<p>...</p>", files=["fig7.png"])

Sections are emitted in ``order`` (then name). A section that raises is reported as failed in
the page (with the error) and makes :func:`build` return a non-empty ``failures`` list;
the rest of the report is still written.

>>> sorted(s.order for s in registered())[:1]
[10]
"""

from __future__ import annotations

import csv
import html
import importlib
import os
import pkgutil
import time
import traceback
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Sequence

__all__ = ["Context", "Section", "section", "registered", "build", "html_table"]


@dataclass
class Section:
    """What a section function returns: an HTML fragment and the files it wrote (relative to
    the output folder; each is linked or shown by the fragment, and listed under it)."""

    html: str
    files: List[str] = field(default_factory=list)


@dataclass
class Context:
    """Settings shared by the sections.

    ``out``: the output folder; ``trials``: random trials per setting of the torque
    experiment; ``quick``: a small, fast setting (for tests); ``seed``: base random seed.
    """

    out: str
    trials: int = 40
    quick: bool = False
    seed: int = 1995

    def path(self, name: str) -> str:
        """Absolute path of an output file ``name`` (the folder exists)."""
        return os.path.join(self.out, name)

    def write_csv(self, name: str, header: Sequence[str], rows: Sequence[Sequence[object]]) -> str:
        """Writes ``name`` (CSV with a header row) into the output folder; returns ``name``."""
        with open(self.path(name), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for r in rows:
                w.writerow([_fmt(v) for v in r])
        return name


def _fmt(v: object) -> object:
    if isinstance(v, float):
        return f"{v:.10g}"
    return v


@dataclass
class _Entry:
    title: str
    order: int
    func: Callable[[Context], Section]


_REGISTRY: Dict[str, _Entry] = {}


def section(title: str, order: int = 50) -> Callable[[Callable[[Context], Section]], Callable[[Context], Section]]:
    """Registers ``func(ctx) -> Section`` as a report section titled ``title``."""

    def deco(func: Callable[[Context], Section]) -> Callable[[Context], Section]:
        _REGISTRY[f"{func.__module__}.{func.__name__}"] = _Entry(title, order, func)
        return func

    return deco


def _discover() -> None:
    for m in pkgutil.iter_modules(__path__):
        if not m.name.startswith("_"):
            importlib.import_module(f"{__name__}.{m.name}")


def registered() -> List[_Entry]:
    """The registered sections in report order."""
    _discover()
    return sorted(_REGISTRY.values(), key=lambda e: (e.order, e.title))


def html_table(header: Sequence[str], rows: Sequence[Sequence[object]], csv_name: Optional[str] = None) -> str:
    """An HTML table (numbers to 4 significant digits), with a link to its CSV if given."""
    def cell(v: object) -> str:
        if isinstance(v, float):
            return f"{v:.4g}"
        return html.escape(str(v))

    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{cell(v)}</td>" for v in r) + "</tr>" for r in rows)
    link = f'<p class="csv">Table as CSV: <a href="{html.escape(csv_name)}">{html.escape(csv_name)}</a></p>' if csv_name else ""
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>{link}"


_CSS = """
body { font-family: sans-serif; max-width: 70em; margin: 2em auto; line-height: 1.4; color: #222; }
h1 { font-size: 1.6em; } h2 { border-bottom: 1px solid #ccc; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.9em; }
td, th { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th { background: #eee; } img { max-width: 100%; border: 1px solid #ddd; }
.fail { color: #a00; } .claim { background: #f5f5e8; padding: 0.5em 1em; border-left: 4px solid #bb8; }
.csv, .files { font-size: 0.85em; color: #555; }
"""


def build(out: str, trials: int = 40, quick: bool = False, seed: int = 1995) -> Dict[str, object]:
    """Runs every section and writes ``out/index.html``; returns ``{"index": path, "failures":
    [titles], "seconds": {title: s}}``."""
    os.makedirs(out, exist_ok=True)
    ctx = Context(out=out, trials=int(trials), quick=bool(quick), seed=int(seed))
    parts, failures, seconds = [], [], {}
    toc = []
    for i, e in enumerate(registered()):
        anchor = f"s{i + 1}"
        toc.append(f'<li><a href="#{anchor}">{html.escape(e.title)}</a></li>')
        start = time.perf_counter()
        try:
            s = e.func(ctx)
            body = s.html
            if s.files:
                links = ", ".join(f'<a href="{html.escape(f)}">{html.escape(f)}</a>' for f in s.files)
                body += f'<p class="files">Files: {links}</p>'
        except Exception:  # a failed section must not hide the others
            failures.append(e.title)
            body = f'<pre class="fail">{html.escape(traceback.format_exc())}</pre>'
        seconds[e.title] = time.perf_counter() - start
        parts.append(f'<h2 id="{anchor}">{html.escape(e.title)}</h2>\n{body}')
    mode = "quick" if quick else "full"
    page = (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>quatcurve: the paper, checked</title>"
        f"<style>{_CSS}</style></head><body>"
        "<h1>Kim, Kim &amp; Shin (SIGGRAPH 1995), reproduced by quatcurve</h1>"
        "<p>Every figure and number below was computed by the <code>quatcurve</code> package "
        f"(<code>quatcurve paper</code>, {mode} setting, {ctx.trials} trials per setting, seed {ctx.seed}). "
        "Angular rates are physical (rad/s, rad/s²), body frame.</p>"
        f"<ol>{''.join(toc)}</ol>" + "\n".join(parts) + "</body></html>"
    )
    index = os.path.join(out, "index.html")
    with open(index, "w", encoding="utf-8") as f:
        f.write(page)
    return {"index": index, "failures": failures, "seconds": seconds}
