"""Sphinx configuration of the quatcurve documentation site (``make docs``).

The site is built offline and read offline: no intersphinx inventories are fetched, MathJax is
served from the site's own ``_static`` (the npm package pinned in ``web/package-lock.json``), and
the theme (furo) ships its fonts and scripts. Warnings are errors (``sphinx-build -W``): numpydoc
validation of every public docstring with the rule set of ``check_docstrings.py``, broken
cross-references to our own names (``nitpicky``), and failing gallery examples.

The API reference pages are written from the public modules' ``__all__`` each build
(:func:`write_api_pages`), so a new public name gets its page without editing this folder.
"""

from __future__ import annotations

import builtins
import importlib
import inspect
import shutil
import subprocess
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(DOCS))

from check_docstrings import EXCLUDED_CHECKS, MODULES, object_at as _object_at  # noqa: E402  (the one rule set)

import quatcurve  # noqa: E402

project = "quatcurve"
author = "the quatcurve developers"
copyright = "2026, the quatcurve developers"
release = version = getattr(quatcurve, "__version__", "")

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "matplotlib.sphinxext.plot_directive",
]

exclude_patterns = ["_build", "gallery/README.rst", "**/GALLERY_HEADER.rst"]
templates_path = ["_templates"]
# `name` (numpydoc: a parameter) is emphasis, never a reference; references use explicit roles,
# which are all checked (nitpicky).
default_role = None

# --- HTML: a self-contained theme; MathJax from the pinned npm package, copied into _static ------
html_theme = "furo"
html_title = "quatcurve"
html_static_path = ["_static"]
html_css_files = ["quatcurve.css"]
# The Rust docs are copied in as rust/ by `make docs`; the paper report as paper/ (below).
html_show_sourcelink = False
html_copy_source = False

MATHJAX = ROOT / "web" / "node_modules" / "mathjax" / "es5" / "tex-svg-full.js"
if not MATHJAX.is_file():
    raise RuntimeError(f"{MATHJAX} is missing: run `make web` (npm ci in web/) first")
html_static_path.append(str(MATHJAX))
# SVG output: the glyphs are drawn as paths, so no web font is fetched; "-full" bundles every TeX
# extension, so nothing is loaded on demand either.
mathjax_path = "tex-svg-full.js"

# --- cross-references: ours are checked, the outside world's are not fetched --------------------
# No intersphinx (it would fetch inventories): references to other packages' and Python's names
# are not resolved, and not reported; every reference to a quatcurve name must resolve.
nitpicky = True
_EXTERNAL = ("numpy", "scipy", "typing", "collections", "pathlib", "os", "io", "matplotlib",
             "mpl_toolkits", "dask", "distributed", "evo", "pygltflib", "PIL", "argparse", "dataclasses",
             "enum", "abc", "concurrent", "builtins")
nitpick_ignore_regex = [
    (r"py:.*", "(" + "|".join(_EXTERNAL) + r")(\..*)?"),
    (r"py:.*", "(" + "|".join(n for n in dir(builtins) if not n.startswith("_")) + ")"),  # int, ValueError, ...
]

# --- autodoc / autosummary / numpydoc ------------------------------------------------------------
autosummary_generate = True
autodoc_typehints = "none"  # numpydoc: the types are in the Parameters sections
autodoc_member_order = "bysource"

numpydoc_show_class_members = False  # the class template lists the members (autodoc :members:)
numpydoc_xref_param_type = False
numpydoc_validation_checks = {"all"} | EXCLUDED_CHECKS

# --- sphinx-gallery: docs/gallery/plot_*.py, executed each build into auto_examples/ -------------
# A checkout without the gallery's sources (a branch from before it) still builds: a stub page
# stands in for the gallery, and the API pages have no "Examples using" lists.
GALLERY = any((DOCS / "gallery" / f).is_file() for f in ("README.rst", "README.txt", "GALLERY_HEADER.rst"))
if not GALLERY:
    extensions.remove("sphinx_gallery.gen_gallery")
    (DOCS / "sg_execution_times.rst").unlink(missing_ok=True)  # a previous gallery build's
    (DOCS / "auto_examples").mkdir(exist_ok=True)
    (DOCS / "auto_examples" / "index.rst").write_text(
        "Gallery\n=======\n\nThis checkout has no gallery sources (``docs/gallery/``).\n")
autosummary_context = {"gallery": GALLERY}
sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "run_stale_examples": True,  # every example runs every build: a library change that breaks one fails the build
    "within_subsection_order": "FileNameSortKey",
    "remove_config_comments": True,
    "download_all_examples": False,
    "show_memory": False,
    "write_computation_times": False,  # its pages load jQuery and DataTables from CDNs
    "reset_modules": ("matplotlib",),
    "image_scrapers": ("matplotlib",),
    "reference_url": {"quatcurve": None},  # links into this site only: nothing fetched
    "doc_module": ("quatcurve",),
    "backreferences_dir": "api/backreferences",
}

