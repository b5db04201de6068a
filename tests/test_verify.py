"""``locodyn verify MODEL``: every check passes on the built-ins and a random tree (with Pinocchio
and MuJoCo as the oracles they install), and a wrong mass matrix is caught (exit code 1).
``locodyn bench``: its inputs."""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld
import locodyn.verify as lv
from locodyn.cli import benchmarks_folder, main


@pytest.mark.parametrize("name", ["snake3d", "arm7", "cat", "purcell"])
def test_verify_passes_on_builtins(name):
    rows = lv.verify(ld.load(name), states=2, rollout=name in ("snake3d", "purcell"))
    bad = [(r.name, r.measured, r.tolerance) for r in rows if not r.ok]
    assert not bad, bad
    measured = {r.name for r in rows if r.measured is not None}
    assert {"Pinocchio: M(q), b(q, v) + g(q)", "MuJoCo: M(q), b(q, v) + g(q)"} <= measured
    if name == "snake3d":
        assert {"linear momentum h − h0 − m g t", "angular momentum about the CoM"} <= measured


def test_verify_passes_on_a_random_tree(random_model):
    rows = lv.verify(random_model("fixed", "branched", 7, seed=4).model, states=2, rollout=False)
    assert all(r.ok for r in rows), lv.table(rows)


def test_cli_verify_prints_the_table(capsys):
    assert main(["verify", "cat", "--states", "2", "--no-rollout"]) == 0
    out = capsys.readouterr().out
    assert "aba(q, v, rnea(q, v, a)) = a" in out and "MuJoCo" in out and "FAIL" not in out


def test_cli_verify_fails_on_a_wrong_mass_matrix(capsys, monkeypatch):
    crba = ld.crba

    def skewed(model, q, *args, **kwargs):
        M = crba(model, q, *args, **kwargs).copy()
        M[0, -1] += 1e-6  # no longer symmetric, and no longer the oracles' M
        return M

    monkeypatch.setattr(lv.ld, "crba", skewed)
    assert main(["verify", "arm7", "--states", "1", "--no-rollout"]) == 1
    captured = capsys.readouterr()
    assert "FAIL" in captured.out
    assert "M(q) symmetric" in captured.err and "MuJoCo" in captured.err and "Pinocchio" in captured.err


def test_check_rows_compare_the_right_way():
    assert lv.Check("x", 1e-3, 1e-2).ok and not lv.Check("x", 1e-1, 1e-2).ok
    assert lv.Check("x", 1e-3, 1e-4, at_least=True).ok and not lv.Check("x", 0.0, 1e-4, at_least=True).ok
    assert not lv.Check("x", float("nan"), 1.0).ok and lv.Check("x", None, None, "skipped").ok


def test_cli_bench_inputs(capsys):
    assert benchmarks_folder() is not None  # the tests run from a source checkout
    assert main(["bench", "nosuch"]) == 2
    assert "unknown benchmark 'nosuch'" in capsys.readouterr().err


@pytest.mark.parametrize("base", ["free", "fixed", "planar"])
def test_verify_checks_a_ball_jointed_tree_against_pinocchio(base):
    """A model with spherical joints (which URDF cannot hold) is checked against Pinocchio built
    joint by joint (it failed inside the URDF writer before): every row passes, Pinocchio's is
    measured, and its note says how the twin was built."""
    from test_spherical import _tree  # two ball joints, a revolute and a prismatic, branched

    rows = lv.verify(_tree(base), states=3, rollout=False)
    assert all(r.ok for r in rows), lv.table(rows)
    (pin_row,) = [r for r in rows if r.name.startswith("Pinocchio")]
    assert pin_row.measured is not None and "built joint by joint" in pin_row.note


def test_verify_checks_a_tree_of_cosserat_segments():
    """A free tree with Cosserat segment joints (which URDF and MJCF cannot hold): the algebra
    rows, the rollout's energy and momentum are measured and pass; Pinocchio's and MuJoCo's rows
    are skipped, saying why."""
    pytest.importorskip("casadi")  # segment_models' oracle imports it
    from segment_models import free_tree

    rows = lv.verify(free_tree(), states=3)
    assert all(r.ok for r in rows), lv.table(rows)
    measured = {r.name for r in rows if r.measured is not None}
    assert {"aba(q, v, rnea(q, v, a)) = a", "crba columns = rnea(e_i) − rnea(0)", "energy conserved (ΔE / max T)",
            "linear momentum h − h0 − m g t", "angular momentum about the CoM"} <= measured
    skipped = {r.name: r.note for r in rows if r.measured is None}
    assert skipped["Pinocchio: M(q), b(q, v) + g(q)"] == "Cosserat segment joints: not in URDF"
    assert skipped["MuJoCo: M(q), b(q, v) + g(q)"] == "Cosserat segment joints: not in MJCF"
