"""What the browser viewer draws, computed in Python: the shapes of each body, the world pose of
every body at every shown time (locodyn's forward kinematics), the base path and the contact
forces, packed into one JSON-serialisable dict (:func:`scene_data`).

Arrays go into the page as little-endian float32, base64-encoded (``encode``); the page decodes
them into ``Float32Array``s. Layouts (N shown times, nb bodies, nc contact points), all in the
world frame W (z up), SI units:

==============  ================  ========================================================
key             shape             meaning
==============  ================  ========================================================
``t``           (N,)              time of each shown sample (s)
``poses``       (N, nb, 12)       W_H_B of each body: R row-major (9), then p (3) (m)
``path``        (N, 3)            the base origin (m)
``contacts``    (N, nc, 6)        contact point (3, m), contact force (3, N): normal + friction
==============  ================  ========================================================

Each shape is placed in its body frame B by (R_BG, p_BG) with the kinds and sizes of
:mod:`locodyn.model.geometry`; a mesh is drawn as its bounding box. A body is drawn with its
visual shapes, or its collision shapes when it has no visual one, or a ball at its origin when it
has none (in a model with shapes). A model with no geometry at all is drawn as a skeleton (``"fallback": true``): a ball at each body origin and a rod from
each body's origin to each child's (the joint), of radius :data:`FALLBACK_RADIUS` of the model's
size.
"""

from __future__ import annotations

import base64

import numpy as np

from locodyn.algorithms.kinematics import forward_kinematics
from locodyn.model.geometry import rotation_z_to

#: at most this many samples are shown (a longer trajectory is subsampled evenly, ends kept):
#: 12 float32 a body a sample, 2000 samples of a 10-body snake are 0.96 MB before base64
MAX_FRAMES = 2000
#: the skeleton of a model without geometry: ball and rod radius, as a fraction of the model's
#: extent (the largest distance between two body origins at t = 0), at least FALLBACK_MIN_RADIUS m
FALLBACK_RADIUS, FALLBACK_MIN_RADIUS = 0.03, 0.005
#: a mesh whose bounding box was not read is drawn as a ball of this radius (m) at its origin
UNKNOWN_MESH_RADIUS = 0.01
#: the format tag the page checks
FORMAT = "locodyn-viewer/1"


def encode(a) -> str:
    """base64 of ``a`` as contiguous little-endian float32 (C order)."""
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def decode(text: str, shape) -> np.ndarray:
    """The float32 array of :func:`encode`, reshaped to ``shape`` (for tests and tools)."""
    return np.frombuffer(base64.b64decode(text), dtype="<f4").reshape(shape)


