"""A self-contained HTML page that plays a glTF 2.0 binary (``.glb``) with three.js.

:func:`viewer_page` returns the page: the ``.glb`` embedded as base64 and the three.js viewer
(``web/viewer.js`` bundled with the pinned ``three`` package by ``make build``, kept in
``quatcurve/_viewer/viewer.js``) inlined, so the one file plays from ``file://`` and fetches
nothing. :func:`write_viewer` checks the file and writes the page; ``quatcurve view FILE.glb``
calls it and opens the page.

The page plays the first animation in a loop (play/pause, a time slider, orbit with the mouse);
``PAGE.html?t=0.25`` shows time 0.25 s still, ``?clip=N`` another animation. It publishes the
world and local pose of every node (``window.quatcurveView``, and as JSON in ``<pre id="state">``)
for tests: see ``web/viewer.js``.

Constants: ``VIEWER_SCRIPT`` (the path of the bundled script), ``MAX_VIEW_BYTES`` (256 MiB, the
largest ``.glb`` embedded in a page: base64 makes the page 4/3 of it, and browsers hold it in
memory several times while decoding).
"""

from __future__ import annotations

import base64
import html
from pathlib import Path
from typing import Union

from ._gltf_read import GltfDocument

__all__ = ["viewer_page", "write_viewer", "VIEWER_SCRIPT", "MAX_VIEW_BYTES"]

#: The bundled viewer script (three.js + ``web/viewer.js``), written by ``make build``.
VIEWER_SCRIPT = Path(__file__).with_name("_viewer") / "viewer.js"
#: The largest ``.glb`` embedded in a page (base64 makes the page 4/3 of it; browsers hold it in
#: memory several times while decoding).
MAX_VIEW_BYTES = 256 * 2**20

_PAGE = """<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{title} - quatcurve view</title>
<style>
  html, body {{ margin: 0; height: 100%; overflow: hidden; font: 14px system-ui, sans-serif; }}
  #view {{ display: block; width: 100%; height: calc(100% - 40px); }}
  #bar {{ display: flex; gap: 10px; align-items: center; height: 40px; padding: 0 10px;
          box-sizing: border-box; background: #e4e4de; }}
  #time {{ flex: 1; }}
  #clock {{ font-variant-numeric: tabular-nums; min-width: 11em; text-align: right; }}
  #state {{ display: none; }}
</style>
</head>
<body>
<canvas id="view"></canvas>
<div id="bar"><button id="play">play</button><input id="time" type="range" min="0" value="0">
<span id="clock"></span><span>{title}</span></div>
<pre id="state"></pre>
<script id="glb" type="application/octet-stream">
{glb}
</script>
<script>
{script}
</script>
</body>
</html>
"""


def _script() -> str:
    try:
        text = VIEWER_SCRIPT.read_text(encoding="utf-8")
    except OSError:
        raise RuntimeError(f"the viewer script {VIEWER_SCRIPT} is missing: `make build` bundles it "
                           "(three.js from web/package-lock.json)") from None
    # Inside <script>, only "</script" (any case) and "<!--" would end or change the element.
    low = text.lower()
    if "</script" in low or "<!--" in low:
        raise RuntimeError(f"{VIEWER_SCRIPT} contains '</script' or '<!--' and cannot be inlined")
    return text


