"""Rebuild the documentation's gallery: run the examples and the built-in scenarios, collect
their plots into docs/gallery/ and write docs/gallery.md (the page's image list).

Run from the repository root (``python docs/gallery.py``) after a change that moves a plot.
The PNGs are committed: the docs build (``mkdocs build``) only reads them, so it needs no
simulation. Each source runs at its own default settings, the ones its docstring describes:

* ``examples/*.py`` — imported as modules, as tests/test_examples.py does, and their ``main``
  called. ``snake_crawling`` writes its own figure; ``falling_cat``, ``satellite_rotors`` and
  ``snake_rolling_void`` draw theirs with ``plot=True`` (matplotlib's Agg backend, so their
  ``plt.show()`` draws nothing on screen and the current figure is saved here); the eel's
  ``main`` draws none, so the figure of its per-cycle speeds and headings is drawn here from
  the numbers ``main`` returns.
* the built-in scenarios (``locodyn list``) — ``ld.Scenario.builtin(name).run()`` and
  ``Result.plot(folder)``: the five plots ``locodyn run NAME`` writes.

``python docs/gallery.py --only falling_cat,snake3d`` rebuilds some sources only (the page
lists every PNG present in docs/gallery/).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import shutil
import sys
import tempfile
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
GALLERY = ROOT / "docs" / "gallery"
PAGE = ROOT / "docs" / "gallery.md"
DPI = 80
#: palette size of the committed PNGs (see compact)
COLORS = 128

#: example name -> (title, caption); the order of the page
EXAMPLE_CAPTIONS = {
    "snake_crawling": ("Snake crawling on the ground (`examples/snake_crawling.py`)",
                       "The 8-link snake on Hu et al.'s anisotropic friction (forward 0.11, backward 0.14, "
                       "lateral 0.20): the path of its centre of mass and the body at five instants; it crawls "
                       "forward, opposite to its head → tail wave. See [Ground contact](ground.md)."),
    "falling_cat": ("The falling cat (`examples/falling_cat.py`)",
                    "The front half's body z axis (its back) along the world z axis: −1 upside down at the "
                    "start, +1 upright after four cycles of the waist loop, at zero angular momentum."),
    "satellite_rotors": ("Satellite reoriented by its rotors (`examples/satellite_rotors.py`)",
                         "The hub's rotation angle from its start over three four-stroke cycles of rotors x and "
                         "y (±4π each): the last two strokes of a cycle undo most of the first two, and what "
                         "remains, the commutator of the strokes (about a quarter of a degree), adds up cycle "
                         "after cycle."),
    "snake_rolling_void": ("3D snake rolling in void (`examples/snake_rolling_void.py`)",
                           "The head's rotation about the body axis under the rolling gait (yaw joints "
                           "a sin 2πt, pitch joints a cos 2πt), three cycles at zero momentum: a net roll per "
                           "cycle, the geometric phase of the shape loop."),
    "eel_swimming": ("Eel swimming (`examples/eel_swimming.py`)",
                     "The built-in eel's mean speed over each of eight cycles of its anguilliform wave "
                     "(added mass, Lighthill's tail force, Morison drag), straight and with a 0.1 rad bias on "
                     "every joint, and the heading at each cycle's start: the biased wave turns the eel (clockwise "
                     "seen from above). See "
                     "[Lighthill's theory](lighthill.md)."),
}

#: the plots Result.plot writes, in the page's order, with their captions
SCENARIO_PLOTS = (
    ("base_path", "the base origin and the centre of mass seen from above"),
    ("base_attitude", "the base attitude (roll, pitch, yaw; R = Rz Ry Rx)"),
    ("joint_angles", "the joint angles"),
    ("torques", "the joint torques the gait needs"),
    ("energy", "the energy balance: E − E(0), the work of the joints and of the external forces, and "
               "the residual E − E(0) − W_joints − W_external"),
)


def compact(path):
    """Re-save a PNG with a palette of COLORS colours (Pillow, matplotlib's own dependency):
    line plots look the same at about a third of the size."""
    from PIL import Image

    with Image.open(path) as im:
        image = im.convert("RGB")
    image.quantize(colors=COLORS, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)


def _load(name):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _save_current(name):
    fig = plt.gcf()
    fig.set_size_inches(6, 3.5)
    fig.tight_layout()
    path = GALLERY / f"{name}.png"
    fig.savefig(path, dpi=DPI)
    plt.close("all")
    return [path]


def example_snake_crawling():
    with tempfile.TemporaryDirectory() as tmp:
        out = _load("snake_crawling").main(out_dir=tmp)
        path = GALLERY / "snake_crawling.png"
        shutil.copyfile(out["plot"], path)
    return [path]


def _example_with_plot(name):
    plt.close("all")
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*non-interactive.*")  # plt.show() under Agg
        _load(name).main(plot=True)
    return _save_current(name)


def example_eel_swimming():
    import numpy as np

    eel = _load("eel_swimming")
    straight, turning = eel.main(), eel.main(offset=0.1)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(7, 3.2))
    cycles = np.arange(1, len(straight["speeds"]) + 1)
    for out, label in ((straight, "straight wave"), (turning, "offset 0.1 rad")):
        ax1.plot(cycles, out["speeds"], "o-", ms=3, label=label)
        ax2.plot(np.arange(len(out["headings"])), out["headings"], "o-", ms=3, label=label)
    ax1.set(xlabel="cycle", ylabel="mean head speed (m/s)", title="speed per cycle")
    ax2.set(xlabel="cycle start", ylabel="heading (rad)", title="heading")
    ax1.legend(fontsize=8)
    fig.tight_layout()
    path = GALLERY / "eel_swimming.png"
    fig.savefig(path, dpi=DPI)
    plt.close("all")
    return [path]


def run_example(name):
    if name == "snake_crawling":
        return example_snake_crawling()
    if name == "eel_swimming":
        return example_eel_swimming()
    return _example_with_plot(name)


def run_scenario(name):
    import locodyn as ld

    result = ld.Scenario.builtin(name).run()
    with tempfile.TemporaryDirectory() as tmp:
        paths = []
        for src in result.plot(tmp):
            dst = GALLERY / f"scenario_{name}_{Path(src).name}"
            shutil.copyfile(src, dst)
            paths.append(dst)
    return paths


def write_page():
    """docs/gallery.md: every PNG present in docs/gallery/, examples first, then scenarios."""
    from locodyn.scenarios import Scenario, builtin_names

    lines = ["# Gallery", "",
             "The plots of the examples in `examples/` and of the built-in scenarios, each run at its default "
             "settings. `python docs/gallery.py` reruns them all and rewrites this page and the images in "
             "`docs/gallery/` (a few minutes, most of it the Numba kernels' first compilation); the docs build "
             "itself runs nothing.", "", "## Examples", ""]
    for name, (title, caption) in EXAMPLE_CAPTIONS.items():
        if (GALLERY / f"{name}.png").exists():
            lines += [f"### {title}", "", caption, "", f"![{name}](gallery/{name}.png)", ""]
    lines += ["## Built-in scenarios", "",
              "`locodyn run NAME` writes these five plots into its results folder (and `Result.plot(folder)` "
              "from Python); [Scenarios](scenarios.md) describes the files.", ""]
    for name in builtin_names():
        present = [(p, c) for p, c in SCENARIO_PLOTS if (GALLERY / f"scenario_{name}_{p}.png").exists()]
        if not present:
            continue
        spec = Scenario.builtin(name).spec
        lines += [f"### `{name}`", "", f"{spec.description[:1].upper()}{spec.description[1:]}; "
                  f"{spec.duration:g} s simulated.", ""]
        for plot, caption in present:
            lines += [f"![{name}: {caption}](gallery/scenario_{name}_{plot}.png)", "", f"*{caption[:1].upper()}"
                      f"{caption[1:]}.*", ""]
    PAGE.write_text("\n".join(lines).rstrip() + "\n", encoding="utf-8")


def main(argv=None):
    from locodyn.scenarios import builtin_names

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help="comma-separated example or scenario names")
    parser.add_argument("--page-only", action="store_true", help="rewrite docs/gallery.md from the PNGs present")
    args = parser.parse_args(argv)
    GALLERY.mkdir(parents=True, exist_ok=True)
    if not args.page_only:
        only = {s for s in args.only.split(",") if s}
        sources = [("example", n) for n in EXAMPLE_CAPTIONS] + [("scenario", n) for n in builtin_names()]
        unknown = only - {n for _, n in sources}
        if unknown:
            parser.error(f"unknown source(s) {sorted(unknown)}; known: {[n for _, n in sources]}")
        for kind, name in sources:
            if only and name not in only:
                continue
            t0 = time.perf_counter()
            paths = run_example(name) if kind == "example" else run_scenario(name)
            for path in paths:
                compact(path)
            size = sum(p.stat().st_size for p in paths)
            print(f"{kind} {name}: {len(paths)} PNG, {size / 1024:.0f} KiB, {time.perf_counter() - t0:.1f} s",
                  file=sys.stderr)
    write_page()
    total = sum(p.stat().st_size for p in GALLERY.glob("*.png"))
    print(f"docs/gallery/: {len(list(GALLERY.glob('*.png')))} PNG, {total / 1024:.0f} KiB; wrote {PAGE.name}",
          file=sys.stderr)


if __name__ == "__main__":
    os.chdir(ROOT)
    main()
