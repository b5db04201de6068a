"""The model's per-element arrays: their names, and how the Numba kernels read them.

A Model keeps its per-body data in two packed tables, one row per body in topological order
(``parents[i] < i``): ``ints`` (nb, N_INTS) int64 and ``reals`` (nb, N_REALS) float64. The
kernels receive only these two (and gravity): every array argument of a compiled call is
unboxed on entry, about 30 ns each, and a kernel that took the sixteen arrays below one by one —
or as a named tuple (5 µs per call), a Numba StructRef (+0.85 µs) or a record array (+0.1 µs),
all measured on a 30-body chain — would be slower per call than many of the algorithms it runs.

Inside a kernel the tables are never indexed by column: the accessors below, inlined at Numba's
IR level, name each element — ``body_parent(ints, i)``, ``joint_axis(reals, i, k)``,
``rigid_inertia(reals, i, k)`` —, in the manner of mjModel's ``body_parentid[i]`` and
``jnt_axis[3*j + k]``, and compile to the very loads of the packed rows (measured: every
algorithm's results unchanged bit for bit, the RNEA, CRBA and kinematics within timing noise). Views of the columns taken inside a kernel
(``ints[:, 0]``, or the tables stored field by field as contiguous blocks) were tried and were
10–25 % slower in the RNEA, the CRBA and the kinematics: a view costs a few ns to form at every
call and its strided or offset indexing more than a row's constant column. The column offsets
appear in this module only; Python code reads the same arrays by name from
:func:`named_arrays` (``Model.arrays``).

Per-element arrays (nb rows each), their accessors' index arguments, and their meaning:

=====================  ===================  ==================================================
name                   element              meaning
=====================  ===================  ==================================================
body_parent            (i)                  parent body index, −1 for the root
joint_kind             (i)                  joint kind code (:mod:`locodyn.model.joints`)
joint_q_start          (i)                  first index of the joint's coordinates in q
joint_v_start          (i)                  first index of the joint's rates in v
joint_nq, joint_nv     (i)                  number of coordinates, of rates
body_flags             (i)                  bits PLACEMENT_ROTATION_IDENTITY, ADDED_INERTIA,
                                            ADDED_INERTIA_BELOW, VARIABLE_SUBSPACE,
                                            ANY_VARIABLE_SUBSPACE (body 0)
run_start              (i)                  first body j of the longest run j, j+1, …, i in which
                                            each body's parent is the one before it (its dofs
                                            are contiguous)
P_R_J                  (i, 3 r + c)         the joint frame J's rotation in the parent frame P
                                            at q = 0 (row-major 3 × 3)
P_p_J                  (i, r)               … and its origin, in P (m)
joint_axis             (i, k)               unit joint axis in the body frame (0 for the base)
motion_subspace        (i, 6 r + k)         S_i, 6 × 6 row-major, first nv_i columns used: the
                                            joint twist S_i q̇_i in the body frame, (linear, angular)
spatial_inertia        (i, 6 r + c)         the rigid body's 6 × 6 spatial inertia at the body origin
body_mass, body_com    (i), (i, k)          kg; the centre of mass in the body frame (m)
rigid_inertia          (i, k), k < 13       the same inertia as [m, h = m c (3), I_o (9, row-major,
                                            about the body origin)]: what the recursions multiply by
=====================  ===================  ==================================================

``joint_axis_row(reals, i)`` and ``rigid_inertia_row(reals, i)`` are the whole rows (views), for
the helpers that take a vector.

**Joints whose S depends on q** (a Cosserat segment, :mod:`locodyn.model.joints.cosserat_segment`)
carry the VARIABLE_SUBSPACE flag, and their model's ``reals`` has N_STATE_REALS columns: the
N_REALS above and ``joint_bias`` (i, k), k < 6, the joint's bias Ṡ q̇ in the body frame. The
kernels then run on a **state table**, a copy of ``reals`` written per state
(:mod:`locodyn.model.state_table`), whose row of such a joint holds its placement times
g_joint(q) as P_R_J, P_p_J (the compiled ``joint_transform`` gives the kind the identity), S(q)
as motion_subspace and Ṡ q̇ as joint_bias; the kernels' general path adds joint_bias where it forms
the velocity-product acceleration c = ν × S q̇ + Ṡ q̇, for the flagged bodies only. The model's own
table holds the state q = 0, v = 0. A model without such joints keeps N_REALS columns and its
kernels never read joint_bias.
"""

