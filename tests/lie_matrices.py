"""Matrix forms of se(3) and se(2) twists, written out for the tests' own integrations (SciPy's
expm and solve_ivp), independent of locodyn.lie."""

import numpy as np


def hat(xi):
    """se(3) twist (6,) or se(2) twist (3,), (linear, angular) → (4, 4) or (3, 3) matrix."""
    if xi.shape[0] == 6:
        v, w = xi[:3], xi[3:]
        return np.array([[0.0, -w[2], w[1], v[0]], [w[2], 0.0, -w[0], v[1]],
                         [-w[1], w[0], 0.0, v[2]], [0.0, 0.0, 0.0, 0.0]])
    return np.array([[0.0, -xi[2], xi[0]], [xi[2], 0.0, xi[1]], [0.0, 0.0, 0.0]])
