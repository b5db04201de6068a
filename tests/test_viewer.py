"""The browser viewer (viewer.html): its data against locodyn's forward kinematics, and the page
in headless Chromium (Debian's chromium, driven by Playwright): it loads without console errors
and without a network request, draws a non-blank canvas, the slider moves the robot, the drawn
body poses equal the forward kinematics, contact arrows appear on the ground.

Chromium is looked for at /usr/bin/chromium (or ``LOCODYN_CHROMIUM``); without it (or without
Playwright) the browser tests fail in CI (``CI`` set: .ci/run installs it) and skip elsewhere.
"""

from __future__ import annotations

import io
import os
import pathlib
import shutil

import numpy as np
import pytest

import locodyn as ld
from locodyn.viewer import scene_data
from locodyn.viewer.scene import FORMAT, decode, shown_samples
from random_urdf import random_urdf

#: float32 pose data: an entry of W_H_B (rotation entries, positions in m up to a few m) is off
#: by at most a few float32 ulps (2^-24 relative) of its size (measured 3.0e-8 over the 11 drawn
#: frames of snake3d)
POSE_TOL = 1e-6
#: a drawn canvas: the standard deviation of its grey levels (0–255) is above this (a blank one
#: is 0; snake3d on its grid measured 15.0)
MIN_PIXEL_STD = 2.0
#: two frames of a moving robot: more than this fraction of the canvas's pixels changed by more
#: than CHANGED_LEVELS grey levels (measured 1.1e-3 between t = 0 and 0.2 s of snake3d at 800×600,
#: still in its ramp; 6.5e-3 at 0.5 s; exactly 0 for the same frame drawn twice)
MIN_CHANGED_FRACTION, CHANGED_LEVELS = 2e-4, 16
#: Chromium's flags in this sandbox (as root, closed network); Playwright adds a new empty
#: --user-data-dir of its own; SwiftShader gives WebGL without a GPU
CHROMIUM_FLAGS = ["--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--enable-unsafe-swiftshader"]
VIEWPORT = {"width": 800, "height": 600}
#: snake3d's run for the browser tests: short, 11 samples
DURATION = 0.2


# --- runs and files (no browser) ---------------------------------------------------------------


@pytest.fixture(scope="module")
def snake():
    """A short snake3d run (the README's scenario): its Result."""
    return ld.Scenario.builtin("snake3d", [f"duration={DURATION}"]).run()


@pytest.fixture(scope="module")
def snake_page(snake, tmp_path_factory):
    """viewer.html of the snake run, written by Result.save (as `locodyn run` does)."""
    folder = tmp_path_factory.mktemp("viewer") / "snake3d"
    names = snake.save(folder, plots=False, animation=False)
    assert "viewer.html" in names
    return folder / "viewer.html"