# --- the plot directive (figures of the concept pages, drawn at build time) ----------------------
plot_include_source = False
plot_html_show_source_link = False
plot_html_show_formats = False
plot_formats = [("png", 110)]
plot_rcparams = {"figure.autolayout": True}
plot_working_directory = str(ROOT)  # the pages' code may read examples/


# --- the paper reproduction: `quatcurve paper --quick`, in a second process beside the build -----
# Its report (index.html, figures, CSV tables) is copied into the site as paper/; paper.rst shows
# its figures. It runs while sphinx-gallery executes the examples and the pages are read, and is
# waited for before paper.rst is read (and before anything is written).
PAPER_EXTRA = DOCS / "_build" / "paper_extra"
PAPER_OUT = PAPER_EXTRA / "paper"
PAPER_CMD = [sys.executable, "-m", "quatcurve.cli", "paper", "--quick", "--out", str(PAPER_OUT)]
html_extra_path = [str(PAPER_EXTRA)]
_paper = {}


def _start_paper(app, config):
    shutil.rmtree(PAPER_OUT, ignore_errors=True)
    PAPER_EXTRA.mkdir(parents=True, exist_ok=True)
    log = open(PAPER_EXTRA.parent / "paper.log", "w+")
    _paper["log"] = log
    _paper["proc"] = subprocess.Popen(PAPER_CMD, cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)


def _wait_for_paper(*_):
    proc = _paper.get("proc")
    if proc is None or proc.returncode is not None:
        return
    status = proc.wait()
    log = _paper["log"]
    log.seek(0)
    text = log.read()
    log.close()
    if status != 0:
        from sphinx.errors import ExtensionError

        raise ExtensionError(f"`{' '.join(PAPER_CMD[1:])}` failed (status {status}):\n{text[-3000:]}")


def _paper_source(app, docname, source):
    if docname == "paper":
        _wait_for_paper()


def _names(mod_name: str):
    mod = importlib.import_module(mod_name)
    return mod, list(getattr(mod, "__all__", []))


def write_api_pages() -> None:
    """Writes ``api/modules/<module>.rst`` for every public module of ``check_docstrings.MODULES``.

    Each page shows the module docstring and one table of its ``__all__``: a page per function or
    class (autosummary stubs in ``api/generated``), except names the package ``quatcurve`` itself
    exports, which link to their ``quatcurve.<name>`` page (one page per object). Constants are
    listed with their values on the module page.
    """
    top = {id(getattr(quatcurve, n)) for n in quatcurve.__all__}
    out = DOCS / "api" / "modules"
    out.mkdir(parents=True, exist_ok=True)
    wanted = set()
    for mod_name in MODULES:
        mod, names = _names(mod_name)
        own, reexported, constants = [], [], []
        for n in names:
            obj = getattr(mod, n)
            if not (inspect.isclass(obj) or inspect.isroutine(obj)):
                constants.append(n)
            elif mod_name != "quatcurve" and id(obj) in top:
                reexported.append(n)
            else:
                own.append(n)
        title = f"``{mod_name}``"
        lines = [f".. _api-{mod_name}:", "", title, "=" * len(title), "",
                 f".. automodule:: {mod_name}", "   :no-members:", "", f".. currentmodule:: {mod_name}", ""]
        if own:
            lines += [".. autosummary::", "   :toctree: ../generated", "   :nosignatures:", ""]
            lines += [f"   {n}" for n in own] + [""]
        if reexported:
            lines += ["Also exported by the package itself (documented there):", "",
                      ".. autosummary::", "   :nosignatures:", ""]
            lines += [f"   quatcurve.{n}" for n in reexported] + [""]
        if constants:
            lines += ["Constants", "---------", ""]
            for n in constants:
                lines += [f".. autodata:: {mod_name}.{n}", ""]
        path = out / f"{mod_name}.rst"
        wanted.add(path.name)
        text = "\n".join(lines)
        if not path.is_file() or path.read_text() != text:
            path.write_text(text)
    for stale in out.glob("*.rst"):
        if stale.name not in wanted:
            stale.unlink()


write_api_pages()


def _not_validated() -> set:
    """What check_docstrings.py does not check either: module constants (documented in their
    module's docstring or a ``#:`` comment) and the members of NamedTuple classes (documented in
    the class docstring). Anchored regexes for ``numpydoc_validation_exclude``."""
    out = set()
    for mod_name in MODULES:
        mod, public = _names(mod_name)
        for n in public:
            obj = getattr(mod, n)
            name = f"{mod_name}.{n}".replace(".", r"\.")
            if not (inspect.isclass(obj) or inspect.isroutine(obj)):
                out.add(f"^{name}$")
            elif inspect.isclass(obj) and issubclass(obj, tuple) and hasattr(obj, "_fields"):
                out.add(f"^{name}\\.")
    return out


numpydoc_validation_exclude = _not_validated()


def _no_type_docstring(app, what, name, obj, options, lines):
    """A constant without a ``#:`` comment gets no text, not the docstring of its type
    ("Built-in immutable sequence...")."""
    if what in ("data", "attribute") and lines and inspect.cleandoc(type(obj).__doc__ or "") == "\n".join(lines).strip():
        lines[:] = []


