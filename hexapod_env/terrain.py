"""Ground under the feet: flat, rough (a heightfield), a step obstacle, a slope or stairs,
re-drawn at every reset, and the curriculum level that scales each kind (docs/terrain.md).

The terrain is added to a model once (:func:`add_terrain`, on an ``MjSpec``) and its shape is
redrawn in place from the env's seeded generator (:func:`randomize_terrain`), so every reset can
see a different ground, or a different curriculum level (:func:`at_level`), without
recompiling. Heights are around the nominal ground (world z = 0, which is z_paper = 1.1 m below
joint 1): the foot reference does not know them, the sensors do.

The slope and the stairs start ahead of a walking robot (the near edge drawn in
``TerrainParams.climb_x_range``, world x) and climb along +x: the slope is one box tilted by
``slope_deg``, its top face rising from z = 0 at the near edge; the stairs are
``stair_steps`` boxes, each ``stair_depth`` deep and ``stair_height`` higher than the one
before, the last (the landing) running to the terrain's far end. Every kind is exact collision
geometry (boxes or a heightfield) that collides with what the floor collides with.

:func:`terrain_height` is the ground's height at any world (x, y) of a compiled model (the top
of the floor, the boxes or the heightfield, as a ray cast straight down meets it); the hexapod
measures its torso height above it (``height_reference="terrain"``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import mujoco
import numpy as np

__all__ = [
    "LEVEL_SCALE",
    "MAX_SLOPE_DEG",
    "MAX_STAIR_HEIGHT",
    "MIXED_KINDS",
    "STAIR_DEPTH_RANGE",
    "STAIR_STEPS",
    "TERRAINS",
    "TerrainParams",
    "add_terrain",
    "at_level",
    "randomize_terrain",
    "rough_heights",
    "stair_names",
    "terrain_height",
]

TERRAINS = ("flat", "rough", "step", "slope", "stairs", "mixed")
# what "mixed" draws from, one kind per episode (uniformly)
MIXED_KINDS = ("rough", "step", "slope", "stairs")
MAX_SLOPE_DEG = 20.0  # deg: level 1 of the slope
MAX_STAIR_HEIGHT = 0.10  # m, a step's rise: level 1 of the stairs
STAIR_DEPTH_RANGE = (0.15, 1.0)  # m, a tread
STAIR_STEPS = 4  # risers before the landing
SLOPE_THICKNESS = 0.1  # m, the slope box's
# terrain_level: each kind's (parameter, value at level 1, the hardest documented setting); the
# level sets the parameter to level x that value (0: flat ground)
LEVEL_SCALE = {
    "rough": ("roughness", 0.05),
    "step": ("step_height", 0.05),
    "slope": ("slope_deg", MAX_SLOPE_DEG),
    "stairs": ("stair_height", MAX_STAIR_HEIGHT),
}
# m: a box at level 0 (or not drawn by "mixed") is parked with its top here, below the floor
# (and below the rough field's backstop, at most 0.1 m down)
_HIDDEN_TOP = -0.2
_CLIMBING = ("slope", "stairs", "mixed")


@dataclass(frozen=True)
class TerrainParams:
    """Terrain shape. Lengths in m, angles in degrees.

    ``rough``: a smoothed random heightfield of ``extent`` (x, y) with ``cell`` resolution and
    heights in [-roughness, +roughness] about the nominal ground. ``step``: a box of height
    ``step_height`` (drawn in [0.5, 1] x step_height), 0.5 m long, whose near edge lies in
    ``step_x_range`` (x, world, drawn), as wide as the walkway: the foot lands on it at the
    front of its stroke and steps down off its edge during the stroke. ``slope``: an incline
    of ``slope_deg`` from its near edge (drawn in ``climb_x_range``) to the terrain's far end
    (``x_offset + extent[0] / 2``). ``stairs``: ``stair_steps`` risers of ``stair_height``,
    treads ``stair_depth`` deep, from a near edge drawn in ``climb_x_range``, then a landing to
    the far end (at least 0.5 m long). ``climb_x_range`` None: the robot has no walkway (the
    leg on its rail): slope and stairs are refused. A height or angle of 0 (``terrain_level``
    0) is flat ground.
    """

    roughness: float = 0.015
    cell: float = 0.025
    extent: tuple[float, float] = (3.0, 1.0)
    x_offset: float = 0.5  # m, centre of the terrain ahead of the hip (the rail mount walks)
    step_height: float = 0.03
    step_x_range: tuple[float, float] = (-0.1, 0.1)
    slope_deg: float = 10.0
    stair_height: float = 0.05
    stair_depth: float = 0.3
    stair_steps: int = STAIR_STEPS
    climb_x_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        bounds = {
            "roughness": math.inf,
            "step_height": math.inf,
            "slope_deg": MAX_SLOPE_DEG,
            "stair_height": MAX_STAIR_HEIGHT,
        }
        for name, top in bounds.items():
            value = getattr(self, name)
            if not (math.isfinite(value) and 0 <= value <= top):
                raise ValueError(
                    f"TerrainParams.{name} must be finite and in [0, {top:g}], got {value!r}"
                )
        if not (math.isfinite(self.cell) and self.cell > 0):
            raise ValueError(f"TerrainParams.cell must be finite and > 0, got {self.cell!r}")
        if self.cell > min(self.extent) / 4:
            raise ValueError("TerrainParams.cell must be at most a quarter of the extent")
        lo, hi = STAIR_DEPTH_RANGE
        if not lo <= self.stair_depth <= hi:
            raise ValueError(
                f"TerrainParams.stair_depth must be in [{lo:g}, {hi:g}], got {self.stair_depth!r}"
            )
        if not (isinstance(self.stair_steps, int) and self.stair_steps >= 1):
            raise ValueError(
                f"TerrainParams.stair_steps must be an int >= 1, got {self.stair_steps!r}"
            )


def at_level(params: TerrainParams, kind: str, level: float) -> TerrainParams:
    """``params`` at curriculum level ``level`` in [0, 1] for ``kind``: its parameter of
    :data:`LEVEL_SCALE` set to level x its level-1 value (the rest unchanged)."""
    if kind not in (*LEVEL_SCALE, "mixed"):
        raise ValueError(f"terrain_level scales one of {tuple(LEVEL_SCALE)}, got terrain {kind!r}")
    if not (math.isfinite(level) and 0.0 <= level <= 1.0):
        raise ValueError(f"terrain_level must be finite and in [0, 1], got {level!r}")
    kinds = MIXED_KINDS if kind == "mixed" else (kind,)  # "mixed": every kind it draws
    changes: dict[str, Any] = {LEVEL_SCALE[k][0]: level * LEVEL_SCALE[k][1] for k in kinds}
    return dataclasses.replace(params, **changes)


def stair_names(n: int) -> list[str]:
    """The stair boxes' geom names, bottom step first."""
    return [f"stair_{k}" for k in range(n)]


