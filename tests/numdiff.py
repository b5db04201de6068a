"""Central finite differences for the tests' derivative checks."""

import numpy as np


def central_difference(fun, x, h):
    """(len(fun(x)), len(x)) central differences (f(x + h e_k) − f(x − h e_k)) / 2h of a vector
    function of a vector: truncation O(h²), rounding O(ε/h)."""
    cols = []
    for k in range(x.size):
        e = np.zeros(x.size)
        e[k] = h
        cols.append((np.ravel(fun(x + e)) - np.ravel(fun(x - e))) / (2.0 * h))
    return np.stack(cols, axis=1)
