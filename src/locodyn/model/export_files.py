"""``locodyn export MODEL --format urdf|mjcf``: the model with its geometry as a file for other
tools (``<name>.urdf`` or ``<name>.xml``), the mesh files it names copied into ``meshes/``, and a
``README.md`` saying how to load it and what the format cannot hold.

The folder is written whole or not at all: into a temporary sibling, renamed into place at the
end; an existing folder must be empty or an earlier export (its README's first line says so),
and is then replaced.
"""

from __future__ import annotations

import os
import re
import shutil
import time
from dataclasses import dataclass

import numpy as np

from locodyn.export_folder import MODEL_MARK, atomic_folder, checked_folder
from locodyn.model.write_mjcf import base_joint_names, folded_bodies, mjcf_text
from locodyn.model.write_urdf import urdf_text

#: the formats :func:`export_model` writes, and their file extension
FORMATS = {"urdf": ".urdf", "mjcf": ".xml"}
#: the first line of the README (marks a folder a later export may replace)
README_MARK = MODEL_MARK


@dataclass
class ModelExport:
    """What :func:`export_model` wrote: the folder, the files (paths), the format, the seconds."""

    folder: str
    format: str
    files: list
    seconds: float


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "model"


def _meshes(model) -> dict:
    """{geometry name: (source path, name in meshes/)} for the mesh files found on this machine."""
    out, used = {}, set()
    for g in model.geometries:
        if g.kind != "mesh" or g.mesh_path is None:
            continue
        base = _safe(os.path.basename(g.mesh_path))
        name, k = base, 1
        while name in used:
            stem, ext = os.path.splitext(base)
            name, k = f"{stem}_{k}{ext}", k + 1
        used.add(name)
        out[g.name] = (g.mesh_path, name)
    return out


def _readme(model, fmt, file, meshes, missing) -> str:
    lines = [f"# {README_MARK}: {model.name} ({fmt})", "",
             f"`{file}`: the model {model.name!r} ({model.nbodies} bodies, base {model.base}, nq {model.nq}, "
             f"nv {model.nv}, total mass {model.total_mass:.6g} kg), its inertias, joints, frames and shapes. SI units.",
             ""]
    if fmt == "urdf":
        lines += [
            "URDF has no floating joint: the root link is the base, and the loader attaches it to the world:",
            "", f"    locodyn.load_urdf({file!r}, base={model.base!r}, gravity={tuple(float(g) for g in model.gravity)})",
            "    pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer())   # a free base", "",
            "Gravity is not part of URDF (given above). Shapes: capsules as `<capsule radius length>` "
            "(SDF's and Drake's extension); a disc as a 1 mm thick cylinder. Joint effort and velocity "
            "limits are written as 0 (a locodyn model has none)."]
    else:
        names = base_joint_names(model)
        base = {"free": f"`<freejoint name=\"{names[0]}\"/>` on the base body: qpos = (p, quaternion w x y z) "
                        "as locodyn's q, but qvel = (linear velocity of the base origin in the world frame, "
                        "angular velocity in the base frame), where locodyn's V is in the base frame",
                "planar": f"slide x, slide y, hinge z (`{'`, `'.join(names)}`) in the base body: qvel = "
                          "(ẋ, ẏ, θ̇) in the world, where locodyn's (Vx, Vy) are in the base frame",
                "fixed": "the base body welded to the world"}[model.base]
        folded = sorted(model.body_names[i] for i in folded_bodies(model))
        lines += [
            "    import mujoco", f"    m = mujoco.MjModel.from_xml_path({file!r})", "",
            f"Base: {base}. MuJoCo orders the dofs its own way: find each joint by name "
            "(`m.joint(name).qposadr`, `.dofadr`; the joint names are the model's). Gravity in `<option>`; "
            "no contact, solver or actuator settings are written (MuJoCo's defaults). Collision shapes "
            "collide, visual ones (group 1) do not; the shapes carry no mass (`inertiafromgeom=\"false\"`).",
            "A revolute joint at locodyn's default limits (−π, π) gets no `range` (a continuous joint)."]
        if folded:
            lines += ["", f"Massless bodies {folded} (MuJoCo refuses a moving body without mass) are folded into "
                          "their child: their joints are its first joints, at the same place and axis."]
    if meshes:
        lines += ["", f"Meshes: {len(meshes)} file(s) copied into `meshes/`."]
    if missing:
        lines += ["", f"Meshes not found on this machine, written as their reference (URDF) or their bounding "
                      f"box (MJCF): {missing}."]
    return "\n".join(lines) + "\n"


def export_model(model, folder, format: str) -> ModelExport:
    """Write ``model`` as ``format`` (``"urdf"`` or ``"mjcf"``) into ``folder``; return what was written.

    Raises:
        ValueError: an unknown format; a model the format cannot hold (added inertias, a massless
            moving body MuJoCo refuses, a free or planar base placed away from the world origin).
        NotADirectoryError: ``folder`` is a file. FileExistsError: ``folder`` holds other files.
        OSError: the folder cannot be written (nothing is left behind).
    """
    t0 = time.perf_counter()
    if format not in FORMATS:
        raise ValueError(f"format: expected one of {list(FORMATS)}, found {format!r}")
    if np.any(np.asarray(model.added_inertias) != 0.0):
        raise ValueError(f"model {model.name!r} has added (fluid) inertias, which {format.upper()} cannot hold; "
                         f"export the rigid model")
    folder = checked_folder(folder)
    meshes = _meshes(model)
    mesh_files = {g: f"meshes/{name}" for g, (_, name) in meshes.items()}
    text = (urdf_text if format == "urdf" else mjcf_text)(model, mesh_files)  # refuses before writing
    file = _safe(model.name) + FORMATS[format]
    missing = sorted(g.mesh for g in model.geometries if g.kind == "mesh" and g.mesh_path is None)
    with atomic_folder(folder) as tmp:
        with open(os.path.join(tmp, file), "w", encoding="utf-8") as fh:
            fh.write(text)
        if meshes:
            os.mkdir(os.path.join(tmp, "meshes"))
            for source, name in meshes.values():
                shutil.copyfile(source, os.path.join(tmp, "meshes", name))
        with open(os.path.join(tmp, "README.md"), "w", encoding="utf-8") as fh:
            fh.write(_readme(model, format, file, meshes, missing))
        names = sorted(os.listdir(tmp))
    return ModelExport(folder, format, [os.path.join(folder, n) for n in names], time.perf_counter() - t0)


__all__ = ["FORMATS", "ModelExport", "README_MARK", "export_model"]