def _data_fields(cls: type) -> set:
    """Names of a class's data fields: NamedTuple and dataclass fields, annotations, and the
    names its docstring lists under Attributes or Parameters."""
    from numpydoc.docscrape import ClassDoc

    names = set(getattr(cls, "_fields", ())) | set(getattr(cls, "__dataclass_fields__", {}))
    names |= set(getattr(cls, "__annotations__", {}))
    try:
        doc = ClassDoc(cls, config={"show_class_members": False})
        names |= {p.name for section in ("Attributes", "Parameters") for p in doc[section]}
    except Exception:  # a docstring numpydoc cannot parse: its own warning says so
        pass
    return {n for n in names if not n.startswith("_")}


def _skip_member(app, what, name, obj, skip, options):
    """The fields of NamedTuples and dataclasses are described in their class docstring (as
    check_docstrings.py expects), not one by one: Python's "Alias for field number N" is not shown.
    ``:attr:`` references to them link to the class (:func:`_resolve_in_package`)."""
    if type(obj).__name__ == "_tuplegetter":
        return True
    return None


def _public_bases(app, name, obj, options, bases):
    """Private helper bases (``_Picklable``) are not part of the API: not shown, not linked."""
    bases[:] = [b for b in bases if not getattr(b, "__name__", "").startswith("_")]


_DOCUMENTED: dict = {}  # id(object) -> the names it is documented under (built on first use)


def _names_of(domain, obj) -> list:
    if not _DOCUMENTED:
        for name, entry in domain.objects.items():
            if not entry.aliased and (o := _object_at(name)) is not None:
                _DOCUMENTED.setdefault(id(o), []).append(name)
    return _DOCUMENTED.get(id(obj), [])


def _qualname(obj) -> str:
    return getattr(obj, "__qualname__", None) or getattr(getattr(obj, "fget", None), "__qualname__", "")


def _resolve_in_package(app, env, node, contnode):
    """References to quatcurve's names that Sphinx's own lookup misses, resolved by the Python
    object they name (so every way of naming a documented object works), or else not at all:

    * a path through a re-export or a private module (``quatcurve.motion.RigidMotion.fit``,
      ``quatcurve._bspline.BSpline``) or a short name in a module's docstrings
      (``:class:`BSpline``` in ``quatcurve.dynamics``): the page of that object (for an
      inherited method, its defining class's entry);
    * a data field (``:attr:`Trajectory.columns```, ``:attr:`times``` in a method of
      ``Trajectory``): the page of its class, when the class has that field;
    * a short name in a module's docstrings that exactly one documented object ends with.
    """
    if node.get("refdomain") != "py" or node.get("refspecific"):
        return None
    target, module, cls = node["reftarget"], node.get("py:module") or "", node.get("py:class") or ""
    if not (target.startswith("quatcurve") or module.startswith("quatcurve")):
        return None
    domain = env.get_domain("py")
    types = set(domain.objtypes_for_role(node["reftype"]) or [])

    def link(name, role=node["reftype"]):
        return domain.resolve_xref(env, node["refdoc"], app.builder, role, name, node, contnode)

    paths = [p for p in (f"{module}.{cls}.{target}" if module and cls else "",
                         f"{module}.{target}" if module else "", target) if p]
    for path in paths:
        obj = _object_at(path)
        if obj is None:
            continue
        names = [n for n in _names_of(domain, obj) if domain.objects[n].objtype in types]
        if len(names) > 1:
            names = [n for n in names if n.endswith("." + _qualname(obj))] or names
        if len(names) == 1:
            return link(names[0])
    if node["reftype"] in ("attr", "obj"):
        for path in paths:
            owner_path, _, field = path.rpartition(".")
            owner = _object_at(owner_path) if owner_path else None
            if inspect.isclass(owner) and field in _data_fields(owner):
                names = _names_of(domain, owner)
                if names:
                    return link(sorted(names, key=len)[0], "class")
        if "." in target:  # Trajectory.columns anywhere: the one documented class of that name
            owner, _, field = target.rpartition(".")
            classes = [n for n, e in domain.objects.items() if e.objtype in ("class", "exception")
                       and not e.aliased and n.endswith("." + owner)]
            if len(classes) == 1 and field in _data_fields(_object_at(classes[0])):
                return link(classes[0], "class")
    if module.startswith("quatcurve"):
        matches = {n for n, e in domain.objects.items()
                   if n.endswith("." + target) and e.objtype in types and not e.aliased}
        if len(matches) == 1:
            return link(matches.pop())
    return None


def setup(app):
    app.connect("config-inited", _start_paper)
    app.connect("source-read", _paper_source)
    app.connect("env-updated", _wait_for_paper)
    app.connect("autodoc-skip-member", _skip_member)
    app.connect("autodoc-process-docstring", _no_type_docstring, priority=400)  # before numpydoc
    app.connect("autodoc-process-bases", _public_bases)
    app.connect("missing-reference", _resolve_in_package)