def add_terrain(spec: mujoco.MjSpec, kind: str, params: TerrainParams = TerrainParams()) -> None:
    """Add the geoms of ``kind`` to a scene spec with a ``floor`` plane (in place); they collide
    with what the floor collides with (its ``contype``: the feet, and the shanks' collision
    geoms when the scene has them). The slope and the stairs are built at ``params`` (their
    near edge at the start of ``climb_x_range``) and moved at every reset; MuJoCo's mid-phase
    is turned off with them (its bounding-volume tree of the world would keep them where they
    were compiled)."""
    if kind not in TERRAINS:
        raise ValueError(f"terrain must be one of {TERRAINS}, got {kind!r}")
    if kind == "flat":
        return
    if kind in _CLIMBING and params.climb_x_range is None:
        raise ValueError(
            f"terrain {kind!r} needs a walkway (TerrainParams.climb_x_range, set by the walking "
            "robots' envs: Hexapod); this env takes terrain 'flat', 'rough' or 'step'"
        )
    if kind == "mixed":  # every kind, each parked flat until randomize_terrain draws one
        for each in MIXED_KINDS:
            add_terrain(spec, each, params)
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
    elif kind == "step":
        geom = spec.worldbody.add_geom()
        geom.name = "step"
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [0.25, params.extent[1] / 2, params.step_height / 2]
        geom.pos = [0.3, 0.0, params.step_height / 2]
        geom.rgba = [0.55, 0.45, 0.35, 1.0]
        geom.contype = contype
    else:
        names = ["slope"] if kind == "slope" else stair_names(params.stair_steps)
        assert params.climb_x_range is not None  # set with the kind (TerrainParams)
        boxes = _boxes(kind, params, params.climb_x_range[0])
        for k, (name, (size, pos, quat)) in enumerate(zip(names, boxes, strict=True)):
            geom = spec.worldbody.add_geom()
            geom.name = name
            geom.type = mujoco.mjtGeom.mjGEOM_BOX
            geom.size, geom.pos, geom.quat = size, pos, quat
            shade = 0.08 * (k % 2)
            geom.rgba = [0.55 - shade, 0.47 - shade, 0.36 - shade, 1.0]
            geom.contype = contype
        spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_MIDPHASE)


