"""Ground under the foot: flat, rough (a heightfield) or a step obstacle, re-drawn at every reset.

The terrain is added to a model once (:func:`add_terrain`, on an ``MjSpec``) and its shape is
redrawn in place from the env's seeded generator (:func:`randomize_terrain`), so every reset can
see a different ground without recompiling. Heights are around the nominal ground (world z = 0,
which is z_paper = 1.1 m below joint 1): the foot reference does not know them, the sensors do.

:func:`terrain_height` is the ground's height at any world (x, y) of a compiled model (the top
of the floor, the step or the heightfield, as a ray cast straight down meets it); the hexapod
measures its torso height above it (``height_reference="terrain"``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

__all__ = [
    "TERRAINS",
    "TerrainParams",
    "add_terrain",
    "randomize_terrain",
    "rough_heights",
    "terrain_height",
]

TERRAINS = ("flat", "rough", "step")


@dataclass(frozen=True)
class TerrainParams:
    """Terrain shape. Lengths in m.

    ``rough``: a smoothed random heightfield of ``extent`` (x, y) with ``cell`` resolution and
    heights in [-roughness, +roughness] about the nominal ground. ``step``: a box of height
    ``step_height`` (drawn in [0.5, 1] x step_height), 0.5 m long, whose near edge lies in
    ``step_x_range`` (x, world, drawn), as wide as the walkway: the foot lands on it at the
    front of its stroke and steps down off its edge during the stroke.
    """

    roughness: float = 0.015
    cell: float = 0.025
    extent: tuple[float, float] = (3.0, 1.0)
    x_offset: float = 0.5  # m, centre of the terrain ahead of the hip (the rail mount walks)
    step_height: float = 0.03
    step_x_range: tuple[float, float] = (-0.1, 0.1)

    def __post_init__(self) -> None:
        for name in ("roughness", "cell", "step_height"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"TerrainParams.{name} must be finite and > 0, got {value!r}")
        if self.cell > min(self.extent) / 4:
            raise ValueError("TerrainParams.cell must be at most a quarter of the extent")


def add_terrain(spec: mujoco.MjSpec, kind: str, params: TerrainParams = TerrainParams()) -> None:
    """Add the geoms of ``kind`` to a scene spec with a ``floor`` plane (in place); they collide
    with what the floor collides with (its ``contype``: the feet, and the shanks' collision
    geoms when the scene has them)."""
    if kind not in TERRAINS:
        raise ValueError(f"terrain must be one of {TERRAINS}, got {kind!r}")
    if kind == "flat":
        return
    floor = spec.geom("floor")
    contype = int(floor.contype)
    if kind == "rough":
        nrow = round(params.extent[1] / params.cell) + 1
        ncol = round(params.extent[0] / params.cell) + 1
        field = spec.add_hfield()
        field.name = "terrain"
        field.nrow, field.ncol = nrow, ncol
        # elevation z in [0, 2 r] above the geom's base, geom lowered by r: heights in [-r, r]
        field.size = [params.extent[0] / 2, params.extent[1] / 2, 2 * params.roughness, 0.05]
        field.userdata = [0.5] * (nrow * ncol)  # flat until randomize_terrain draws it
        geom = spec.worldbody.add_geom()
        geom.name = "terrain"
        geom.type = mujoco.mjtGeom.mjGEOM_HFIELD
        geom.hfieldname = "terrain"
        geom.pos = [params.x_offset, 0.0, -params.roughness]
        geom.rgba = [0.45, 0.42, 0.38, 1.0]
        geom.contype = contype
        floor.pos = [0.0, 0.0, -params.roughness - 0.05]  # the plane stays as a backstop
    else:
        geom = spec.worldbody.add_geom()
        geom.name = "step"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [0.25, params.extent[1] / 2, params.step_height / 2]
        geom.pos = [0.3, 0.0, params.step_height / 2]
        geom.rgba = [0.55, 0.45, 0.35, 1.0]
        geom.contype = contype


def rough_heights(
    rng: np.random.Generator, nrow: int, ncol: int, smoothing_cells: int = 3
) -> np.ndarray:
    """Smooth random elevations in [0, 1], shape (nrow, ncol): white noise blurred by a box
    filter ``smoothing_cells`` wide (along both axes), rescaled to span [0, 1]."""
    noise = rng.uniform(size=(nrow + 2 * smoothing_cells, ncol + 2 * smoothing_cells))
    kernel = np.ones(2 * smoothing_cells + 1) / (2 * smoothing_cells + 1)
    smooth = np.apply_along_axis(lambda r: np.convolve(r, kernel, mode="valid"), 1, noise)
    smooth = np.apply_along_axis(lambda c: np.convolve(c, kernel, mode="valid"), 0, smooth)
    lo, hi = smooth.min(), smooth.max()
    return (smooth - lo) / (hi - lo) if hi > lo else np.full((nrow, ncol), 0.5)


def randomize_terrain(
    model: mujoco.MjModel, kind: str, rng: np.random.Generator, params: TerrainParams
) -> None:
    """Redraw the terrain of ``kind`` in ``model`` (in place) from ``rng``."""
    if kind == "rough":
        hid = model.hfield("terrain").id
        nrow, ncol = model.hfield_nrow[hid], model.hfield_ncol[hid]
        adr = model.hfield_adr[hid]
        model.hfield_data[adr : adr + nrow * ncol] = rough_heights(rng, nrow, ncol).ravel()
    elif kind == "step":
        gid = model.geom("step").id
        height = params.step_height * rng.uniform(0.5, 1.0)
        front = rng.uniform(*params.step_x_range)
        model.geom_size[gid, 2] = height / 2
        # the box starts at its front edge and runs 0.5 m forward
        model.geom_pos[gid] = [front + model.geom_size[gid, 0], 0.0, height / 2]


def _hfield_height(model: mujoco.MjModel, gid: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The heightfield geom ``gid``'s surface at (x, y) (NaN outside it): MuJoCo's surface, each
    grid cell split into two triangles along its (c, r)-(c + 1, r + 1) diagonal, rows along y."""
    hid = model.geom_dataid[gid]
    nrow, ncol = int(model.hfield_nrow[hid]), int(model.hfield_ncol[hid])
    adr = model.hfield_adr[hid]
    data = model.hfield_data[adr : adr + nrow * ncol].reshape(nrow, ncol)
    sx, sy, sz, _ = model.hfield_size[hid]
    gx, gy, gz = model.geom_pos[gid]
    u = (x - gx + sx) / (2.0 * sx) * (ncol - 1)
    v = (y - gy + sy) / (2.0 * sy) * (nrow - 1)
    inside = (u >= 0.0) & (u <= ncol - 1) & (v >= 0.0) & (v <= nrow - 1)
    c = np.clip(np.floor(u).astype(int), 0, ncol - 2)
    r = np.clip(np.floor(v).astype(int), 0, nrow - 2)
    fx, fy = u - c, v - r
    h00, h10 = data[r, c], data[r, c + 1]
    h01, h11 = data[r + 1, c], data[r + 1, c + 1]
    lower = h00 + fx * (h10 - h00) + fy * (h11 - h10)  # triangle (c, r), (c+1, r), (c+1, r+1)
    upper = h00 + fy * (h01 - h00) + fx * (h11 - h01)  # triangle (c, r), (c, r+1), (c+1, r+1)
    z = gz + sz * np.where(fx >= fy, lower, upper)
    return np.where(inside, z, np.nan)


