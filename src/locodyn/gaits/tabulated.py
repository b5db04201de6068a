"""Tabulated gaits: joint angles sampled in time (arrays or a CSV file), interpolated by a C²
cubic spline evaluated in the gait kernel.

CSV layout (as exported from the video tracking of an animal)::

    t,head,neck,tail        <- row 1: the time column, named t or time, then one column per joint
    0.00,0.01,-0.20,0.35    <- one row per sample, time in s, angles in rad (or degrees=True)
    0.04,0.05,-0.17,0.31
    ...

Comma-separated; cells are stripped of spaces; blank lines and lines starting with ``#`` are
skipped, but rows are numbered as lines of the file (the header is row 1 when nothing precedes
it). Any error raises :class:`~locodyn.gaits.program.GaitError` naming the file, the row and the
column.

Spline: :class:`scipy.interpolate.CubicSpline` per joint builds the coefficients, with the
boundary condition ``bc``: ``"not-a-knot"`` (default: the third derivative is continuous at the
second and penultimate knots, so a cubic is reproduced exactly), ``"natural"`` (r̈ = 0 at both
ends), ``"clamped"`` (ṙ = 0 at both ends) or ``"periodic"`` (the last sample must repeat the
first; r, ṙ, r̈ match across the period, and time wraps: the gait repeats forever). Outside the
sampled interval [t_0, t_N] a non-periodic gait *clamps*: it holds the end value with ṙ = r̈ = 0
(r stays continuous; ṙ jumps there unless the data starts and ends at rest — ramp or choose
``bc="clamped"`` to avoid that).
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from locodyn.gaits.program import SPLINE, Gait, GaitError, make_program

BOUNDARY_CONDITIONS = ("not-a-knot", "natural", "clamped", "periodic")
#: fewest samples accepted (a cubic needs four)
MIN_SAMPLES = 4
TIME_COLUMNS = ("t", "time")
#: y_N must equal y_0 to this tolerance for bc="periodic" (scipy's own test)
PERIODIC_TOL = 1e-15


def _check_bc(bc, prefix):
    if bc not in BOUNDARY_CONDITIONS:
        raise GaitError(f"{prefix}bc must be one of {BOUNDARY_CONDITIONS}, found {bc!r}")


def _validate(t, y, columns, locate, prefix, bc):
    """Check samples t (m,), y (m, n): finite, strictly increasing time, ≥ 4 samples, periodic
    ends. ``columns`` = (time label, joint labels…); ``locate(k)`` names sample k ("row 7")."""
    values = np.column_stack([t, y])
    bad = np.argwhere(~np.isfinite(values))
    if bad.size:
        k, c = bad[0]
        raise GaitError(f"{prefix}{locate(k)}, column '{columns[c]}': {values[k, c]} is not finite "
                        "(NaN or inf)")
    back = np.flatnonzero(np.diff(t) <= 0.0)
    if back.size:
        k = back[0] + 1
        raise GaitError(f"{prefix}{locate(k)}, column '{columns[0]}': time {t[k]} is not after {t[k - 1]} "
                        f"({locate(k - 1)}); time must be strictly increasing")
    m = t.shape[0]
    if m < MIN_SAMPLES:
        last = f", the last is {locate(m - 1)}" if m else ""
        raise GaitError(f"{prefix}{m} samples in column '{columns[0]}'{last}; a cubic spline needs at "
                        f"least {MIN_SAMPLES}")
    if bc == "periodic":
        for j in range(y.shape[1]):
            if not np.isclose(y[-1, j], y[0, j], rtol=PERIODIC_TOL, atol=PERIODIC_TOL):
                raise GaitError(f"{prefix}{locate(m - 1)}, column '{columns[j + 1]}': {y[-1, j]} differs from "
                                f"the first sample {y[0, j]} ({locate(0)}); bc='periodic' needs the last "
                                "sample to repeat the first")


def _spline_gait(t, y, names, bc) -> Gait:
    """The SPLINE program: knots t (m,), then CubicSpline coefficients c (4, m − 1, n)."""
    # r_i(t) = Σ_k c[k, j, i] (t − t_j)^(3−k) on [t_j, t_{j+1}], C² at the knots
    from scipy.interpolate import CubicSpline  # imported here: scipy is slow to import

    spline = CubicSpline(t, y, axis=0, bc_type=bc)
    c = np.ascontiguousarray(spline.c, dtype=np.float64)
    m, n = y.shape
    params = np.concatenate([t, c.reshape(-1)])
    return make_program(n, [[SPLINE, 0, m, int(bc == "periodic")]], params, names)


def tabulated(t, r_samples, joint_names=None, bc="not-a-knot") -> Gait:
    """A gait interpolating joint values sampled in time, by a C² cubic spline.

    Args:
        t: (m,) sample times, s, strictly increasing, m ≥ 4.
        r_samples: (m, n) joint values (rad or m), row k at time t[k]; (m,) for one joint.
        joint_names: optional n names.
        bc: spline boundary condition, see the module docstring.

    Outside [t[0], t[-1]] the gait holds the end values (ṙ = r̈ = 0), or wraps when periodic.
    """
    prefix = "tabulated gait: "
    _check_bc(bc, prefix)
    t = np.asarray(t, dtype=np.float64)
    y = np.asarray(r_samples, dtype=np.float64)
    if y.ndim == 1:
        y = y[:, None]
    if t.ndim != 1 or y.ndim != 2 or y.shape[0] != t.shape[0] or y.shape[1] == 0:
        raise GaitError(f"{prefix}t has shape {t.shape} and r_samples {np.shape(r_samples)}, expected (m,) "
                        "and (m, n)")
    names = None if joint_names is None else tuple(str(name) for name in joint_names)
    if names is not None and len(set(names)) != len(names):
        raise GaitError(f"{prefix}joint_names has duplicates: {names}")
    if names is not None and len(names) != y.shape[1]:
        raise GaitError(f"{prefix}{len(names)} joint names for {y.shape[1]} columns of r_samples")
    labels = ("t",) + (names or tuple(f"r[:, {j}]" for j in range(y.shape[1])))
    _validate(t, y, labels, lambda k: f"sample {k}", prefix, bc)
    return _spline_gait(t, y, names, bc)


def _read_rows(path):
    """[(row number in the file, stripped cells)] of the non-blank, non-comment lines."""
    try:
        with open(path, newline="", encoding="utf-8-sig") as f:
            reader = csv.reader(f)
            rows = []
            for cells in reader:
                cells = [cell.strip() for cell in cells]
                if not any(cells) or cells[0].startswith("#"):
                    continue
                rows.append((reader.line_num, cells))
            return rows
    except FileNotFoundError:
        raise GaitError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise GaitError(f"{path}: is a directory, expected a CSV file") from None
    except (OSError, UnicodeDecodeError, csv.Error) as err:
        raise GaitError(f"{path}: cannot read the file as CSV ({err})") from None


def _header(path, row, cells, joint_names):
    """Check the header; return the time label, the selected joint names and their cell indices."""
    where = f"{path}: row {row}"
    if cells[0].lower() not in TIME_COLUMNS:
        raise GaitError(f"{where}, column '{cells[0]}': the first column must be the time, named 't' or 'time'")
    for c, name in enumerate(cells):
        if not name:
            raise GaitError(f"{where}, column {c + 1}: empty column name")
        if name in cells[:c]:
            raise GaitError(f"{where}, column '{name}': duplicate column name")
    if len(cells) == 1:
        raise GaitError(f"{where}, column '{cells[0]}': no joint column after the time")
    if joint_names is None:
        names = tuple(cells[1:])
    else:
        names = tuple(str(name) for name in joint_names)
        if len(set(names)) != len(names):
            raise GaitError(f"{path}: joint_names has duplicates: {names}")
        for name in names:
            if name not in cells[1:]:
                raise GaitError(f"{where}, column '{name}': missing joint column (the header has "
                                f"{', '.join(cells)})")
    return cells[0], names, [0] + [cells.index(name) for name in names]


def from_csv(path, joint_names=None, bc="not-a-knot", degrees=False) -> Gait:
    """A tabulated gait read from a CSV file: a time column (``t`` or ``time``, s) then one column
    per joint name (rad, or degrees with ``degrees=True``), interpolated by a C² cubic spline.

    Args:
        path: the CSV file (layout in the module docstring).
        joint_names: the joints to drive, in this order (e.g. ``model.joint_names``); each must
            be a column of the file, other columns are ignored. Default: every column after
            the time, in file order.
        bc: spline boundary condition: "not-a-knot", "natural", "clamped" or "periodic".
        degrees: the angles in the file are in degrees (converted to rad).

    Raises:
        GaitError: naming the file, the row and the column: empty file, no time column,
            missing joint column, wrong number of cells, non-numeric cell, NaN or inf,
            non-increasing time, fewer than 4 samples, unequal ends with bc="periodic".
    """
    path = Path(path)
    _check_bc(bc, f"{path}: ")
    rows = _read_rows(path)
    if not rows:
        raise GaitError(f"{path}: empty file, expected a header row 't,<joint>,...' then one row per sample")
    (header_row, header), data = rows[0], rows[1:]
    time_label, names, used = _header(path, header_row, header, joint_names)
    values = np.empty((len(data), len(used)))
    for k, (row, cells) in enumerate(data):
        if len(cells) < len(header):
            raise GaitError(f"{path}: row {row}, column '{header[len(cells)]}': missing cell ({len(cells)} "
                            f"cells, expected {len(header)}: {', '.join(header)})")
        if len(cells) > len(header):
            raise GaitError(f"{path}: row {row}, column {len(header) + 1}: extra cell '{cells[len(header)]}' "
                            f"beyond the header ({', '.join(header)})")
        for j, c in enumerate(used):
            try:
                values[k, j] = float(cells[c])
            except ValueError:
                text = f"'{cells[c]}' is not a number" if cells[c] else "empty cell, expected a number"
                raise GaitError(f"{path}: row {row}, column '{header[c]}': {text}") from None
    t, y = values[:, 0].copy(), values[:, 1:].copy()
    if degrees:
        y = np.deg2rad(y)
    _validate(t, y, (time_label,) + names, lambda k: f"row {data[k][0]}", f"{path}: ", bc)
    return _spline_gait(t, y, names, bc)