def _far_end(params: TerrainParams, front: float) -> float:
    """World x where a slope or the stairs' landing ends."""
    end = params.x_offset + params.extent[0] / 2
    return max(end, front + params.stair_steps * params.stair_depth + 0.5, front + 0.5)


def _boxes(kind: str, params: TerrainParams, front: float) -> list[tuple[list, list, list]]:
    """(half sizes, centre, quaternion) of the slope's box or of each stair box, near edge at
    world x ``front``; at height or angle 0 parked under the floor."""
    half_y = params.extent[1] / 2
    end = _far_end(params, front)
    if kind == "slope":
        theta = math.radians(params.slope_deg)
        length = (end - front) / math.cos(theta)
        size = [length / 2, half_y, SLOPE_THICKNESS / 2]
        if theta == 0.0:
            return [(size, [0.5 * (front + end), 0.0, _HIDDEN_TOP - size[2]], [1.0, 0, 0, 0])]
        # the box's x axis along the incline (a rotation about y by -theta), its top face's
        # near edge at (front, 0, 0)
        c, s = math.cos(theta), math.sin(theta)
        centre = [front + size[0] * c + size[2] * s, 0.0, size[0] * s - size[2] * c]
        return [(size, centre, [math.cos(theta / 2), 0.0, -math.sin(theta / 2), 0.0])]
    rise, depth, n = params.stair_height, params.stair_depth, params.stair_steps
    out = []
    for k in range(n):
        start = front + k * depth
        stop = start + depth if k < n - 1 else end
        top = (k + 1) * rise
        size = [(stop - start) / 2, half_y, max(top, 0.01) / 2]
        z = top - size[2] if rise > 0 else _HIDDEN_TOP - size[2]
        out.append((size, [0.5 * (start + stop), 0.0, z], [1.0, 0.0, 0.0, 0.0]))
    return out


def _set_box(model: mujoco.MjModel, gid: int, size, pos, quat) -> None:
    """Move and resize box geom ``gid`` in place, with its bounding volumes (broad phase)."""
    model.geom_size[gid] = size
    model.geom_pos[gid] = pos
    model.geom_quat[gid] = quat
    model.geom_rbound[gid] = float(np.linalg.norm(size))
    model.geom_aabb[gid] = [0.0, 0.0, 0.0, *size]
    model.geom_sameframe[gid] = mujoco.mjtSameFrame.mjSAMEFRAME_NONE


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
) -> str:
    """Redraw the terrain of ``kind`` in ``model`` (in place) from ``rng``, shaped by
    ``params`` (which may differ from those the model was built with: another
    ``terrain_level``); returns the episode's kind (``"mixed"``: the one it drew, uniformly
    from :data:`MIXED_KINDS`, first, the others parked flat). The draws do not depend on the
    heights: a seed gives the same kind, field, step position and near edge at every level."""
    if kind == "mixed":
        drawn = MIXED_KINDS[int(rng.integers(len(MIXED_KINDS)))]
        for each in MIXED_KINDS:
            if each != drawn:  # flat: the field at height 0, the boxes under the floor
                flat = at_level(params, each, 0.0)
                _park(model, each, flat)
        randomize_terrain(model, drawn, rng, params)
        return drawn
    if kind == "rough":
        hid = model.hfield("terrain").id
        nrow, ncol = model.hfield_nrow[hid], model.hfield_ncol[hid]
        adr = model.hfield_adr[hid]
        model.hfield_data[adr : adr + nrow * ncol] = rough_heights(rng, nrow, ncol).ravel()
        if model.hfield_size[hid, 2] != 2 * params.roughness:  # another level's heights
            model.hfield_size[hid, 2] = 2 * params.roughness
            model.geom_pos[model.geom("terrain").id, 2] = -params.roughness
            model.geom_pos[model.geom("floor").id, 2] = -params.roughness - 0.05
    elif kind == "step":
        gid = model.geom("step").id
        height = params.step_height * rng.uniform(0.5, 1.0)
        front = rng.uniform(*params.step_x_range)
        if height == 0.0:  # level 0: parked under the floor
            _park(model, "step", params)
            return "step"
        model.geom_size[gid, 2] = height / 2
        # the box starts at its front edge and runs 0.5 m forward
        model.geom_pos[gid] = [front + model.geom_size[gid, 0], 0.0, height / 2]
    elif kind in _CLIMBING:
        if params.climb_x_range is None:
            raise ValueError(f"terrain {kind!r} needs TerrainParams.climb_x_range")
        front = rng.uniform(*params.climb_x_range)
        names = ["slope"] if kind == "slope" else stair_names(params.stair_steps)
        for name, box in zip(names, _boxes(kind, params, front), strict=True):
            _set_box(model, model.geom(name).id, *box)
    return kind


