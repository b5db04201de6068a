"""The files of a run: plots (matplotlib, Agg), the animation (GIF by Pillow; MP4 of the same
frames by ffmpeg where it is on PATH, :mod:`locodyn.scenarios.video`) and the atomic results folder (written to a temporary sibling, renamed into place only when complete)."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile

import numpy as np

from locodyn.scenarios.runner import base_positions, base_rotations, centers_of_mass, rpy

#: file names of the plots
PLOTS = ("base_path.png", "base_attitude.png", "joint_angles.png", "torques.png", "energy.png")
#: the marker file that says a folder is a scenario's results (so a later run may replace it)
MARKER = "summary.json"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def plot(model, tr, folder) -> list[str]:
    """Write the PNG plots of :data:`PLOTS` into ``folder``; return their paths."""
    plt = _pyplot()
    P = base_positions(model, tr.q)
    com = centers_of_mass(model, tr.q)
    nqb = {"free": 7, "planar": 3, "fixed": 0}[model.base]
    paths = []

    def save(fig, name):
        fig.tight_layout()
        path = os.path.join(folder, name)
        fig.savefig(path, dpi=90)
        plt.close(fig)
        paths.append(path)

    fig, ax = plt.subplots(figsize=(5, 4.5))
    ax.plot(P[:, 0], P[:, 1], label="base origin")
    ax.plot(com[:, 0], com[:, 1], label="centre of mass")
    ax.plot(com[0, 0], com[0, 1], "ko", ms=4, label="start")
    ax.set(xlabel="x (m)", ylabel="y (m)", title="path seen from above")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=8)
    save(fig, PLOTS[0])

    fig, ax = plt.subplots(figsize=(6, 3.5))
    angles = rpy(base_rotations(model, tr.q))
    for k, label in enumerate(("roll", "pitch", "yaw")):
        ax.plot(tr.t, angles[:, k], label=label)
    ax.set(xlabel="t (s)", ylabel="rad", title="base attitude (R = Rz Ry Rx)")
    ax.legend(fontsize=8)
    save(fig, PLOTS[1])

    for name, data, ylabel, title in (
            (PLOTS[2], tr.q[:, nqb:], "rad (m)", "joint angles"),
            (PLOTS[3], tr.tau, "N m (N)", "joint torques")):
        fig, ax = plt.subplots(figsize=(6, 3.5))
        for j, joint in enumerate(tr.joint_names):
            ax.plot(tr.t, data[:, j], lw=1, label=joint)
        ax.set(xlabel="t (s)", ylabel=ylabel, title=title)
        if 0 < len(tr.joint_names) <= 12:
            ax.legend(fontsize=6, ncol=2)
        save(fig, name)

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(tr.t, tr.energy - tr.energy[0], label="E − E(0)")
    ax.plot(tr.t, tr.joint_work, label="work of the joints")
    ax.plot(tr.t, tr.external_work, label="work of the external forces")
    ax.plot(tr.t, tr.energy_residual(), "k--", lw=1, label="residual")
    ax.set(xlabel="t (s)", ylabel="J", title="energy balance")
    ax.legend(fontsize=8)
    save(fig, PLOTS[4])
    return paths


def _segments(model, W_H):
    """Per geometry of the model's collision shapes (visual if none): (kind, a (3,), b (3,), radius)
    in the world at the body poses W_H (nb, 4, 4); a sphere or disc has a = b."""
    geoms = [g for g in model.geometries if g.role == "collision"] or list(model.geometries)
    out = []
    for g in geoms:
        H = W_H[g.body]
        R, p = H[:3, :3] @ g.R_BG, H[:3, :3] @ g.p_BG + H[:3, 3]
        if g.kind in ("cylinder", "capsule"):
            half = 0.5 * float(g.size[1]) * R[:, 2]
            out.append((p - half, p + half, float(g.size[0])))
        elif g.kind in ("sphere", "disc"):
            out.append((p, p, float(g.size[0])))
        elif g.kind == "box":
            half = 0.5 * float(g.size[0]) * R[:, 0]
            out.append((p - half, p + half, 0.5 * float(min(g.size[1], g.size[2]))))
        else:  # a mesh: its origin
            out.append((p, p, 0.01))
    return out


def animate(model, tr, path, view="top", frames=60, fps=15, mp4=None) -> str:
    """An animated GIF of the bodies' collision geometry (segments and circles) along ``tr``,
    seen from above (x–y), the side (x–z) or in 3D; ``frames`` frames at most, ``fps`` frames
    per second. With ``mp4`` (a path) the same frames also go to an MP4 through ffmpeg
    (:func:`locodyn.scenarios.video.write_mp4`; FileNotFoundError without ffmpeg)."""
    plt = _pyplot()
    from PIL import Image

    from locodyn.algorithms.kinematics import forward_kinematics

    idx = np.unique(np.linspace(0, len(tr) - 1, min(frames, len(tr))).round().astype(int))
    poses = [forward_kinematics(model, tr.q[k]) for k in idx]
    shapes = [_segments(model, H) for H in poses]
    pts = np.array([[p for a, b, _ in s for p in (a, b)] for s in shapes]).reshape(-1, 3)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    pad = 0.1 * max(float(np.max(hi - lo)), 1e-3) + 0.02
    lo, hi = lo - pad, hi + pad
    axes = {"top": (0, 1), "side": (0, 2)}.get(view)
    fig = plt.figure(figsize=(4.5, 3.6), dpi=80)
    ax = fig.add_subplot(projection="3d") if view == "3d" else fig.add_subplot()
    # a line width in points for a radius in m: the axes span about 3.5 in = 250 pt
    pt_per_m = 250.0 / float(np.max(hi - lo))
    path_xyz = base_positions(model, tr.q)
    dims = (0, 1, 2) if view == "3d" else axes
    if view == "3d":
        ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]), xlabel="x (m)", ylabel="y (m)",
               zlabel="z (m)")
    else:
        i, j = axes
        ax.set(xlim=(lo[i], hi[i]), ylim=(lo[j], hi[j]), xlabel="xyz"[i] + " (m)", ylabel="xyz"[j] + " (m)")
        ax.set_aspect("equal")
    # the artists are made once and moved frame by frame (redrawing the axes costs 10x more)
    trail, = ax.plot(*([[]] * len(dims)), color="0.6", lw=0.8)
    bodies = []
    for a, b, r in shapes[0]:
        width = max(1.0, 2 * r * pt_per_m)
        dot = bool(np.allclose(a, b))
        line, = ax.plot(*([[]] * len(dims)), color="tab:green", lw=width, solid_capstyle="round",
                        marker="o" if dot else None, ms=width if dot else 0)
        bodies.append(line)
    title = ax.set_title("")

    def move(line, pts):
        if view == "3d":
            line.set_data_3d(*pts)
        else:
            line.set_data(pts[0], pts[1])

    # the axes, ticks and labels are drawn once; each frame restores them and draws the moving
    # artists only (blitting), then goes to Pillow: 10x faster than PillowWriter, which redraws the
    # whole figure per frame (measured 80 ms a frame, 2/3 of it the axis text)
    fig.set_dpi(80)
    if view != "3d":
        title.set_text(f"{tr.model_name}   t = {tr.t[-1]:.2f} s")  # room for it, then blank
        fig.tight_layout()
        title.set_text("")
    fig.canvas.draw()
    background = fig.canvas.copy_from_bbox(fig.bbox)
    rgb = []
    for f, s in enumerate(shapes):
        move(trail, [path_xyz[:idx[f] + 1, d] for d in dims])
        for line, (a, b, _) in zip(bodies, s):
            move(line, [[a[d], b[d]] for d in dims])
        title.set_text(f"{tr.model_name}   t = {tr.t[idx[f]]:.2f} s")
        fig.canvas.restore_region(background)
        for artist in (trail, *bodies):
            ax.draw_artist(artist)
        fig.draw_artist(title)
        rgb.append(np.asarray(fig.canvas.buffer_rgba())[:, :, :3].copy())
    plt.close(fig)
    # one 64-colour palette (median cut) of the first, middle and last frames side by side, every
    # frame mapped onto it: 0.5 ms a frame instead of 19 ms for a median cut of each
    palette = Image.fromarray(np.hstack([rgb[0], rgb[len(rgb) // 2], rgb[-1]])).quantize(
        colors=64, method=Image.Quantize.MEDIANCUT)
    images = [Image.fromarray(frame).quantize(palette=palette, dither=Image.Dither.NONE) for frame in rgb]
    images[0].save(path, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps), loop=0)
    if mp4 is not None:
        from locodyn.scenarios.video import write_mp4

        write_mp4(rgb, mp4, fps)
    return path


def prepare_out(out: str) -> None:
    """Refuse an ``out`` that is a file, or a non-empty folder that is not an earlier run's."""
    if os.path.exists(out):
        if not os.path.isdir(out):
            raise FileExistsError(f"--out {out}: expected a folder, found a file")
        entries = os.listdir(out)
        if entries and MARKER not in entries:
            raise FileExistsError(f"--out {out}: the folder is not empty and holds no earlier results "
                                  f"({MARKER}); choose another or empty it")


@contextlib.contextmanager
def atomic_folder(out: str):
    """Yield a temporary folder beside ``out``; on success it replaces ``out`` (an earlier run's
    results, or nothing); on any error or interrupt it is removed, with the parent folders it
    created, and ``out`` is left as it was."""
    prepare_out(out)
    out = os.path.abspath(out)
    parent = os.path.dirname(out)
    created = []
    folder = parent
    while not os.path.exists(folder):
        created.append(folder)
        folder = os.path.dirname(folder)
    os.makedirs(parent, exist_ok=True)
    tmp = tempfile.mkdtemp(dir=parent, prefix=f".{os.path.basename(out)}.partial-")
    try:
        yield tmp
        old = None
        if os.path.exists(out):
            old = tempfile.mkdtemp(dir=parent, prefix=f".{os.path.basename(out)}.old-")
            os.rmdir(old)
            os.rename(out, old)
        os.rename(tmp, out)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for folder in created:  # deepest first
            try:
                os.rmdir(folder)
            except OSError:
                break
        raise


def write_json(path, data) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2, allow_nan=False)
        fh.write("\n")
