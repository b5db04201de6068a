"""Bad input to the public algorithm functions gets a clear error naming the argument.

Each case below escaped the argument checks once (a raw Numba TypingError from inside a kernel,
or a broadcasting error of NumPy): one state q with a batched v, tau or a; a batch of q with a
single v; the locomotion algorithm's ``passive_tau`` and ``fext`` of the wrong shape; frame
names and indices the model does not have. The message must start with the argument's name and
say what was expected and what was found.
"""

from __future__ import annotations

import numpy as np
import pytest

import locodyn as ld

BATCH = 3


@pytest.fixture(scope="module")
def snake():
    return ld.load("snake3d", n_links=4)


def _states(m):
    """q, v single; Q, V batched (BATCH states); nj joint rates."""
    q = m.neutral()
    return q, np.zeros(m.nv), np.stack([q] * BATCH), np.zeros((BATCH, m.nv)), m.nv - m.nv_base


#: (argument named in the error, call on (model, q, v, Q, V, nj)): one argument batched while q is
#: one state, or the reverse, or two batch sizes
MIXED = {
    "rnea-v": ("v", lambda m, q, v, Q, V, nj: ld.rnea(m, q, V, v)),
    "rnea-a": ("a", lambda m, q, v, Q, V, nj: ld.rnea(m, q, v, V)),
    "rnea-batch-q": ("v", lambda m, q, v, Q, V, nj: ld.rnea(m, Q, v, V)),
    "rnea-two-batches": ("v", lambda m, q, v, Q, V, nj: ld.rnea(m, Q, np.zeros((BATCH + 1, m.nv)), V)),
    "aba-v": ("v", lambda m, q, v, Q, V, nj: ld.aba(m, q, V, v)),
    "aba-tau": ("tau", lambda m, q, v, Q, V, nj: ld.aba(m, q, v, V)),
    "aba-batch-q": ("tau", lambda m, q, v, Q, V, nj: ld.aba(m, Q, V, v)),
    "nonlinear_effects": ("v", lambda m, q, v, Q, V, nj: ld.nonlinear_effects(m, q, V)),
    "kinetic_energy": ("v", lambda m, q, v, Q, V, nj: ld.kinetic_energy(m, q, V)),
    "kinetic_energy-batch-q": ("v", lambda m, q, v, Q, V, nj: ld.kinetic_energy(m, Q, v)),
    "centroidal_momentum": ("v", lambda m, q, v, Q, V, nj: ld.centroidal_momentum(m, q, V)),
    "centroidal_momentum_matrix": ("v", lambda m, q, v, Q, V, nj: ld.centroidal_momentum_matrix(m, Q, v)),
    "locomotion-v": ("v", lambda m, q, v, Q, V, nj: ld.locomotion_dynamics(m, q, V, np.zeros(nj))),
    "locomotion-joint_acc": ("joint_acc",
                             lambda m, q, v, Q, V, nj: ld.locomotion_dynamics(m, q, v, np.zeros((BATCH, nj)))),
}


@pytest.mark.parametrize("case", list(MIXED))
def test_single_and_batched_arguments_do_not_mix(snake, case):
    arg, call = MIXED[case]
    with pytest.raises(ValueError, match=rf"^{arg}: expected shape .* found \("):
        call(snake, *_states(snake))


def test_locomotion_passive_tau_and_fext_shapes(snake):
    m = snake
    q, v = m.neutral(), np.zeros(m.nv)
    nj = m.nv - m.nv_base
    passive = [m.joint_names[0]]
    with pytest.raises(ValueError, match=rf"^passive_tau: expected shape \({nj},\).*found \({m.nv},\)"):
        ld.locomotion_dynamics(m, q, v, np.zeros(nj), passive=passive, passive_tau=np.zeros(m.nv))
    with pytest.raises(ValueError, match=rf"^passive_tau: expected shape \({nj},\).*found \(2, {nj}\)"):
        ld.locomotion_dynamics(m, q, v, np.zeros(nj), passive=passive, passive_tau=np.zeros((2, nj)))
    with pytest.raises(ValueError, match=rf"^fext: expected .* shape \({m.nbodies}, 6\).*found \({m.nbodies}, 3\)"):
        ld.locomotion_dynamics(m, q, v, np.zeros(nj), fext=np.zeros((m.nbodies, 3)))
    with pytest.raises(ValueError, match=rf"^fext: .*found \(2, {m.nbodies}, 6\)"):
        ld.locomotion_dynamics(m, q, v, np.zeros(nj), fext=np.zeros((2, m.nbodies, 6)))
    Q = np.stack([q] * BATCH)
    with pytest.raises(ValueError, match=rf"^fext: .*shape \({BATCH}, {m.nbodies}, 6\).*found \({m.nbodies}, 6\)"):
        ld.locomotion_dynamics(m, Q, np.zeros((BATCH, m.nv)), np.zeros((BATCH, nj)), fext=np.zeros((m.nbodies, 6)))


@pytest.mark.parametrize("call", ["frame_pose", "frame_jacobian"])
def test_unknown_frames_are_named(snake, call):
    fn = getattr(ld, call)
    q = snake.neutral()
    with pytest.raises(ld.UnknownNameError) as info:
        fn(snake, q, "tail_tip")
    # printed as a sentence (a plain KeyError prints the repr of its message, quotes included)
    assert str(info.value).startswith("model 'snake3d' has no frame 'tail_tip'; frames: ['")
    assert isinstance(info.value, KeyError)
    with pytest.raises(IndexError, match=r"^frame: index 99 out of range \[0, \d+\) for model 'snake3d'"):
        fn(snake, q, 99)
    with pytest.raises(IndexError, match="^frame: index -1 out of range"):
        fn(snake, q, -1)
    with pytest.raises(ld.UnknownNameError, match="has no frame True"):
        fn(snake, q, True)  # a bool is not a frame index


def test_unknown_body_is_named(snake):
    with pytest.raises(ld.UnknownNameError) as info:
        snake.body_index("fin")
    assert str(info.value).startswith("model 'snake3d' has no body 'fin'; bodies: [")
