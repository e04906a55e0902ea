"""Ground under the foot: flat, rough (a heightfield) or a step obstacle, re-drawn at every reset.

The terrain is added to a model once (:func:`add_terrain`, on an ``MjSpec``) and its shape is
redrawn in place from the env's seeded generator (:func:`randomize_terrain`), so every reset can
see a different ground without recompiling. Heights are around the nominal ground (world z = 0,
which is z_paper = 1.1 m below joint 1): the foot reference does not know them, the sensors do.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

__all__ = ["TERRAINS", "TerrainParams", "add_terrain", "randomize_terrain", "rough_heights"]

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
    """Add the geoms of ``kind`` to a scene spec with a ``floor`` plane (in place)."""
    if kind not in TERRAINS:
        raise ValueError(f"terrain must be one of {TERRAINS}, got {kind!r}")
    if kind == "flat":
        return
    floor = spec.geom("floor")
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
        floor.pos = [0.0, 0.0, -params.roughness - 0.05]  # the plane stays as a backstop
    else:
        geom = spec.worldbody.add_geom()
        geom.name = "step"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [0.25, params.extent[1] / 2, params.step_height / 2]
        geom.pos = [0.3, 0.0, params.step_height / 2]
        geom.rgba = [0.55, 0.45, 0.35, 1.0]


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
