"""``locodyn export`` and :func:`locodyn.symbolic.export`: the saved CasADi Functions and the
compiled C code against the numeric core, the state-space Jacobians against finite differences,
the command line's files, errors and atomicity.

Oracles: the Numba kernels (ld.crba, ld.nonlinear_effects, ld.generalized_gravity, ld.rnea,
ld.aba, ld.frame_jacobian, ld.frame_pose), an independent implementation; the base's tangent
map q̇ = T(q) v written here in NumPy (quaternion kinematics), itself checked against central
differences through model.integrate; central differences of that NumPy f(x, τ) for ∂f/∂x and
∂f/∂τ. Models: small random URDF trees with a free, a planar and a fixed base.
"""

import os
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest
from random_urdf import random_urdf

import locodyn
from locodyn.cli import main
import locodyn.symbolic.exporter as export_module
from locodyn.symbolic.exporter import export, library_name
from numdiff import central_difference

#: exported Functions (loaded back or compiled) vs the numeric core: float64 evaluations of the
#: same equations, relative to the magnitude
EQ_TOL = 1e-10
#: ∂f/∂x, ∂f/∂τ vs central differences, relative to the magnitude. Along x the step FD_STEP
#: balances truncation O(h²) and rounding O(ε/h) (≈ 1e-10 each at h = 1e-5, times the third
#: derivatives and the magnitude of f, up to ~1e2 on these models); f is affine in τ, for which
#: central differences are exact up to rounding at any step, so τ takes the larger FD_STEP_TAU.
FD_STEP = 1e-5
FD_STEP_TAU = 1e-2
FD_TOL = 1e-7
#: q̇ = T(q) v vs central differences of model.integrate(q, v, ±h) (truncation O(h²))
INTEGRATE_STEP = 1e-5
INTEGRATE_TOL = 1e-8
N_STATES = 3
REFERENCES = ("body", "world", "world_aligned")
DYNAMICS = ("M", "g", "b", "nle", "rnea", "aba", "dynamics", "dynamics_jacobians")

# (base, number of URDF links, branched, seed); small, so that the C code compiles quickly
SPECS = [("free", 4, True, 11), ("planar", 4, False, 12), ("fixed", 4, True, 13)]
IDS = [s[0] for s in SPECS]

TINY_URDF = """<robot name="tiny">
 <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.2" izz="0.25" ixy="0" ixz="0" iyz="0"/>
 </inertial></link>
 <link name="arm"><inertial><origin xyz="0 0 -0.2"/><mass value="1"/>
  <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
 <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 -0.1"/>
  <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>"""


@pytest.fixture(scope="module", params=SPECS, ids=IDS)
def exported(request, tmp_path_factory):
    """(model, folder of the casadi export, folder of the compiled C export)."""
    base, n, branched, seed = request.param
    root = tmp_path_factory.mktemp(f"export_{base}")
    path = root / f"{base}.urdf"
    path.write_text(random_urdf(np.random.default_rng(seed), n, branched=branched))
    model = locodyn.load_urdf(str(path), base=base)
    export(model, root / "casadi", format="casadi")
    export(model, root / "c", format="c")
    subprocess.run(["sh", str(root / "c" / "build.sh")], check=True, capture_output=True,
                   env={**os.environ, "CFLAGS": "-O1"})
    return model, root / "casadi", root / "c"


def _np(x):
    return np.array(ca.DM(x).full())


def assert_close(found, expected, tol, what):
    """max |found − expected| ≤ tol · max(1, max |expected|)."""
    found, expected = np.asarray(found), np.asarray(expected)
    assert found.shape == expected.shape, f"{what}: shape {found.shape} != {expected.shape}"
    assert np.any(expected != 0.0), f"{what}: vacuous comparison, the expected value is zero"
    scale = max(1.0, np.abs(expected).max())
    err = np.abs(found - expected).max()
    assert err <= tol * scale, f"{what}: max error {err:.3e} > {tol:.0e} × {scale:.3g}"


def _states(model, seed=0):
    rng = np.random.default_rng(seed)
    return [(model.random_configuration(rng), rng.normal(size=model.nv), rng.normal(size=model.nv),
             5.0 * rng.normal(size=model.nv)) for _ in range(N_STATES)]


