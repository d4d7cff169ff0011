"""The visual meshes of a 3D MuJoCo model (the Menagerie H1's STL files) as MuJoCo compiled them, and where each
one is at every sample of a run: what a recording needs to draw the robot itself (:mod:`biped.reports.h1_recording`).

MuJoCo's compiler moves each mesh's vertices into the mesh's own inertial frame and places the geom at that
frame, so a mesh's compiled vertices (``mesh_vert``) carried by its geom's world pose (``geom_xpos``,
``geom_xmat`` after ``mj_kinematics``) are where the model draws it, to float32 rounding of the vertices
(about 1e-7 m). Lengths in m.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np


@dataclass(frozen=True)
class Meshes:
    """The model's mesh geoms, G of them.

    geoms : (G,) int, their ids.  bodies : their bodies' names.  vertices : per geom, (n, 3) float32, m, in
    the geom's frame.  faces : per geom, (f, 3) uint32 vertex indices.  colours : (G, 4) float rgba in [0, 1]
    (the geom's material's, else its own).
    """

    geoms: np.ndarray
    bodies: tuple
    vertices: tuple
    faces: tuple
    colours: np.ndarray


def meshes(model: mujoco.MjModel) -> Meshes:
    """The mesh geoms of ``model`` that are drawn (visual or colliding), in geom order."""
    geoms = np.flatnonzero(model.geom_type == mujoco.mjtGeom.mjGEOM_MESH)
    if len(geoms) == 0:
        raise ValueError("model: it has no mesh geoms to draw")
    vertices, faces, colours = [], [], []
    for g in geoms:
        m = model.geom_dataid[g]
        start, count = model.mesh_vertadr[m], model.mesh_vertnum[m]
        vertices.append(np.array(model.mesh_vert[start:start + count], dtype=np.float32))
        first, n = model.mesh_faceadr[m], model.mesh_facenum[m]
        faces.append(np.array(model.mesh_face[first:first + n], dtype=np.uint32))
        material = model.geom_matid[g]
        colours.append(model.mat_rgba[material] if material >= 0 else model.geom_rgba[g])
    bodies = tuple(model.body(int(model.geom_bodyid[g])).name for g in geoms)
    return Meshes(geoms, bodies, tuple(vertices), tuple(faces), np.array(colours, dtype=float))


def poses(model: mujoco.MjModel, qpos, geoms) -> tuple[np.ndarray, np.ndarray]:
    """Where ``geoms`` (ids) are at each row of ``qpos`` (F, nq): positions (F, G, 3), m, and rotations as
    unit quaternions (F, G, 4) in (x, y, z, w) order, from ``mj_kinematics``."""
    qpos = np.atleast_2d(np.asarray(qpos, dtype=float))
    if qpos.shape[1] != model.nq or not np.all(np.isfinite(qpos)):
        raise ValueError(f"qpos: {qpos.shape} must be finite rows of the model's {model.nq} coordinates")
    d = mujoco.MjData(model)
    positions = np.empty((len(qpos), len(geoms), 3))
    quaternions = np.empty((len(qpos), len(geoms), 4))
    wxyz = np.empty(4)
    for f, row in enumerate(qpos):
        d.qpos[:] = row
        mujoco.mj_kinematics(model, d)
        positions[f] = d.geom_xpos[geoms]
        for k, g in enumerate(geoms):
            mujoco.mju_mat2Quat(wxyz, d.geom_xmat[g])
            quaternions[f, k] = (wxyz[1], wxyz[2], wxyz[3], wxyz[0])
    return positions, quaternions
