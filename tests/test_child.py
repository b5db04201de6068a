"""locodyn.scenarios.child: a function run in a forked child while the caller goes on — its
files appear, its failure is raised in the caller with the child's traceback, and without a
fork it runs in the caller at join with the same result."""

from __future__ import annotations

import os
import sys

import pytest

from locodyn.scenarios import child as child_module
from locodyn.scenarios.child import Child


def _write(path, text):
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(f"{text} from {os.getpid()}")


def _fail(path):
    raise ValueError(f"cannot draw {path}")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the fork is Linux's")
def test_a_forked_child_writes_its_file_in_another_process(tmp_path):
    job = Child(_write, tmp_path / "a.txt", "drawn")
    assert job.forked
    job.join()
    text = (tmp_path / "a.txt").read_text()
    assert text.startswith("drawn from ") and text != f"drawn from {os.getpid()}"


def _interrupt():
    raise KeyboardInterrupt


class _Unpicklable(Exception):
    def __reduce__(self):
        raise TypeError("no pickling")


def _fail_unpicklably():
    raise _Unpicklable("lost")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="the fork is Linux's")
def test_the_childs_failure_is_raised_in_the_caller_with_its_traceback(tmp_path):
    with pytest.raises(ValueError, match="cannot draw") as info:
        Child(_fail, tmp_path / "plot.png").join()
    assert "raised by _fail in a child process" in info.value.__notes__[0]
    assert "Traceback" in info.value.__notes__[0]
    with pytest.raises(KeyboardInterrupt):  # a Ctrl-C while the child draws
        Child(_interrupt).join()
    with pytest.raises(RuntimeError, match=r"(?s)_fail_unpicklably failed in its child process:.*lost"):
        Child(_fail_unpicklably).join()


def test_without_a_fork_the_function_runs_at_join(tmp_path, monkeypatch):
    monkeypatch.setattr(child_module.sys, "platform", "darwin")
    job = Child(_write, tmp_path / "b.txt", "drawn")
    assert not job.forked and not (tmp_path / "b.txt").exists()
    job.join()
    assert (tmp_path / "b.txt").read_text() == f"drawn from {os.getpid()}"
    with pytest.raises(ValueError, match="cannot draw"):
        Child(_fail, "x.png").join()