def _q_dot(model, q, v):
    """q̇ = T(q) v in NumPy: free base ṗ = R(quat/|quat|) V, quaṫ = ½ quat ⊗ (0, Ω);
    planar (ẋ, ẏ) = R(θ) (Vx, Vy), θ̇ = Ω; joints q̇ = v."""
    nqb, nvb = model.nq_base, model.nv_base
    qd = np.empty(model.nq)
    qd[nqb:] = v[nvb:]
    if model.base == "free":
        w, x, y, z = q[3:7] / np.linalg.norm(q[3:7])
        R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                      [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                      [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])
        qd[:3] = R @ v[:3]
        w, x, y, z = q[3:7]
        qd[3:7] = 0.5 * np.array([[-x, -y, -z], [w, -z, y], [z, w, -x], [-y, x, w]]) @ v[3:6]
    elif model.base == "planar":
        c, s = np.cos(q[2]), np.sin(q[2])
        qd[:3] = [c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]]
    return qd


def _f(model, x, tau):
    q, v = x[:model.nq], x[model.nq:]
    return np.concatenate([_q_dot(model, q, v), locodyn.aba(model, q, v, tau)])


def _loaded(folder, name):
    return ca.Function.load(str(folder / f"{name}.casadi"))


def _compiled(model, folder, name):
    return ca.external(name, str(folder / f"lib{library_name(model)}.so"))


def _check_values(model, fun, label):
    """Every exported Function given by ``fun(name)`` against the numeric core."""
    M, g, b, nle, rnea, aba, dyn, dyn_jac = (fun(n) for n in DYNAMICS)
    poses = fun("frame_poses")
    jacs = {r: fun(f"frame_jacobians_{r}") for r in REFERENCES}
    for q, v, a, tau in _states(model, seed=1):
        x = np.concatenate([q, v])
        assert_close(_np(M(q)), locodyn.crba(model, q), EQ_TOL, f"{label} M")
        assert_close(_np(g(q)).ravel(), locodyn.generalized_gravity(model, q), EQ_TOL, f"{label} g")
        assert_close(_np(nle(q, v)).ravel(), locodyn.nonlinear_effects(model, q, v), EQ_TOL, f"{label} nle")
        coriolis = locodyn.nonlinear_effects(model, q, v) - locodyn.generalized_gravity(model, q)
        assert_close(_np(b(q, v)).ravel(), coriolis, EQ_TOL, f"{label} b")
        assert_close(_np(rnea(q, v, a)).ravel(), locodyn.rnea(model, q, v, a), EQ_TOL, f"{label} rnea")
        acc = locodyn.aba(model, q, v, tau)
        assert_close(_np(aba(q, v, tau)).ravel(), acc, EQ_TOL, f"{label} aba")
        xdot = np.concatenate([_q_dot(model, q, v), acc])
        assert_close(_np(dyn(x, tau)).ravel(), xdot, EQ_TOL, f"{label} dynamics")
        assert_close(_np(dyn_jac(x, tau)[0]).ravel(), xdot, EQ_TOL, f"{label} dynamics_jacobians xdot")
        pose_out = poses(q)
        for r in REFERENCES:
            J_out = jacs[r](q)
            J_out = J_out if isinstance(J_out, (list, tuple)) else [J_out]
            assert len(J_out) == len(model.frame_names)
            for f, J in enumerate(J_out):
                if model.base == "fixed" and model.frame_bodies[f] == 0:
                    assert np.all(_np(J) == 0.0)  # a frame on the fixed root does not move
                    continue
                assert_close(_np(J), locodyn.frame_jacobian(model, q, f, r), EQ_TOL,
                             f"{label} J {model.frame_names[f]} {r}")
        pose_out = pose_out if isinstance(pose_out, (list, tuple)) else [pose_out]
        for f, H in enumerate(pose_out):
            assert_close(_np(H), locodyn.frame_pose(model, q, f), EQ_TOL, f"{label} pose {model.frame_names[f]}")


def test_saved_functions_equal_numeric(exported):
    model, folder, _ = exported
    _check_values(model, lambda name: _loaded(folder, name), "loaded")


def test_compiled_c_equals_numeric(exported):
    model, _, folder = exported
    _check_values(model, lambda name: _compiled(model, folder, name), "compiled C")


