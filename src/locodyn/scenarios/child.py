"""One function run in a forked child process while the caller goes on: a run's plots drawn
while the caller animates it (:meth:`locodyn.scenarios.Result.save`).

A fork keeps the modules the caller has loaded (matplotlib among them), so the child starts
drawing at once. Linux only: elsewhere (no safe fork), or when the fork fails, the function runs
in the caller when it is joined, so the results are the same either way. The child writes only
its own files; it sends its exception, if any, back through a pipe, and :meth:`Child.join`
raises that same exception in the caller (a Ctrl-C in the child is a KeyboardInterrupt there
too), the child's traceback added as a note.
"""

from __future__ import annotations

import multiprocessing
import sys
import traceback


class Child:
    """``function(*args)`` started in a forked child process; :meth:`join` waits for it."""

    def __init__(self, function, *args):
        self._function, self._args = function, args
        self._process = self._pipe = None
        if not sys.platform.startswith("linux"):
            return
        try:
            context = multiprocessing.get_context("fork")
            self._pipe, child_end = context.Pipe(duplex=False)
            self._process = context.Process(target=_run, args=(child_end, function, args), daemon=True)
            self._process.start()
            child_end.close()  # the caller keeps the reading end only: EOF if the child dies
        except OSError:
            self._process = None

    @property
    def forked(self) -> bool:
        """Whether the function runs in a child process (False: it runs at :meth:`join`)."""
        return self._process is not None

    def join(self) -> None:
        """Wait for the function to finish; raise its exception if it failed (the child's
        traceback in a note), or RuntimeError if the child died without a word (or run the
        function here when nothing was forked)."""
        if self._process is None:
            self._function(*self._args)
            return
        try:
            failure = self._pipe.recv()
        except EOFError:
            failure = None
        self._process.join()
        self._pipe.close()
        name = getattr(self._function, "__qualname__", repr(self._function))
        if failure is None:
            if self._process.exitcode != 0:
                raise RuntimeError(f"{name}: its child process ended with exit code {self._process.exitcode}")
            return
        error, text = failure
        if error is None:  # an exception that could not be pickled
            raise RuntimeError(f"{name} failed in its child process:\n{text}")
        error.add_note(f"(raised by {name} in a child process:)\n{text}")
        raise error


def _run(pipe, function, args) -> None:
    """The child's part: the function, then None or (its exception, its traceback) through the
    pipe (None for an exception that cannot be pickled)."""
    try:
        function(*args)
        pipe.send(None)
    except BaseException as error:  # noqa: BLE001 — every failure goes back to the caller
        text = traceback.format_exc()
        try:
            pipe.send((error, text))
        except Exception:  # noqa: BLE001 — unpicklable: its text only
            pipe.send((None, text))
    finally:
        pipe.close()
