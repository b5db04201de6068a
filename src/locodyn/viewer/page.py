"""The self-contained viewer page: the template ``viewer.html`` with the scene data (JSON), the
vendored three.js (``vendor/three.min.js``, global THREE with OrbitControls) and the page script
``viewer.js`` inlined, so the file opens offline in any browser with WebGL."""

from __future__ import annotations

import json
import os
import re
from functools import lru_cache

import locodyn
from locodyn.viewer.scene import scene_data

HERE = os.path.dirname(os.path.abspath(__file__))
VENDOR = os.path.join(HERE, "vendor")
_SLOT = re.compile(r"@(DATA|THREE|VIEWER|VERSION|THREE_VERSION)@")


@lru_cache(maxsize=None)
def _read(path: str) -> str:
    with open(path, encoding="utf-8") as fh:
        return fh.read()


def three_version() -> str:
    """The version of the vendored three.js (first word after ``three`` in ``vendor/VERSION``)."""
    return _read(os.path.join(VENDOR, "VERSION")).split()[1]


def _script(text: str, what: str) -> str:
    """``text`` checked to be safe inside a <script> element (no closing tag in it)."""
    if re.search(r"</script", text, re.IGNORECASE):
        raise ValueError(f"{what} holds '</script' and cannot be inlined in the page")
    return text


def render_page(data: dict) -> str:
    """The HTML text of the viewer for ``data`` (:func:`locodyn.viewer.scene.scene_data`)."""
    # JSON inside a script element: '<' escaped so no '</script>' (or '<!--') can end it early
    payload = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("<", "\\u003c")
    slots = {
        "DATA": payload,
        "THREE": _script(_read(os.path.join(VENDOR, "three.min.js")), "vendor/three.min.js"),
        "VIEWER": _script(_read(os.path.join(HERE, "viewer.js")), "viewer.js"),
        "VERSION": locodyn.__version__,
        "THREE_VERSION": three_version(),
    }
    # one pass over the template: a slot's text is never scanned again
    return _SLOT.sub(lambda m: slots[m.group(1)], _read(os.path.join(HERE, "viewer.html")))


def write_viewer(model, trajectory, path, max_frames=None, title=None) -> str:
    """Write the browser viewer of ``trajectory`` (a :class:`~locodyn.Trajectory` of ``model``)
    to the HTML file ``path``; return ``path``.

    The page is one file with no network access at view time: it shows each body's shapes
    (visual, else collision; a skeleton of balls and rods for a model without geometry) posed at
    every sample by locodyn's forward kinematics, the base path, and the contact force arrows when
    the trajectory has contact rows; with a time slider, play/pause, playback speed and an orbit
    camera. ``max_frames``: at most this many samples are embedded (default
    :data:`locodyn.viewer.scene.MAX_FRAMES`, subsampled evenly); ``title``: the page's title
    (default the model name). The file is written next to ``path`` and renamed onto it, so
    ``path`` is never left half-written.
    """
    from locodyn.viewer.scene import MAX_FRAMES

    text = render_page(scene_data(model, trajectory, max_frames or MAX_FRAMES, title))
    path = os.fspath(path)
    tmp = f"{path}.partial"
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


__all__ = ["render_page", "three_version", "write_viewer"]
