"""The documentation site (``make docs`` into ``docs/_build/html``) and the code on its pages.

* The built site loads nothing from the network: no ``http(s)://`` or ``//`` resource in any
  page or stylesheet, and every local resource a page names exists.
* In headless Chromium (Debian's ``chromium``, driven over ``--remote-debugging-pipe`` with the
  DevTools protocol), the index, the gallery (its thumbnails), every API page, the concept pages
  (MathJax) and the paper page load with no console error or warning, no script exception and no
  failed request, and every image decodes. The same checker is shown catching a page with a
  broken image, a script error and a request for the network.
* The code on the pages runs: the ``>>>`` examples of the hand-written pages (doctest), the
  ``$ quatcurve ...`` commands of the how-to guides, and the README's Python example.

The site tests skip when the site was not built (pytest run on its own); ``make test`` builds
the docs first.
"""

from __future__ import annotations

import doctest
import json
import os
import re
import select
import shlex
import shutil
import subprocess
import time
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
SITE = DOCS / "_build" / "html"
GALLERY = DOCS / "gallery"
# the hand-written pages (not the generated API stubs, the gallery output or the build)
PAGES = sorted(p for p in DOCS.rglob("*.rst")
               if not {"_build", "generated", "modules", "auto_examples", "gallery", "backreferences"}
               & set(p.relative_to(DOCS).parts[:-1]) and p.name != "sg_execution_times.rst")


@pytest.fixture(scope="module")
def site():
    if not (SITE / "index.html").is_file():
        pytest.skip(f"the documentation site is not built ({SITE / 'index.html'} is missing): run `make docs`")
    return SITE


# -- no network: resources of every page ----------------------------------------------------------

class _Resources(HTMLParser):
    """The URLs a page *loads* (scripts, stylesheets, icons, images, frames, media), not links."""

    LOADS = {("script", "src"), ("img", "src"), ("img", "srcset"), ("source", "src"), ("source", "srcset"),
             ("iframe", "src"), ("embed", "src"), ("object", "data"), ("video", "src"), ("audio", "src"),
             ("video", "poster"), ("input", "src")}

    def __init__(self):
        super().__init__()
        self.urls, self.links = [], []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        for name, value in attrs:
            if value and (tag, name) in self.LOADS:
                self.urls += [u.split()[0] for u in value.split(",")] if name == "srcset" else [value]
        if tag == "link" and a.get("href") and set((a.get("rel") or "").split()) & {
                "stylesheet", "icon", "preload", "modulepreload", "prefetch", "manifest", "shortcut"}:
            self.urls.append(a["href"])


REMOTE = re.compile(r"^(?:[a-z][a-z0-9+.-]*:)?//", re.I)
CSS_URL = re.compile(r"""(?:url\(\s*['"]?|@import\s+['"])([^'")\s]+)""")


def _local_target(page: Path, url: str):
    """The file a relative URL of ``page`` names (None for data: and fragment-only URLs)."""
    if url.startswith(("data:", "#", "about:", "blob:")):
        return None
    path = url.split("#")[0].split("?")[0]
    return (page.parent / path).resolve() if path else None


def test_the_site_loads_nothing_from_the_network_and_every_resource_and_link_exists(site):
    pages = sorted(site.rglob("*.html"))
    sheets = sorted(site.rglob("*.css"))
    assert len(pages) > 100 and any(p.parts[-3:] == ("rust", "quatcurve", "index.html") for p in pages)
    remote, missing, broken = [], [], []
    for page in pages:
        parser = _Resources()
        parser.feed(page.read_text(encoding="utf-8", errors="replace"))
        for url in parser.urls:
            if REMOTE.match(url) or url.startswith(("http:", "https:")):
                remote.append(f"{page.relative_to(site)}: {url}")
            elif (target := _local_target(page, url)) is not None and not target.exists():
                missing.append(f"{page.relative_to(site)}: {url}")
        for url in parser.links:  # links into the site (the Rust docs, the paper report, ...)
            if not REMOTE.match(url) and not re.match(r"^[a-z][a-z0-9+.-]*:", url, re.I):
                if (target := _local_target(page, url)) is not None and not target.exists():
                    broken.append(f"{page.relative_to(site)}: {url}")
    for sheet in sheets:
        for url in CSS_URL.findall(sheet.read_text(encoding="utf-8", errors="replace")):
            if REMOTE.match(url) or url.startswith(("http:", "https:")):
                remote.append(f"{sheet.relative_to(site)}: {url}")
    assert remote == [], "resources loaded from the network:\n" + "\n".join(remote[:20])
    assert missing == [], "resources that are not in the site:\n" + "\n".join(missing[:20])
    assert broken == [], "links to pages that are not in the site:\n" + "\n".join(broken[:20])


