"""The batched RNEA, CRBA and ABA split a batch into runs of consecutive states (chunks), each with its own
scratch; the CRBA writes every entry of M once, with no clearing pass. Checked against
Pinocchio on outputs filled with NaN beforehand, for chunk counts below, equal to and above the
batch size, so that a state skipped, computed twice into the wrong slot or an entry left
unwritten shows."""

import importlib

import numpy as np
import pytest

import locodyn as ld
from pinocchio_bridge import PinocchioTwin

#: relative agreement with Pinocchio (float64 recursions)
RTOL = 1e-9
#: a batch size that no chunk count below divides
BATCH = 13

crba_module = importlib.import_module("locodyn.algorithms.crba")
aba_module = importlib.import_module("locodyn.algorithms.aba")
rnea_module = importlib.import_module("locodyn.algorithms.rnea")


def _agree(ours, theirs, what):
    scale = max(1.0, np.abs(theirs).max())
    err = np.abs(ours - theirs).max()
    assert err <= RTOL * scale, f"{what}: max |ours − Pinocchio| = {err:.3e} (scale {scale:.3e})"


@pytest.mark.parametrize("shape", ["chain", "branched"])
@pytest.mark.parametrize("base", ["free", "fixed"])
def test_crba_kernel_writes_every_entry(random_model, rng, base, shape):
    case = random_model(base, shape, 12, 5)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    q = model.random_configuration(rng)
    M = np.full((model.nv, model.nv), np.nan)
    assert crba_module.crba_kernel(*model.kernel_tree, q, M, model.kernel_added)
    _agree(M, twin.crba(q), f"crba {base} {shape}")


@pytest.mark.parametrize("chunks", [1, 3, BATCH, 64])
def test_crba_batch_chunks_cover_the_batch(random_model, rng, chunks):
    case = random_model("free", "branched", 12, 5)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    Q = np.stack([model.random_configuration(rng) for _ in range(BATCH)])
    M = np.full((BATCH, model.nv, model.nv), np.nan)
    crba_module.crba_batch_kernel(*model.kernel_tree, Q, M, model.kernel_added, chunks)
    for k in range(BATCH):
        _agree(M[k], twin.crba(Q[k]), f"crba item {k} of {BATCH} in {chunks} chunks")


#: batched kernels of a state (q, v, x) → y, named as the Pinocchio twin's method for one state
STATE_KERNELS = {"aba": aba_module.aba_batch_kernel, "rnea": rnea_module.rnea_batch_kernel}
#: those whose every chunk equals the single-state call bit for bit (the README's promise for the
#: ABA, compiled without FMA contraction)
BIT_EXACT = {"aba"}


@pytest.mark.parametrize("with_fext", [False, True])
@pytest.mark.parametrize("chunks", [1, 3, BATCH, 64])
@pytest.mark.parametrize("algorithm", sorted(STATE_KERNELS))
def test_state_batch_chunks_cover_the_batch(random_model, rng, algorithm, chunks, with_fext):
    """aba (x = τ, y = v̇) and rnea (x = v̇, y = τ); the ABA's items also equal ld.aba of each
    state bit for bit, whatever the chunk count."""
    case = random_model("free", "branched", 12, 5)
    model = case.model
    twin = PinocchioTwin(case.text, model)
    Q = np.stack([model.random_configuration(rng) for _ in range(BATCH)])
    V, X = rng.normal(size=(2, BATCH, model.nv))
    F = rng.normal(size=(BATCH, model.nbodies, 6)) if with_fext else np.zeros((0, 0, 6))
    Y = np.full((BATCH, model.nv), np.nan)
    STATE_KERNELS[algorithm](*model.kernel_data, Q, V, X, F, Y, model.kernel_added, chunks)
    for k in range(BATCH):
        theirs = getattr(twin, algorithm)(Q[k], V[k], X[k], F[k] if with_fext else None)
        _agree(Y[k], theirs, f"{algorithm} item {k} of {BATCH} in {chunks} chunks (fext: {with_fext})")
        if algorithm in BIT_EXACT:
            one = getattr(ld, algorithm)(model, Q[k], V[k], X[k], F[k] if with_fext else None)
            assert np.array_equal(Y[k], one), f"{algorithm} item {k} in {chunks} chunks differs from the single call"