def shown_samples(n: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Indices of the samples shown out of ``n``: all, or ``max_frames`` evenly spaced (first and
    last kept)."""
    if n <= max_frames:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, max_frames).round().astype(int))


def body_poses(model, Q) -> np.ndarray:
    """(N, nb, 4, 4) W_H_B of every body at each configuration of Q (N, nq), one forward
    kinematics call per row (the single-state kernel: the batch kernel would be one more to
    compile on a first run)."""
    return np.stack([forward_kinematics(model, q) for q in Q])


def _shape(g) -> dict:
    """One geometry as the page reads it (kind, R_BG row-major, p_BG, size; floats in full)."""
    kind, R, p, size = g.kind, g.R_BG, g.p_BG, g.size
    if kind == "mesh":
        box = g.bounding_box()
        if box is None:
            kind, size = "sphere", np.array([UNKNOWN_MESH_RADIUS, 0.0, 0.0])
        else:
            kind, (R, p, size) = "box", box
    return {"body": int(g.body), "kind": kind, "name": g.name, "role": g.role, "mesh": g.mesh,
            "R": [float(x) for x in np.ravel(R)], "p": [float(x) for x in p], "size": [float(x) for x in size]}


def shapes(model) -> list[dict]:
    """The drawn shapes: per body its visual geometries, or its collision ones if it has none."""
    visual = {g.body for g in model.geometries if g.role == "visual"}
    return [_shape(g) for g in model.geometries if (g.role == "visual") == (g.body in visual)]


def _radius(W_H_B0) -> float:
    """The skeleton's radius (m): FALLBACK_RADIUS of the largest distance between body origins."""
    origins = W_H_B0[:, :3, 3]
    extent = float(np.max(np.linalg.norm(origins[:, None] - origins[None], axis=-1))) if len(origins) > 1 else 0.0
    return max(FALLBACK_RADIUS * extent, FALLBACK_MIN_RADIUS)


def origin_balls(model, bodies, r) -> list[dict]:
    """A ball of radius r (m) at the origin of each body of ``bodies``."""
    return [{"body": int(i), "kind": "sphere", "name": f"{model.body_names[i]}_origin", "role": "fallback",
             "mesh": None, "R": np.eye(3).ravel().tolist(), "p": [0.0, 0.0, 0.0], "size": [r, 0.0, 0.0]}
            for i in bodies]


def skeleton(model, W_H_B0) -> list[dict]:
    """The fallback shapes of a model without geometry, from its body poses at t = 0: a sphere at
    each body origin, a cylinder (along its z) from each body's origin to each child's origin."""
    r = _radius(W_H_B0)
    out = origin_balls(model, range(model.nbodies), r)
    for i, parent in enumerate(model.parents):
        if parent < 0:
            continue
        # the child's origin in the parent frame: a rod from 0 to it, its axis z along it
        H = W_H_B0[parent]
        d = H[:3, :3].T @ (W_H_B0[i, :3, 3] - H[:3, 3])
        length = float(np.linalg.norm(d))
        if length < 1e-9:
            continue
        out.append({"body": int(parent), "kind": "cylinder", "name": f"{model.body_names[i]}_link",
                    "role": "fallback", "mesh": None, "R": rotation_z_to(d).ravel().tolist(),
                    "p": (0.5 * d).tolist(), "size": [0.5 * r, length, 0.0]})
    return out


def scene_data(model, trajectory, max_frames: int = MAX_FRAMES, title: str | None = None) -> dict:
    """The viewer's data for ``trajectory`` (a :class:`~locodyn.Trajectory` of ``model``): the
    keys of the module table plus ``format``, ``title``, ``model``, ``base``, ``frames`` (N),
    ``bodies`` (names, parents), ``shapes``, ``fallback``, ``contact_names``, ``duration``.

    Raises ValueError when the trajectory is empty or its q does not have the model's nq.
    """
    Q = np.asarray(trajectory.q, dtype=np.float64)
    if Q.ndim != 2 or Q.shape[0] == 0 or Q.shape[1] != model.nq:
        raise ValueError(f"trajectory.q: expected (N ≥ 1, nq = {model.nq}) for model {model.name!r}, "
                         f"found shape {Q.shape}")
    k = shown_samples(Q.shape[0], max_frames)
    W_H = body_poses(model, Q[k])
    poses = np.concatenate([W_H[:, :, :3, :3].reshape(len(k), model.nbodies, 9), W_H[:, :, :3, 3]], axis=-1)
    drawn = shapes(model)
    fallback = not drawn
    if fallback:
        drawn = skeleton(model, W_H[0])
    else:  # a body without a shape of its own (a massless joint body, the cat's spine): its origin
        bare = sorted(set(range(model.nbodies)) - {s["body"] for s in drawn})
        drawn += origin_balls(model, bare, _radius(W_H[0]))
    data = {
        "format": FORMAT,
        "title": title or trajectory.model_name or model.name,
        "model": model.name,
        "base": model.base,
        "frames": int(len(k)),
        "duration": float(trajectory.t[-1] - trajectory.t[0]),
        "bodies": {"names": list(model.body_names), "parents": [int(p) for p in model.parents]},
        "shapes": drawn,
        "fallback": fallback,
        "t": encode(np.asarray(trajectory.t)[k]),
        "poses": encode(poses),
        "path": encode(W_H[:, 0, :3, 3]) if model.base != "fixed" else None,
        "contacts": None,
        "contact_names": [],
    }
    c = trajectory.contacts
    if c is not None and len(c.names) > 0:
        force = np.asarray(c.normal_force)[k] + np.asarray(c.friction_force)[k]
        data["contacts"] = encode(np.concatenate([np.asarray(c.point)[k], force], axis=-1))
        data["contact_names"] = list(c.names)
    return data


__all__ = ["FORMAT", "MAX_FRAMES", "body_poses", "decode", "encode", "scene_data", "shapes", "shown_samples",
           "skeleton"]