def test_math_is_rendered_by_the_sites_own_mathjax(site):
    page = (site / "concepts" / "cumulative_form.html").read_text()
    scripts = re.findall(r'<script[^>]*src="([^"]*)"', page)
    mathjax = [s for s in scripts if "tex-svg-full" in s]
    assert mathjax and not REMOTE.match(mathjax[0]), scripts
    assert (site / "concepts" / mathjax[0].split("?")[0]).resolve().is_file()
    assert page.count('class="math') >= 5


# -- headless Chromium over the DevTools protocol -------------------------------------------------

CHROMIUM_FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--mute-audio", "--window-size=1280,2000",
    "--host-resolver-rules=MAP * ~NOTFOUND",  # no name resolves: any network request fails (an error)
]


def _high_fd(fd: int) -> int:
    import fcntl

    high = fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)
    os.close(fd)
    return high


class Chromium:
    """One headless Chromium, driven over ``--remote-debugging-pipe`` (fd 3: commands in, fd 4:
    replies and events out, NUL-separated JSON)."""

    def __init__(self, exe: str, profile: Path):
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()
        # the child's ends above fd 10 first, so that moving them to 3 and 4 clobbers neither (and
        # dup2 onto another number leaves the copy inheritable)
        to_child_r, from_child_w = (_high_fd(fd) for fd in (to_child_r, from_child_w))

        def fds():
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        self.proc = subprocess.Popen([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", "--remote-debugging-pipe",
                                      "about:blank"], preexec_fn=fds, close_fds=False,
                                     stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf, self._id, self.events = b"", 0, []
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
        for domain in ("Page", "Runtime", "Log", "Network"):
            self.call(f"{domain}.enable", session=True)

    def _read(self, timeout: float):
        end = time.monotonic() + timeout
        while b"\0" not in self._buf:
            left = end - time.monotonic()
            if left <= 0 or not select.select([self._from_child], [], [], left)[0]:
                raise TimeoutError("chromium did not answer")
            chunk = os.read(self._from_child, 1 << 16)
            if not chunk:
                raise EOFError("chromium closed the pipe: " + self.proc.stderr.read().decode(errors="replace")[-2000:])
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, session: bool = False, timeout: float = 60, **params):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = self.session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        while True:
            reply = self._read(timeout)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, timeout: float = 60):
        for i, e in enumerate(self.events):
            if e.get("method") == method:
                return self.events.pop(i)
        end = time.monotonic() + timeout
        while True:
            e = self._read(max(0.0, end - time.monotonic()))
            if e.get("method") == method:
                return e
            self.events.append(e)

    def evaluate(self, expression: str, timeout: float = 60):
        r = self.call("Runtime.evaluate", session=True, timeout=timeout, expression=expression,
                      awaitPromise=True, returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expression[:80]}...: {r['exceptionDetails']}")
        return r["result"].get("value")

    def close(self):
        try:
            self.call("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        os.close(self._to_child)
        os.close(self._from_child)


# After the load event: every image loaded eagerly (thumbnails may be lazy) and decoded; MathJax,
# when the page has it, done typesetting. Returns each image's URL and natural width.
SETTLE = """(async () => {
  const imgs = [...document.images];
  for (const i of imgs) i.loading = "eager";
  await Promise.all(imgs.map(i => i.decode().catch(() => null)));
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) await MathJax.startup.promise;
  await new Promise(r => setTimeout(r, 50));
  return {images: imgs.map(i => [i.currentSrc || i.src, i.naturalWidth]),
          math: document.querySelectorAll("mjx-container").length,
          unrendered: document.querySelectorAll(".math:not(:has(mjx-container))").length};
})()"""


def problems_of(browser: Chromium, url: str):
    """Loads ``url``; returns (problems, settle info): console errors and warnings, script
    exceptions, failed requests and images that did not decode."""
    browser.events.clear()
    browser.call("Page.navigate", session=True, url=url)
    browser.wait_for("Page.loadEventFired")
    info = browser.evaluate(SETTLE)
    found = []
    for e in browser.events:
        m, p = e.get("method"), e.get("params", {})
        if m == "Runtime.consoleAPICalled" and p["type"] in ("error", "warning", "assert"):
            found.append("console." + p["type"] + ": " + " ".join(str(a.get("value", a.get("description", "")))
                                                                 for a in p["args"]))
        elif m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            found.append("exception: " + (d.get("exception", {}).get("description") or d.get("text", "")))
        elif m == "Log.entryAdded" and p["entry"]["level"] in ("error", "warning"):
            found.append(f"{p['entry']['source']} {p['entry']['level']}: {p['entry']['text']} {p['entry'].get('url', '')}")
        elif m == "Network.loadingFailed":
            found.append(f"request failed: {p.get('errorText')} ({p.get('type')})")
    found += [f"image not decoded: {src}" for src, width in info["images"] if width == 0]
    return found, info


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    """A Chromium session; a skip (with Chromium's words) only when it cannot start here at all."""
    exe = shutil.which("chromium")
    if exe is None:
        pytest.skip("chromium is not installed (`make test` installs Debian's chromium package)")
    try:
        b = Chromium(exe, tmp_path_factory.mktemp("chromium-profile"))
    except (TimeoutError, EOFError, StopIteration, OSError) as e:
        pytest.skip(f"chromium cannot run here: {e}")
    yield b
    b.close()


def test_the_checker_catches_a_broken_image_a_script_error_and_a_network_request(browser, tmp_path):
    from PIL import Image

    Image.new("RGB", (4, 3), "red").save(tmp_path / "ok.png")
    (tmp_path / "good.html").write_text('<!DOCTYPE html><title>g</title><img src="ok.png">')
    (tmp_path / "bad.html").write_text(
        '<!DOCTYPE html><title>b</title><img src="missing.png"><img src="ok.png">'
        '<script>undefinedFunction();</script><script>console.error("boom")</script>'
        '<link rel="stylesheet" href="https://cdn.example.org/x.css">')
    found, info = problems_of(browser, (tmp_path / "good.html").as_uri())
    assert found == [] and info["images"] == [[(tmp_path / "ok.png").as_uri(), 4]]
    found, _ = problems_of(browser, (tmp_path / "bad.html").as_uri())
    text = "\n".join(found)
    assert "image not decoded: " + (tmp_path / "missing.png").as_uri() in found, text
    assert re.search(r"exception: ReferenceError: undefinedFunction is not defined", text), text
    assert "console.error: boom" in found, text
    assert re.search(r"request failed: net::ERR_NAME_NOT_RESOLVED \(Stylesheet\)", text), text


def _site_pages(site: Path):
    """The pages opened in Chromium: the hand-written pages, the gallery and its examples, every
    module page of the API and the first class or function page of each module (all API pages
    share their template and scripts; the resources of every page are checked without a browser
    above). QUATCURVE_DOCS_PAGES=all opens every page of the API (a few minutes)."""
    pages = [site / "index.html", site / "auto_examples" / "index.html", site / "api" / "index.html",
             site / "paper.html", site / "rust.html", site / "development.html", site / "rust" / "quatcurve" / "index.html"]
    pages += sorted((site / "concepts").glob("*.html")) + sorted((site / "howto").glob("*.html"))
    pages += [site / "getting_started.html"]  # (the gallery examples: the thumbnail test below)
    modules = sorted((site / "api" / "modules").glob("*.html"))
    generated = sorted((site / "api" / "generated").glob("*.html"))
    pages += modules
    if os.environ.get("QUATCURVE_DOCS_PAGES") == "all":
        return pages + generated
    for m in modules:
        own = [g for g in generated if g.stem.rsplit(".", 1)[0] == m.stem]
        pages += own[:1]
    return pages


def test_the_pages_load_in_chromium_without_errors(site, browser):
    pages = _site_pages(site)
    assert all(p.is_file() for p in pages), [str(p) for p in pages if not p.is_file()]
    failures = {}
    for page in pages:
        found, info = problems_of(browser, page.as_uri())
        if found:
            failures[str(page.relative_to(site))] = found
        if page.name in ("cumulative_form.html", "conventions.html", "paper.html", "torque.html"):
            assert info["math"] > 0 and info["unrendered"] == 0, (page, info)
    assert failures == {}, json.dumps(failures, indent=1)[:4000]


def test_the_gallery_shows_a_thumbnail_for_every_example(site, browser):
    examples = sorted(GALLERY.glob("plot_*.py"))
    if not examples:
        pytest.skip("this checkout has no gallery examples (docs/gallery/plot_*.py)")
    found, info = problems_of(browser, (site / "auto_examples" / "index.html").as_uri())
    assert found == []
    thumbs = [src for src, width in info["images"] if "_thumb" in src and width > 0]
    names = {re.sub(r"^sphx_glr_(.*)_thumb\.(png|svg)$", r"\1", src.rsplit("/", 1)[-1]) for src in thumbs}
    assert names == {e.stem for e in examples}, (names, [e.stem for e in examples])
    # and each example's page shows at least one figure it made
    for e in examples:
        found, info = problems_of(browser, (site / "auto_examples" / f"{e.stem}.html").as_uri())
        figures = [src for src, width in info["images"] if f"sphx_glr_{e.stem}_" in src and width > 0]
        assert found == [] and figures, (e.stem, found, info["images"])


def test_the_api_reference_has_a_page_for_every_public_name(site):
    """Every name check_docstrings.py validates has an entry in the API pages: under its own path,
    or once under the package for a name the package re-exports (quatcurve.motion.RigidMotion is
    documented as quatcurve.RigidMotion)."""
    import sys

    sys.path.insert(0, str(DOCS))
    try:
        from check_docstrings import object_at, public_names
    finally:
        sys.path.remove(str(DOCS))
    anchors = set()
    for page in (site / "api").rglob("*.html"):
        anchors.update(re.findall(r'<dt class="sig[^"]*" id="([^"]+)"', page.read_text()))
    documented = {id(object_at(a)) for a in anchors} - {id(None)}
    names = public_names()
    missing = [n for n in names if n not in anchors and id(object_at(n)) not in documented]
    assert len(names) > 100 and missing == [], missing


# -- the code on the pages runs -------------------------------------------------------------------

@pytest.fixture
def in_tmp(tmp_path, monkeypatch):
    """A working folder with the repository's examples/ beside it (the pages' relative paths)."""
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("page", [p for p in PAGES if ">>> " in p.read_text()],
                         ids=lambda p: str(p.relative_to(DOCS)))
def test_page_examples_run(page, in_tmp):
    import matplotlib

    matplotlib.use("Agg")
    result = doctest.testfile(str(page), module_relative=False, encoding="utf-8",
                              optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    assert result.attempted > 0 and result.failed == 0, f"{result.failed} of {result.attempted} examples failed"


COMMAND = re.compile(r"^\s+\$ (quatcurve .+)$", re.M)


@pytest.mark.parametrize("page", [p for p in PAGES if COMMAND.search(p.read_text())],
                         ids=lambda p: str(p.relative_to(DOCS)))
def test_page_commands_run(page, in_tmp, capsys):
    from quatcurve.cli import main

    commands = COMMAND.findall(page.read_text())
    for cmd in commands:
        args = shlex.split(cmd)[1:]
        status = main(args)
        out = capsys.readouterr()
        assert status == 0, f"`{cmd}` exited {status}: {out.err[-1000:]}"
        for flag in ("--out", "--plot"):
            if flag in args:
                target = in_tmp / args[args.index(flag) + 1]
                assert target.exists() and (target.is_dir() or target.stat().st_size > 0), (cmd, target)


def test_the_readme_example_runs(in_tmp):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert blocks, "the README has no Python example"
    for code in blocks:
        exec(compile(code, "README.md", "exec"), {"__name__": "readme"})
    assert "make docs" in text and "docs/_build/html/index.html" in text