def _park(model: mujoco.MjModel, kind: str, flat: TerrainParams) -> None:
    """Make ``kind`` flat ground without a draw (``flat`` at level 0): the rough field at
    height 0 (the floor stays its backstop), the step's and the climbs' boxes under the floor."""
    if kind == "rough":
        hid = model.hfield("terrain").id
        adr, n = model.hfield_adr[hid], model.hfield_nrow[hid] * model.hfield_ncol[hid]
        model.hfield_data[adr : adr + n] = 0.5
        model.hfield_size[hid, 2] = 0.0
        model.geom_pos[model.geom("terrain").id, 2] = 0.0
        model.geom_pos[model.geom("floor").id, 2] = -0.05
    elif kind == "step":
        gid = model.geom("step").id
        model.geom_size[gid, 2] = 0.005
        x = flat.step_x_range[0] + model.geom_size[gid, 0]
        model.geom_pos[gid] = [x, 0.0, _HIDDEN_TOP - model.geom_size[gid, 2]]
    else:
        names = ["slope"] if kind == "slope" else stair_names(flat.stair_steps)
        assert flat.climb_x_range is not None  # set with the kind (TerrainParams)
        front = flat.climb_x_range[0]
        for name, box in zip(names, _boxes(kind, flat, front), strict=True):
            _set_box(model, model.geom(name).id, *box)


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


def _box_top(model: mujoco.MjModel, gid: int, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The highest point of box geom ``gid`` (a world geom, any orientation) on the vertical
    line through each (x, y), NaN where the line misses it: the line's interval inside each of
    the box's three slabs, intersected."""
    size = model.geom_size[gid]
    flat_rot = np.empty(9)
    mujoco.mju_quat2Mat(flat_rot, model.geom_quat[gid])
    rot = flat_rot.reshape(3, 3)  # box axes (columns) in the world
    d = np.stack([x - model.geom_pos[gid, 0], y - model.geom_pos[gid, 1]], axis=-1)
    a = d @ rot[:2, :] - model.geom_pos[gid, 2] * rot[2, :]  # the line's z = 0 point, box frame
    b = rot[2, :]  # the box-frame direction of world +z
    lo = np.full(x.shape, -np.inf)
    hi = np.full(x.shape, np.inf)
    for i in range(3):
        if abs(b[i]) < 1e-12:  # the line is parallel to this slab
            outside = np.abs(a[..., i]) > size[i]
            lo = np.where(outside, np.inf, lo)
            continue
        z1, z2 = (-size[i] - a[..., i]) / b[i], (size[i] - a[..., i]) / b[i]
        lo = np.maximum(lo, np.minimum(z1, z2))
        hi = np.minimum(hi, np.maximum(z1, z2))
    return np.where(lo <= hi, hi, np.nan)


def terrain_height(model: mujoco.MjModel, x, y) -> np.ndarray:
    """Height (world z, m) of the ground under the world points (x, y) of ``model``: the
    highest of the ``floor`` plane, the ``step`` box's top where it covers the point, the
    ``terrain`` heightfield's surface where it does, and the ``slope`` box's or the stair
    boxes' top where they do, as :func:`add_terrain` builds them and
    :func:`randomize_terrain` redraws them (read from the model: the current draw).

    A pure function of the model's geometry and the point (nothing is written, no ``MjData``
    is needed): where a ray cast straight down from above meets the terrain (``mj_ray``,
    tests/test_terrain_height.py, tests/test_terrain_menu.py). Arrays broadcast; the result is
    a float64 array (0-d for scalars). Flat ground is exactly the floor's z (0.0 in the envs).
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
    boxes = [mujoco.mj_name2id(model, geom, "slope")]
    k = 0
    while (gid := mujoco.mj_name2id(model, geom, f"stair_{k}")) >= 0:
        boxes.append(gid)
        k += 1
    for gid in boxes:
        if gid >= 0:
            height = np.fmax(height, _box_top(model, gid, x, y))
    return height