def test_q_dot_matches_integrate_differences(exported):
    """The test's own T(q) v against central differences of model.integrate along v."""
    model, _, _ = exported
    for q, v, _, _ in _states(model, seed=2):
        h = INTEGRATE_STEP
        fd = (model.integrate(q, v, h) - model.integrate(q, v, -h)) / (2.0 * h)
        assert_close(_q_dot(model, q, v), fd, INTEGRATE_TOL, "q̇ vs integrate")


def test_dynamics_jacobians_match_finite_differences(exported):
    model, folder, _ = exported
    jac = _loaded(folder, "dynamics_jacobians")
    for q, v, _, tau in _states(model, seed=3):
        x = np.concatenate([q, v])
        _, A, B = (_np(m) for m in jac(x, tau))
        assert A.shape == (model.nq + model.nv,) * 2 and B.shape == (model.nq + model.nv, model.nv)
        assert_close(A, central_difference(lambda y: _f(model, y, tau), x, FD_STEP), FD_TOL, "∂f/∂x")
        assert_close(B, central_difference(lambda t: _f(model, x, t), tau, FD_STEP_TAU), FD_TOL, "∂f/∂τ")


def test_files_names_and_readme(exported):
    model, casadi_dir, c_dir = exported
    functions = [*DYNAMICS, "frame_poses", *(f"frame_jacobians_{r}" for r in REFERENCES)]
    assert sorted(os.listdir(casadi_dir)) == sorted([f"{n}.casadi" for n in functions] + ["README.md"])
    lib = library_name(model)
    assert {f"{lib}.c", f"{lib}.h", "build.sh", "README.md"} <= set(os.listdir(c_dir))
    for folder in (casadi_dir, c_dir):
        text = (folder / "README.md").read_text()
        for name in functions:
            assert f"### {name}" in text
        for frame in model.frame_names:
            assert frame in text
        assert "w x y z" in text or model.base != "free"
    f = _loaded(casadi_dir, "dynamics_jacobians")
    assert (f.name_in(), f.name_out()) == (["x", "tau"], ["xdot", "A", "B"])
    assert _loaded(casadi_dir, "rnea").name_in() == ["q", "v", "a"]


def test_python_api_options_and_result(tmp_path):
    model = locodyn.load("arm7")
    result = export(model, tmp_path / "out", format="casadi", reference="world", frames=["tool"])
    assert result.functions == [*DYNAMICS, "frame_poses", "frame_jacobians_world"]
    assert sorted(os.path.basename(p) for p in result.files) == sorted(os.listdir(tmp_path / "out"))
    assert result.seconds > 0.0
    J = _loaded(tmp_path / "out", "frame_jacobians_world")
    assert J.name_out() == ["J_tool"]
    q = model.random_configuration(np.random.default_rng(0))
    assert_close(_np(J(q)), locodyn.frame_jacobian(model, q, "tool", "world"), EQ_TOL, "J tool")
    # a second export replaces the first one
    export(model, tmp_path / "out", format="c")
    assert "M.casadi" not in os.listdir(tmp_path / "out")
    with pytest.raises(ValueError, match="format"):
        export(model, tmp_path / "x", format="urdf")
    with pytest.raises(ValueError, match="reference"):
        export(model, tmp_path / "x", reference="spatial")
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_failed_write_leaves_nothing(tmp_path, monkeypatch):
    """An error (or interrupt) while writing leaves neither the folder nor a temporary one, and
    an earlier export in place untouched."""
    model = locodyn.load("arm7")

    def failing(folder, *args):
        (open(os.path.join(folder, "M.casadi"), "w")).close()
        raise KeyboardInterrupt

    monkeypatch.setattr(export_module, "_write", failing)
    with pytest.raises(KeyboardInterrupt):
        export(model, tmp_path / "a" / "b" / "out")
    assert os.listdir(tmp_path) == []
    monkeypatch.undo()
    export(model, tmp_path / "out", reference="body")
    before = sorted(os.listdir(tmp_path / "out"))
    monkeypatch.setattr(export_module, "_write", failing)
    with pytest.raises(KeyboardInterrupt):
        export(model, tmp_path / "out")
    assert os.listdir(tmp_path) == ["out"] and sorted(os.listdir(tmp_path / "out")) == before