def viewer_page(glb: bytes, title: str = "glTF") -> str:
    """Make the self-contained HTML page that plays a glTF binary.

    The bytes are embedded as base64 (76-character lines) in a ``<script
    type="application/octet-stream">`` element and the bundled viewer script is inlined, so the
    page fetches nothing.

    Parameters
    ----------
    glb : bytes
        The bytes of a ``.glb`` file (not checked here: :func:`write_viewer` checks files).
    title : str, optional
        The page's title, shown HTML-escaped (default ``"glTF"``).

    Returns
    -------
    str
        The HTML page.

    Raises
    ------
    RuntimeError
        If the bundled viewer script is missing (``make build`` bundles it) or cannot be
        inlined.

    See Also
    --------
    write_viewer : Check a file and write its page.

    Examples
    --------
    >>> from quatcurve.viewer import viewer_page
    >>> page = viewer_page(b"glTF", title="<a & b>")
    >>> "<title>&lt;a &amp; b&gt; - quatcurve view</title>" in page   # the title, escaped
    True
    >>> "Z2xURg==" in page                                            # base64 of b"glTF"
    True
    """
    b64 = base64.b64encode(glb).decode("ascii")
    lines = "\n".join(b64[i:i + 76] for i in range(0, len(b64), 76))
    return _PAGE.format(title=html.escape(title), glb=lines, script=_script())


def write_viewer(glb_path: Union[str, Path], out: Union[str, Path]) -> Path:
    """Check a ``.glb`` file and write the HTML page that plays it.

    The file must be a glTF 2.0 binary whose container and JSON read (chunk lengths checked
    against the file's size), at most ``MAX_VIEW_BYTES`` (256 MiB), with every buffer and image
    inside it: a URI other than ``data:`` is refused, as the page fetches nothing. The page is
    :func:`viewer_page`'s, titled with the file's name; ``quatcurve view FILE.glb`` calls this
    and opens it.

    Parameters
    ----------
    glb_path : str or pathlib.Path
        The ``.glb`` file.
    out : str or pathlib.Path
        The HTML file to write (overwritten if it exists).

    Returns
    -------
    pathlib.Path
        `out`.

    Raises
    ------
    ValueError
        If the file cannot be read, is not a glTF binary, is too large, is damaged, or refers
        to a separate file (``buffers[i].uri`` or ``images[i].uri``); the message names the
        file.
    RuntimeError
        If the bundled viewer script is missing.
    OSError
        If `out` cannot be written.

    See Also
    --------
    quatcurve.export.write_gltf_animation : Write an animated ``.glb``.

    Examples
    --------
    >>> import os, tempfile
    >>> from quatcurve.export import box_mesh, write_glb
    >>> from quatcurve.viewer import write_viewer
    >>> tmp = tempfile.TemporaryDirectory()
    >>> box = write_glb(os.path.join(tmp.name, "box.glb"), *box_mesh())
    >>> page = write_viewer(box, os.path.join(tmp.name, "box.html"))
    >>> "<title>box.glb - quatcurve view</title>" in page.read_text(encoding="utf-8")
    True
    >>> gltf = write_glb(os.path.join(tmp.name, "box.gltf"), *box_mesh())   # JSON, not binary
    >>> write_viewer(gltf, os.path.join(tmp.name, "gltf.html"))
    Traceback (most recent call last):
    ...
    ValueError: ...box.gltf: not a glTF binary (.glb): it does not start with 'glTF'
    >>> tmp.cleanup()
    """
    path = Path(glb_path)
    try:
        size = path.stat().st_size
        with open(path, "rb") as f:
            head = f.read(4)
    except OSError as e:
        raise ValueError(f"{path}: cannot be read ({e.strerror or e})") from None
    if head != b"glTF":
        raise ValueError(f"{path}: not a glTF binary (.glb): it does not start with 'glTF'")
    if size > MAX_VIEW_BYTES:
        raise ValueError(f"{path}: {size} bytes, more than the {MAX_VIEW_BYTES} a page embeds")
    doc = GltfDocument(path)
    for key in ("buffers", "images"):
        for i, item in enumerate(doc.array(key)):
            uri = item.get("uri") if isinstance(item, dict) else None
            if isinstance(uri, str) and not uri.startswith("data:"):
                raise doc.error(f"{key}[{i}].uri {uri[:60]!r} is a separate file; the page embeds only "
                                "the .glb itself (pack the file into one .glb)")
    page = viewer_page(path.read_bytes(), title=path.name)
    out = Path(out)
    out.write_text(page, encoding="utf-8")
    return out
