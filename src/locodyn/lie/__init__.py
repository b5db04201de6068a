"""Lie groups of rigid motions: SO(3), SE(3), SE(2) (Numba kernels callable from Python).

Twists and wrenches are ordered (linear, angular); quaternions are (w, x, y, z).
"""

from locodyn.lie import se2, se3, so3

__all__ = ["so3", "se3", "se2"]
