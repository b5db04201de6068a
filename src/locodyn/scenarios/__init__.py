"""Scenarios: a robot, a gait, an environment, an initial state, an integrator and the outputs,
in one TOML file — run from the command line (``locodyn run SCENARIO``) or from Python::

    import locodyn as ld
    scenario = ld.Scenario.builtin("snake_ground")            # or ld.Scenario.from_toml("my.toml")
    result = scenario.with_overrides(["duration=3"]).run(progress=True)
    result.summary["mean_speed_m_s"], result.trajectory.q
    result.save("out/snake")                                   # trajectory.npz, summary.json, plots, GIF, viewer

The schema (every key, its type, range and default) is :mod:`locodyn.scenarios.schema`;
docs/scenarios.md documents it with examples. The built-in scenarios are the ``*.toml`` files of
this package (:func:`builtin_names`).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

from locodyn.scenarios.child import Child
from locodyn.scenarios.config import ScenarioError, builtin_names, builtin_path, is_scenario_path
from locodyn.scenarios import config as _config
from locodyn.scenarios.schema import ScenarioSpec


@dataclass
class Result:
    """A scenario's run: the recorded :class:`~locodyn.Trajectory` (one sample every
    ``outputs.interval``), the ``summary`` dict (what ``summary.json`` holds), the model and the
    scenario that made them."""

    scenario: "Scenario"
    model: object
    trajectory: object
    summary: dict
    files: list = field(default_factory=list)
    #: what :meth:`save` could not write and why (e.g. no ffmpeg: no MP4), one line each
    notes: list = field(default_factory=list)

    def plot(self, folder) -> list[str]:
        """Write the PNG plots (base path from above, base attitude, joint angles, torques, energy
        balance) into ``folder`` (created); return their paths."""
        from locodyn.scenarios.outputs import plot

        os.makedirs(folder, exist_ok=True)
        return plot(self.model, self.trajectory, folder)

    def animate(self, path, view=None, frames=None, fps=None, mp4=None) -> str:
        """Write an animated GIF of the bodies' collision geometry to ``path`` (defaults from the
        scenario's ``outputs``); with ``mp4`` (a path) also an MP4 of the same frames (needs
        ffmpeg on PATH: FileNotFoundError otherwise)."""
        from locodyn.scenarios.outputs import animate

        o = self.scenario.spec.outputs
        return animate(self.model, self.trajectory, path, view=view or o.view, frames=frames or o.frames,
                       fps=fps or o.fps, mp4=mp4)

    def view(self, path) -> str:
        """Write the 3D browser viewer of the run (one self-contained HTML file,
        :func:`locodyn.write_viewer`) to ``path``."""
        from locodyn.viewer import write_viewer

        return write_viewer(self.model, self.trajectory, path, title=self.scenario.spec.name)

    def save(self, folder, csv=None, plots=None, animation=None, viewer=None) -> list[str]:
        """Write the results into ``folder``: ``trajectory.npz``, ``summary.json``, ``scenario.toml``
        (the resolved scenario), and as ``outputs`` asks (or the arguments say) ``trajectory.csv``,
        the plots, ``animation.gif`` (and ``animation.mp4`` where ffmpeg is on PATH; else a note in
        :attr:`notes` and in summary.json's ``notes``) and ``viewer.html``. The folder appears complete or not at all: the files are
        written into a temporary sibling, renamed into place at the end; an existing ``folder``
        must be empty or an earlier run's results (it is then replaced). Returns the file names."""
        from locodyn.scenarios.outputs import atomic_folder, write_json

        o = self.scenario.spec.outputs
        csv = o.csv if csv is None else csv
        plots = o.plots if plots is None else plots
        animation = o.animation if animation is None else animation
        viewer = o.viewer if viewer is None else viewer
        self.notes = []
        with atomic_folder(folder) as tmp:
            self.trajectory.save(os.path.join(tmp, "trajectory.npz"))
            with open(os.path.join(tmp, "scenario.toml"), "w", encoding="utf-8") as fh:
                fh.write(self.scenario.to_toml())
            if csv:
                self.trajectory.to_csv(os.path.join(tmp, "trajectory.csv"))
            drawing = None
            if plots:
                # the plots are drawn in a forked child while this process animates the run
                # (matplotlib imported first, so that both have it; :mod:`.child`)
                from locodyn.scenarios.outputs import _pyplot

                _pyplot()
                drawing = Child(self.plot, tmp)
            if animation:
                from locodyn.scenarios.video import NO_FFMPEG_NOTE, ffmpeg_path

                mp4 = os.path.join(tmp, "animation.mp4") if ffmpeg_path() else None
                if mp4 is None:
                    self.notes.append(NO_FFMPEG_NOTE)
                self.animate(os.path.join(tmp, "animation.gif"), mp4=mp4)
            if viewer:
                self.view(os.path.join(tmp, "viewer.html"))
            if drawing is not None:
                drawing.join()
            if self.notes:
                self.summary["notes"] = list(self.notes)
            write_json(os.path.join(tmp, "summary.json"), self.summary)  # last: the folder's marker
            names = sorted(os.listdir(tmp))
        self.files = [os.path.join(folder, n) for n in names]
        return names


class Scenario:
    """A validated scenario (``spec``: a :class:`~locodyn.scenarios.schema.ScenarioSpec`)."""

    def __init__(self, spec: ScenarioSpec, source: str | None = None):
        self.spec, self.source = spec, source

    @classmethod
    def from_toml(cls, path, overrides=()) -> "Scenario":
        """The scenario of the TOML file at ``path``; ``overrides``: ``"key=value"`` strings (dotted
        keys, TOML values) applied before validation. Raises ScenarioError naming the file and key."""
        path = os.fspath(path)
        return cls(_config.load(path, overrides), path)

    @classmethod
    def builtin(cls, name, overrides=()) -> "Scenario":
        """A built-in scenario by name (:func:`builtin_names`)."""
        return cls.from_toml(builtin_path(name), overrides)

    @classmethod
    def from_dict(cls, data: dict, source=None) -> "Scenario":
        return cls(_config.validate(data, source), source)

    @classmethod
    def resolve(cls, spec: str, overrides=()) -> "Scenario":
        """A TOML file path or a built-in scenario name."""
        return cls.from_toml(spec, overrides) if is_scenario_path(spec) else cls.builtin(spec, overrides)

    def with_overrides(self, overrides) -> "Scenario":
        """A new scenario with the ``"key=value"`` overrides applied."""
        data = _config.apply_sets(self.spec.model_dump(mode="json", exclude_none=True), overrides)
        return Scenario(_config.validate(data, self.source), self.source)

    def to_toml(self) -> str:
        """The resolved scenario (every default written out) as TOML; :meth:`from_toml` reads it back
        to an equal scenario."""
        return _config.to_toml(self.spec)

    def __eq__(self, other):
        return isinstance(other, Scenario) and self.spec == other.spec

    def __repr__(self):
        return f"Scenario({self.spec.name!r}, model={self.spec.model.name or self.spec.model.urdf!r})"

    def run(self, progress=False, segment_steps=None) -> Result:
        """Simulate the scenario; return a :class:`Result`.

        Args:
            progress: False (silent), True (a tqdm bar on a terminal, plain lines on stderr
                otherwise), or an object with ``update(t, steps)`` called after each segment.
            segment_steps: steps per simulate call (default: about 100 segments; a number ≥ the
                run's steps: one call). Fixed-step results do not depend on it beyond round-off.

        Raises:
            ScenarioError: the scenario does not fit its model (unknown joint, wrong sizes, …).
            RuntimeError: the integration failed (the message says when and what to try).
        """
        from locodyn.scenarios.runner import Progress, simulate_scenario, summarize

        bar = None
        if progress is True:
            bar = progress = Progress(self.spec.duration, label=self.spec.name)
        elif progress is False:
            progress = None
        t0 = time.perf_counter()
        try:
            model, tr, period = simulate_scenario(self.spec, progress=progress, segment_steps=segment_steps)
        except ScenarioError as err:
            if self.source is None:
                raise
            raise ScenarioError(f"{self.source}: {err}") from None
        finally:
            if bar is not None:
                bar.close()
        wall = time.perf_counter() - t0
        return Result(self, model, tr, summarize(self.spec, model, tr, period, wall))


__all__ = ["Result", "Scenario", "ScenarioError", "ScenarioSpec", "builtin_names"]