# --- command line --------------------------------------------------------------------


def test_cli_writes_files_and_prints_time(tmp_path, capsys):
    urdf = tmp_path / "tiny.urdf"
    urdf.write_text(TINY_URDF)
    assert main(["export", str(urdf), "--format", "casadi", "--out", str(tmp_path / "cas"), "--base", "planar"]) == 0
    out = capsys.readouterr().out
    assert "export time:" in out and "s" in out.split("export time:")[1]
    assert (tmp_path / "cas" / "README.md").exists() and (tmp_path / "cas" / "aba.casadi").exists()
    model = locodyn.load_urdf(str(urdf), base="planar")
    q, v, _, tau = _states(model)[0]
    assert_close(_np(_loaded(tmp_path / "cas", "aba")(q, v, tau)).ravel(), locodyn.aba(model, q, v, tau), EQ_TOL,
                 "cli aba")
    assert main(["export", "arm7", "--format", "c", "--out", str(tmp_path / "c")]) == 0
    assert "export time:" in capsys.readouterr().out
    assert sorted(os.listdir(tmp_path / "c")) == ["README.md", "build.sh", "locodyn_arm7.c", "locodyn_arm7.h"]
    assert sorted(os.listdir(tmp_path)) == ["c", "cas", "tiny.urdf"]


def _bad_cases(tmp_path):
    (tmp_path / "file.txt").write_text("x")
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "notes.txt").write_text("mine")
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    return [
        (["arm7", "--format", "sdf", "--out", str(tmp_path / "o")], ["--format", "sdf"]),
        (["arm7", "--format", "casadi", "--out", str(tmp_path / "file.txt")], ["file.txt", "file"]),
        (["arm7", "--format", "casadi", "--out", str(tmp_path / "other")], ["other", "neither empty"]),
        (["arm7", "--format", "c", "--out", "/proc/locodyn-export-test/o"], ["/proc/locodyn-export-test/o"]),
        (["nosuchmodel", "--format", "casadi", "--out", str(tmp_path / "o")], ["nosuchmodel"]),
        ([str(tmp_path / "broken.urdf"), "--format", "casadi", "--out", str(tmp_path / "o")], ["broken.urdf"]),
        (["arm7", "--format", "casadi", "--out", str(tmp_path / "o"), "--base", "free"], ["--base"]),
    ]


def test_cli_bad_input_exit_2_and_nothing_written(tmp_path, capsys):
    for argv, fragments in _bad_cases(tmp_path):
        before = sorted(os.listdir(tmp_path))
        assert main(["export", *argv]) == 2, argv
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("locodyn: error: "), err
        for frag in fragments:
            assert frag in lines[0], (frag, lines[0])
        assert sorted(os.listdir(tmp_path)) == before, argv
    assert (tmp_path / "other" / "notes.txt").read_text() == "mine"


def test_cli_subprocess_exit_code(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "locodyn", "export", "arm7", "--format", "sdf", "--out",
                           str(tmp_path / "o")], capture_output=True, text=True)
    assert proc.returncode == 2 and proc.stderr.startswith("locodyn: error: ") and "Traceback" not in proc.stderr
    assert os.listdir(tmp_path) == []


def test_cli_param_overrides_a_builtin_parameter(tmp_path, capsys):
    assert main(["export", "snake3d", "--param", "n_links=3", "--format", "casadi", "--out", str(tmp_path / "s"),
                 "--reference", "body"]) == 0
    assert "bodies 3" in capsys.readouterr().out
    model = locodyn.load("snake3d", n_links=3)
    q, v, _, tau = _states(model)[0]
    assert_close(_np(_loaded(tmp_path / "s", "aba")(q, v, tau)).ravel(), locodyn.aba(model, q, v, tau), EQ_TOL,
                 "aba n_links=3")
    for argv, fragment in [(["--param", "n_links=x"], "n_links"), (["--param", "nlinks"], "key=value"),
                           (["--param", "color=1"], "color")]:
        assert main(["export", "snake3d", *argv, "--format", "casadi", "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("locodyn: error: ") and fragment in err[0]
    assert sorted(os.listdir(tmp_path)) == ["s"]