import numpy as np
from numba import njit

# columns of ``ints``
_PARENT, _KIND, _Q_START, _V_START, _NQ, _NV, _FLAGS, _RUN = range(8)
N_INTS = 8
# columns of ``reals``: placement R (9), placement p (3), axis (3), S (36), spatial inertia (36),
# mass (1), CoM (3), rigid inertia (13)
_ROT, _POS, _AXIS, _S, _SPATIAL, _MASS, _COM, _RIGID = 0, 9, 12, 15, 51, 87, 88, 91
N_RIGID = 13
N_REALS = _RIGID + N_RIGID
# the columns of a state table (joints whose S depends on q): joint_bias (6)
_BIAS = N_REALS
N_STATE_REALS = _BIAS + 6

#: body_flags bit: the joint's placement rotation is exactly the identity (the kernels skip the product)
PLACEMENT_ROTATION_IDENTITY = 1
#: body_flags bit: the body carries an added inertia (a nonzero 6×6 block in the kernels' ``added``)
ADDED_INERTIA = 2
#: body_flags bit: the body or a body below it carries an added inertia; on body 0, the root, it
#: says whether the model has any
ADDED_INERTIA_BELOW = 4
#: body_flags bit: the joint's motion subspace depends on q (a Cosserat segment): the kernels read
#: S(q), the placement times g_joint(q) and the bias Ṡ q̇ from the state table
VARIABLE_SUBSPACE = 8
#: body_flags bit of body 0, the root: the model has bodies flagged VARIABLE_SUBSPACE
ANY_VARIABLE_SUBSPACE = 16


# --- the integer arrays -----------------------------------------------------------------


@njit(cache=True, inline="always")
def nbodies(ints):
    """nb, the number of bodies of the packed model."""
    return ints.shape[0]


@njit(cache=True, inline="always")
def body_parent(ints, i):
    """The parent of body i, −1 for the root."""
    return ints[i, _PARENT]


@njit(cache=True, inline="always")
def joint_kind(ints, i):
    """The kind code of body i's joint (:mod:`locodyn.model.joints`)."""
    return ints[i, _KIND]


@njit(cache=True, inline="always")
def joint_q_start(ints, i):
    """The first index of body i's joint coordinates in q."""
    return ints[i, _Q_START]


@njit(cache=True, inline="always")
def joint_v_start(ints, i):
    """The first index of body i's joint rates in v."""
    return ints[i, _V_START]


@njit(cache=True, inline="always")
def joint_nq(ints, i):
    """The number of coordinates of body i's joint."""
    return ints[i, _NQ]


@njit(cache=True, inline="always")
def joint_nv(ints, i):
    """The number of rates of body i's joint."""
    return ints[i, _NV]


@njit(cache=True, inline="always")
def body_flags(ints, i):
    """The flag bits of body i (PLACEMENT_ROTATION_IDENTITY, ADDED_INERTIA, ADDED_INERTIA_BELOW,
    VARIABLE_SUBSPACE)."""
    return ints[i, _FLAGS]


@njit(cache=True, inline="always")
def run_start(ints, i):
    """The first body of the run of consecutive parent → child bodies that ends at body i."""
    return ints[i, _RUN]


@njit(cache=True, inline="always")
def model_nq(ints):
    """nq of the model: the last joint's first coordinate plus its count."""
    last = ints.shape[0] - 1
    return ints[last, _Q_START] + ints[last, _NQ]


@njit(cache=True, inline="always")
def model_nv(ints):
    """nv of the model: the last joint's first rate plus its count."""
    last = ints.shape[0] - 1
    return ints[last, _V_START] + ints[last, _NV]


@njit(cache=True, inline="always")
def has_added_inertia(ints):
    """True when a body of the packed model carries an added inertia: the ADDED_INERTIA_BELOW
    bit of body 0, the root (the kernels' rigid-only specialisations refuse such a model)."""
    return (ints[0, _FLAGS] & ADDED_INERTIA_BELOW) != 0


# --- the real arrays ----------------------------------------------------------------------


@njit(cache=True, inline="always")
def P_R_J(reals, i, j):
    """Entry j = 3 r + c of body i's placement rotation (the joint frame in the parent frame)."""
    return reals[i, _ROT + j]


