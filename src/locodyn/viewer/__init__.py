"""The browser viewer: one self-contained HTML file (three.js inlined, no network at view time)
showing a simulated trajectory in 3D — :func:`write_viewer`. docs/viewer.md describes the page
and its data; ``scene`` computes what is drawn, ``page`` writes the file."""

from locodyn.viewer.page import render_page, three_version, write_viewer
from locodyn.viewer.scene import scene_data

__all__ = ["render_page", "scene_data", "three_version", "write_viewer"]