def terrain_height(model: mujoco.MjModel, x, y) -> np.ndarray:
    """Height (world z, m) of the ground under the world points (x, y) of ``model``: the
    highest of the ``floor`` plane, the ``step`` box's top where it covers the point, and the
    ``terrain`` heightfield's surface where it does, as :func:`add_terrain` builds them and
    :func:`randomize_terrain` redraws them (read from the model: the current draw).

    A pure function of the model's geometry and the point (nothing is written, no ``MjData``
    is needed): where a ray cast straight down from above meets the terrain (``mj_ray``,
    tests/test_terrain_height.py). Arrays broadcast; the result is a float64 array (0-d for
    scalars). Flat ground is exactly the floor's z (0.0 in the envs).
    """
    x, y = np.broadcast_arrays(np.asarray(x, dtype=float), np.asarray(y, dtype=float))
    geom = mujoco.mjtObj.mjOBJ_GEOM
    height = np.full(x.shape, float(model.geom_pos[mujoco.mj_name2id(model, geom, "floor"), 2]))
    gid = mujoco.mj_name2id(model, geom, "step")
    if gid >= 0:
        px, py, pz = model.geom_pos[gid]
        sx, sy, sz = model.geom_size[gid]
        over = (np.abs(x - px) <= sx) & (np.abs(y - py) <= sy)
        height = np.where(over, np.maximum(height, pz + sz), height)
    gid = mujoco.mj_name2id(model, geom, "terrain")
    if gid >= 0 and model.geom_type[gid] == mujoco.mjtGeom.mjGEOM_HFIELD:
        field = _hfield_height(model, gid, x, y)
        height = np.where(np.isnan(field), height, np.fmax(height, field))
    return height