@njit(cache=True, inline="always")
def P_p_J(reals, i, r):
    """Component r of body i's joint-frame origin in the parent frame (m)."""
    return reals[i, _POS + r]


@njit(cache=True, inline="always")
def joint_axis(reals, i, k):
    """Component k of body i's unit joint axis, in the body frame."""
    return reals[i, _AXIS + k]


@njit(cache=True, inline="always")
def joint_axis_row(reals, i):
    """Body i's joint axis (3,), a view."""
    return reals[i, _AXIS:_S]


@njit(cache=True, inline="always")
def motion_subspace(reals, i, j):
    """Entry j = 6 r + k of body i's motion subspace S_i (6 × 6 row-major, first nv_i columns)."""
    return reals[i, _S + j]


@njit(cache=True, inline="always")
def has_variable_subspace(ints):
    """True when a body of the packed model has a joint whose S depends on q: the
    ANY_VARIABLE_SUBSPACE bit of body 0, the root (the kernels then read the state table's bias)."""
    return (ints[0, _FLAGS] & ANY_VARIABLE_SUBSPACE) != 0


@njit(cache=True, inline="always")
def joint_bias(reals, i, k):
    """Component k of body i's joint bias Ṡ q̇ (body frame): a state table's column, read only for
    the bodies flagged VARIABLE_SUBSPACE."""
    return reals[i, _BIAS + k]


@njit(cache=True, inline="always")
def spatial_inertia(reals, i, j):
    """Entry j = 6 r + c of body i's rigid 6 × 6 spatial inertia at its origin."""
    return reals[i, _SPATIAL + j]


@njit(cache=True, inline="always")
def body_mass(reals, i):
    """Body i's mass (kg)."""
    return reals[i, _MASS]


@njit(cache=True, inline="always")
def body_com(reals, i, k):
    """Component k of body i's centre of mass in its frame (m)."""
    return reals[i, _COM + k]


@njit(cache=True, inline="always")
def rigid_inertia(reals, i, k):
    """Entry k of body i's rigid inertia [m, h = m c (3), I_o (9, row-major)] at its origin."""
    return reals[i, _RIGID + k]


@njit(cache=True, inline="always")
def rigid_inertia_row(reals, i):
    """Body i's rigid inertia row (13,), a view."""
    return reals[i, _RIGID:N_REALS]


# --- building and reading the buffers from Python ------------------------------------------

INT_FIELDS = ("body_parent", "joint_kind", "joint_q_start", "joint_v_start", "joint_nq", "joint_nv",
              "body_flags", "run_start")
REAL_FIELDS = {"P_R_J": (_ROT, _POS), "P_p_J": (_POS, _AXIS), "joint_axis": (_AXIS, _S),
               "motion_subspace": (_S, _SPATIAL), "spatial_inertia": (_SPATIAL, _MASS), "body_mass": (_MASS, _COM),
               "body_com": (_COM, _RIGID), "rigid_inertia": (_RIGID, N_REALS)}


def pack(fields: dict, state_columns: bool = False) -> tuple:
    """(ints (nb, N_INTS) int64, reals (nb, N_REALS) float64) from the named arrays of the table
    above (``fields[name]`` with nb rows; body_mass (nb,), the others flattened per row); with
    ``state_columns``, reals has N_STATE_REALS columns, joint_bias zero."""
    nb = len(fields["body_parent"])
    ints = np.zeros((nb, N_INTS), dtype=np.int64)
    reals = np.zeros((nb, N_STATE_REALS if state_columns else N_REALS))
    for col, name in enumerate(INT_FIELDS):
        ints[:, col] = fields[name]
    for name, (lo, hi) in REAL_FIELDS.items():
        reals[:, lo:hi] = np.asarray(fields[name], dtype=np.float64).reshape(nb, hi - lo)
    return ints, reals


def named_arrays(ints, reals) -> dict:
    """{name: view} of the two tables, for Python code (the symbolic twin, tests, the docs): the
    arrays of the table above, (nb,) or (nb, w) with w the element count of a row (views: they
    share the tables' memory and write flags)."""
    out = {name: ints[:, col] for col, name in enumerate(INT_FIELDS)}
    for name, (lo, hi) in REAL_FIELDS.items():
        out[name] = reals[:, lo] if hi - lo == 1 else reals[:, lo:hi]
    return out
