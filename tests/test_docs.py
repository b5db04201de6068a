"""The documentation site builds with ``mkdocs build --strict`` and covers the public API.

The build runs MkDocs (Material theme, mkdocstrings' Python handler reading the docstrings
statically with griffe) on ``mkdocs.yml`` into a temporary folder; ``--strict`` makes every
warning an error: a broken link, a page missing from the nav, a docstring section griffe cannot
parse (e.g. a Google-style ``Args:`` entry naming no parameter of the signature). Then:

* every name of ``locodyn.__all__`` has a ``::: target`` directive in ``docs/api/*.md`` whose last
  dotted component is that name, and its anchor is in the built pages (so it was rendered);
* every Markdown page under ``docs/`` is in the nav (or listed in NOT_IN_NAV with its reason);
* the gallery page shows every PNG of ``docs/gallery/`` and nothing else.

MkDocs and its plugins are in the ``test`` extra: in CI (``CI`` set) a missing one fails with the
command to install them; elsewhere the test is skipped.
"""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
import time
from pathlib import Path

import pytest

import locodyn

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
CONFIG = ROOT / "mkdocs.yml"
#: the build's modules: MkDocs, the theme, mkdocstrings and its Python handler
REQUIRED = ("mkdocs", "material", "mkdocstrings", "mkdocstrings_handlers.python", "yaml")
#: Markdown files under docs/ that are deliberately not pages of the nav (path: reason)
NOT_IN_NAV: dict[str, str] = {}
#: the build is part of the test suite: it must stay quick (measured about 6 s on the 2-core machine)
BUILD_TIMEOUT_S = 300
#: a directive line of the API pages: ``::: locodyn.rnea``
DIRECTIVE = re.compile(r"^:::\s+([\w.]+)\s*$", re.MULTILINE)


def _require_mkdocs():
    missing = [m for m in REQUIRED if importlib.util.find_spec(m.split(".")[0]) is None
               or importlib.util.find_spec(m) is None]
    if not missing:
        return
    message = (f"the docs build needs {', '.join(missing)}: pip install '.[test]' (MkDocs, mkdocs-material, "
               f"mkdocstrings[python] are in the test extra)")
    if os.environ.get("CI"):
        pytest.fail(message)
    pytest.skip(message)


def _nav_pages(entries):
    for entry in entries:
        if isinstance(entry, str):
            yield entry
        elif isinstance(entry, dict):
            for value in entry.values():
                yield from _nav_pages([value] if isinstance(value, str) else value)


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    _require_mkdocs()
    out = tmp_path_factory.mktemp("site")
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1")
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--config-file", str(CONFIG),
                           "--site-dir", str(out)], cwd=ROOT, env=env, capture_output=True, text=True,
                          timeout=BUILD_TIMEOUT_S)
    seconds = time.perf_counter() - t0
    warnings = [line for line in (proc.stdout + proc.stderr).splitlines() if "WARNING" in line or "ERROR" in line]
    assert proc.returncode == 0, ("mkdocs build --strict failed (warnings are errors):\n" + "\n".join(warnings)
                                  + "\n--- full output ---\n" + proc.stdout[-3000:] + proc.stderr[-6000:])
    print(f"mkdocs build --strict: {seconds:.1f} s")
    return out


def test_site_builds_strict(site):
    for page in ("index.html", "conventions/index.html", "api/locodyn/index.html", "gallery/index.html"):
        assert (site / page).stat().st_size > 0, page


def test_public_api_documented(site):
    targets = {}
    for page in sorted((DOCS / "api").glob("*.md")):
        for target in DIRECTIVE.findall(page.read_text(encoding="utf-8")):
            targets.setdefault(target.rsplit(".", 1)[-1], []).append((target, page))
    missing = [name for name in locodyn.__all__ if name not in targets]
    assert not missing, f"public names with no '::: locodyn.…' directive in docs/api/*.md: {missing}"
    html = "".join(p.read_text(encoding="utf-8") for p in (site / "api").rglob("index.html"))
    unrendered = [target for name in locodyn.__all__ for target, _ in targets[name][:1]
                  if f'id="{target}"' not in html]
    assert not unrendered, f"API directives that rendered no anchor: {unrendered}"


def test_every_page_in_nav():
    import yaml

    nav = set(_nav_pages(yaml.safe_load(CONFIG.read_text(encoding="utf-8"))["nav"]))
    pages = {p.relative_to(DOCS).as_posix() for p in DOCS.rglob("*.md")}
    orphans = sorted(pages - nav - set(NOT_IN_NAV))
    assert not orphans, f"pages under docs/ missing from mkdocs.yml's nav (add them, or to NOT_IN_NAV): {orphans}"
    dangling = sorted(nav - pages)
    assert not dangling, f"nav entries with no page under docs/: {dangling}"


def test_gallery_lists_its_images():
    page = (DOCS / "gallery.md").read_text(encoding="utf-8")
    shown = set(re.findall(r"\]\((gallery/[\w.-]+\.png)\)", page))
    present = {p.relative_to(DOCS).as_posix() for p in (DOCS / "gallery").glob("*.png")}
    assert shown, "docs/gallery.md shows no image: run python docs/gallery.py"
    assert shown == present, (f"docs/gallery.md and docs/gallery/ differ (rerun python docs/gallery.py): "
                              f"not shown {sorted(present - shown)}, missing {sorted(shown - present)}")
