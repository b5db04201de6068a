"""An export folder written atomically: into a temporary folder beside it, moved into place only
when every file is written, replacing an earlier locodyn export but nothing else.

Used by both exporters (``locodyn export --format casadi|c``: :mod:`locodyn.symbolic.exporter`;
``--format urdf|mjcf``: :mod:`locodyn.model.export_files`). Each writes a README.md whose first
line carries one of :data:`EXPORT_MARKS`; a folder is replaced only when it is empty or its
README says it is such an export, whichever the format.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import tempfile

#: the mark each exporter writes on its README's first line
EQUATIONS_MARK = "equations exported by locodyn"
MODEL_MARK = "model exported by locodyn"
EXPORT_MARKS = (EQUATIONS_MARK, MODEL_MARK)


def check_replaceable(folder: str) -> None:
    """Refuse (FileExistsError) to replace a folder that is neither empty nor a locodyn export."""
    if not os.listdir(folder):
        return
    try:
        with open(os.path.join(folder, "README.md"), encoding="utf-8") as fh:
            first = fh.readline()
    except (OSError, UnicodeDecodeError):
        first = ""
    if not any(mark in first for mark in EXPORT_MARKS):
        raise FileExistsError(f"{folder}: the folder exists and is neither empty nor an earlier locodyn export; "
                              f"choose another --out or remove it")


def checked_folder(folder) -> str:
    """``folder`` as an absolute path, after refusing a file there (NotADirectoryError)."""
    folder = os.path.abspath(os.fspath(folder))
    if os.path.exists(folder) and not os.path.isdir(folder):
        raise NotADirectoryError(f"{folder}: expected a folder, found a file")
    return folder


@contextlib.contextmanager
def atomic_folder(folder: str):
    """Yield a temporary folder (the usual permissions) beside ``folder`` to write into; on
    leaving the block it replaces ``folder`` (an earlier export, :func:`check_replaceable`).
    On any error nothing is left behind: the temporary folder and the parents made for it are
    removed and a replaced folder is put back; an OSError names ``folder``, not the temporary."""
    parent = os.path.dirname(folder)
    created, probe = [], parent
    while not os.path.exists(probe):
        created.append(probe)
        probe = os.path.dirname(probe)
    tmp = old = None
    try:
        os.makedirs(parent, exist_ok=True)
        tmp = tempfile.mkdtemp(dir=parent, prefix=f".{os.path.basename(folder)}-", suffix=".tmp")
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # mkdtemp makes the folder private; give it the usual mode
        yield tmp
        if os.path.isdir(folder):
            check_replaceable(folder)
            old = tempfile.mkdtemp(dir=parent, prefix=f".{os.path.basename(folder)}-", suffix=".old")
            os.rmdir(old)
            os.rename(folder, old)
        os.rename(tmp, folder)
        tmp = None
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
            old = None
    except BaseException as err:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None and not os.path.exists(folder):
            os.rename(old, folder)  # put the previous folder back
        for f in created:  # deepest first
            try:
                os.rmdir(f)
            except OSError:
                break
        if isinstance(err, OSError) and not isinstance(err, FileExistsError) and err.filename != folder:
            raise OSError(err.errno, f"cannot write the export ({err.strerror})", folder) from err
        raise