def test_poses_equal_forward_kinematics(snake):
    model, tr = snake.model, snake.trajectory
    data = scene_data(model, tr)
    N, nb = len(tr), model.nbodies
    assert data["format"] == FORMAT and data["frames"] == N
    poses = decode(data["poses"], (N, nb, 12))
    for k in (0, N // 2, N - 1):
        H = ld.forward_kinematics(model, tr.q[k])
        err = max(np.abs(poses[k, :, :9].reshape(nb, 3, 3) - H[:, :3, :3]).max(),
                  np.abs(poses[k, :, 9:] - H[:, :3, 3]).max())
        assert err <= POSE_TOL, f"frame {k}: |poses − FK| = {err:.3g} > {POSE_TOL}"
    np.testing.assert_allclose(decode(data["t"], (N,)), tr.t, rtol=0, atol=POSE_TOL)
    np.testing.assert_allclose(decode(data["path"], (N, 3)), tr.q[:, :3], rtol=0, atol=POSE_TOL)
    # snake3d's ten cylinders, each on its body
    assert [s["body"] for s in data["shapes"]] == list(range(nb))
    assert {s["kind"] for s in data["shapes"]} == {"cylinder"} and not data["fallback"]


def test_subsampling_keeps_both_ends():
    k = shown_samples(10_001, 2000)
    assert k[0] == 0 and k[-1] == 10_000 and len(k) == 2000 and np.all(np.diff(k) > 0)
    assert np.array_equal(shown_samples(7, 2000), np.arange(7))


def _still(model, n=3):
    """A Trajectory of ``model`` at n random configurations (the viewer reads t, q, contacts)."""
    rng = np.random.default_rng(3)
    Q = np.stack([model.random_configuration(rng) for _ in range(n)])
    z = np.zeros
    return ld.Trajectory(np.linspace(0.0, 0.1, n), Q, z((n, model.nv)), z((n, model.nv_base)),
                         z((n, model.nv - model.nv_base)), z((n, model.nbodies, 6)), z(n), z(n),
                         tuple(model.joint_names), (), model.name, model.base, "rk4")


@pytest.fixture(scope="module")
def bare_model(tmp_path_factory):
    """A random URDF tree without any geometry (the skeleton fallback)."""
    path = tmp_path_factory.mktemp("bare") / "bare.urdf"
    path.write_text(random_urdf(np.random.default_rng(5), 6, name="bare"))
    return ld.load_urdf(path, base="fixed")


def test_fallback_skeleton_for_a_model_without_geometry(bare_model):
    model = bare_model
    assert not model.geometries
    data = scene_data(model, _still(model))
    assert data["fallback"]
    balls = [s for s in data["shapes"] if s["kind"] == "sphere"]
    rods = [s for s in data["shapes"] if s["kind"] == "cylinder"]
    assert sorted(s["body"] for s in balls) == list(range(model.nbodies))
    # each rod runs from its body's origin to a child's origin: its end, R e_z L, is that origin
    H = ld.forward_kinematics(model, _still(model).q[0])
    for s in rods:
        R, p, L = np.reshape(s["R"], (3, 3)), np.array(s["p"]), s["size"][1]
        end = H[s["body"], :3, :3] @ (p + 0.5 * L * R[:, 2]) + H[s["body"], :3, 3]
        d = np.linalg.norm(H[:, :3, 3] - end, axis=1)
        assert d.min() < 1e-12
    assert len(rods) == sum(1 for i, par in enumerate(model.parents) if par >= 0
                            and np.linalg.norm(H[i, :3, 3] - H[par, :3, 3]) > 1e-9)


def test_a_body_without_shapes_gets_a_ball():
    cat = ld.load("cat")  # the spine: massless, no shape
    data = scene_data(cat, _still(cat))
    spine = cat.body_index("spine")
    assert not data["fallback"] and len(data["shapes"]) == len(cat.geometries) + 1
    assert [s["kind"] for s in data["shapes"] if s["body"] == spine] == ["sphere"]


def test_write_viewer_is_one_self_contained_file(snake, tmp_path):
    path = ld.write_viewer(snake.model, snake.trajectory, tmp_path / "v.html")
    text = open(path, encoding="utf-8").read()
    assert "<script src" not in text and "<link" not in text and "import(" not in text.split("@DATA@")[0]
    assert "locodyn-viewer/1" in text and "OrbitControls" in text
    assert os.listdir(tmp_path) == ["v.html"]


def test_bad_trajectory_is_refused(snake, bare_model):
    with pytest.raises(ValueError, match=r"trajectory.q: expected \(N ≥ 1, nq = "):
        scene_data(bare_model, snake.trajectory)


# --- the page in headless Chromium -------------------------------------------------------------


def _chromium() -> str:
    path = os.environ.get("LOCODYN_CHROMIUM") or shutil.which("chromium") or "/usr/bin/chromium"
    return path if os.path.exists(path) else ""


def _missing(what: str):
    message = (f"{what}: the viewer's browser tests need Debian's chromium (apt-get install -y chromium) "
               f"and Playwright (pip install '.[test]')")
    if os.environ.get("CI"):
        pytest.fail(message + " — CI must have them (.ci/run installs chromium)")
    pytest.skip(message)


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        _missing("playwright is not installed")
    exe = _chromium()
    if not exe:
        _missing("no chromium at /usr/bin/chromium (or LOCODYN_CHROMIUM)")
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=exe, headless=True, args=CHROMIUM_FLAGS)
        yield b
        b.close()


class Page:
    """A viewer page open in Chromium, with the console errors, page errors and requests it made."""

    def __init__(self, browser, path):
        self.page = browser.new_page(viewport=VIEWPORT)
        self.errors, self.requests = [], []
        self.page.on("console", lambda m: self.errors.append(f"console.{m.type}: {m.text}")
                     if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"page error: {e}"))
        url = pathlib.Path(path).resolve().as_uri()
        self.page.on("request", lambda r: self.requests.append(r.url) if r.url != url else None)
        self.page.goto(url)
        self.page.wait_for_function("window.locodynViewer && window.locodynViewer.ready", timeout=30_000)

    def js(self, expr, arg=None):
        return self.page.evaluate(expr, arg)

    def grey(self) -> np.ndarray:
        """The canvas, screenshot as grey levels (H, W) float."""
        from PIL import Image

        png = self.page.locator("#view canvas").screenshot()
        return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=float)

    def close(self):
        self.page.close()


@pytest.fixture
def open_page(browser):
    pages = []

    def opener(path):
        pages.append(Page(browser, path))
        return pages[-1]

    yield opener
    for p in pages:
        p.close()


def test_page_loads_offline_without_errors_and_draws(open_page, snake_page, snake):
    page = open_page(snake_page)
    assert page.errors == [], page.errors
    assert page.requests == [], f"the page fetched {page.requests}"
    assert page.js("locodynViewer.frames") == len(snake.trajectory)
    assert page.js("locodynViewer.shapeCount") == snake.model.nbodies
    page.page.click("#play")  # playing at load: pause it
    assert page.js("locodynViewer.playing()") is False
    std = page.grey().std()
    assert std > MIN_PIXEL_STD, f"blank canvas: grey-level std {std:.3g} ≤ {MIN_PIXEL_STD}"


def test_slider_moves_the_robot(open_page, snake_page, snake):
    page = open_page(snake_page)
    page.page.click("#play")  # it plays at load: pause
    page.page.select_option("#speed", "0.1")  # 0.1× real time: 2 s of wall time for the 0.2 s run
    page.page.focus("#time")
    page.page.keyboard.press("Home")
    assert page.js("locodynViewer.frame()") == 0 and page.js("locodynViewer.playing()") is False
    first = page.grey()
    assert np.abs(page.grey() - first).mean() == 0.0  # paused: the same picture
    page.page.click("#play")
    page.page.focus("#time")
    page.page.keyboard.press("End")  # moving the slider pauses the playback
    assert page.js("locodynViewer.playing()") is False
    assert page.js("locodynViewer.frame()") == len(snake.trajectory) - 1
    assert page.page.inner_text("#clock") == f"t = {snake.trajectory.t[-1]:.3f} s"
    changed = (np.abs(page.grey() - first) > CHANGED_LEVELS).mean()
    assert changed > MIN_CHANGED_FRACTION, \
        f"the picture did not change with the slider: {changed:.3g} of the pixels ≤ {MIN_CHANGED_FRACTION}"
    assert page.errors == [], page.errors


def test_drawn_poses_equal_forward_kinematics(open_page, snake_page, snake):
    page = open_page(snake_page)
    model, tr = snake.model, snake.trajectory
    k = len(tr) // 2 + 1
    page.js("k => locodynViewer.setFrame(k)", k)
    H = ld.forward_kinematics(model, tr.q[k])
    drawn = np.array([page.js("i => locodynViewer.bodyMatrixWorld(i)", i) for i in range(model.nbodies)])
    drawn = drawn.reshape(model.nbodies, 4, 4).transpose(0, 2, 1)  # three's elements are column-major
    err = np.abs(drawn - H).max()
    assert err <= POSE_TOL, f"frame {k}: |drawn W_H_B − forward kinematics| = {err:.3g} > {POSE_TOL}"


def test_contact_arrows_on_the_ground(open_page, tmp_path):
    result = ld.Scenario.builtin("snake_ground", ["duration=0.1"]).run()
    assert result.trajectory.contacts is not None
    path = result.view(tmp_path / "viewer.html")
    page = open_page(path)
    last = len(result.trajectory) - 1
    page.js("k => locodynViewer.setFrame(k)", last)
    in_contact = int(result.trajectory.contacts.in_contact[last].sum())
    assert in_contact > 0
    assert page.js("locodynViewer.visibleArrows()") == in_contact
    assert page.errors == [], page.errors


def test_fallback_page_draws(open_page, bare_model, tmp_path):
    path = ld.write_viewer(bare_model, _still(bare_model), tmp_path / "viewer.html")
    page = open_page(path)
    assert page.errors == [], page.errors
    std = page.grey().std()
    assert std > MIN_PIXEL_STD, f"blank canvas: grey-level std {std:.3g} ≤ {MIN_PIXEL_STD}"
