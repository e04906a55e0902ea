"""Physical parameters of the robot, as data, in one place.

Source of the leg numbers: Gal, Ciocirlan, Vladareanu, "The Hybrid Position/Force Walking Robot
Control Using Extenics Theory and Neutrosophic Logic Decision", Sensors 22(10):3663, 2022,
Table 1 (lengths l_i, centre-of-mass distances r_i, masses m_i) and Section 2 (each segment is an
aluminium bar with a 3 cm x 3 cm cross-section).

The paper gives no numbers for the hexapod body; :class:`BodyParams` documents what we chose and
why. Everything that builds a model (the MJCF loader), a controller or a test reads these classes;
nothing else hard-codes a length or a mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

__all__ = [
    "GRAVITY",
    "GROUND_Z",
    "BodyParams",
    "ContactParams",
    "LegParams",
    "segment_inertia",
]

GRAVITY = 9.81  # m/s^2, the paper's and MuJoCo's default magnitude
GROUND_Z = 1.1  # m, depth of the ground below joint 1 in the paper frame (Sec. 6: foot height)


def segment_inertia(mass: float, length: float, width: float, height: float) -> np.ndarray:
    """Principal moments of a uniform bar about its centre of mass, shape (3,).

    Order (I_x, I_y, I_z) in the segment frame: x along the bar's width w, y along its height h
    (parallel to the joint 2/3 axes), z along its length l. So ``I_z`` is the axial moment
    ``m (w^2 + h^2) / 12``, ``I_y`` the hinge moment ``m (l^2 + w^2) / 12`` and ``I_x`` the
    out-of-plane moment ``m (l^2 + h^2) / 12``.
    """
    return np.array(
        [
            mass * (length**2 + height**2) / 12.0,
            mass * (length**2 + width**2) / 12.0,
            mass * (width**2 + height**2) / 12.0,
        ]
    )


@dataclass(frozen=True)
class LegParams:
    """Geometry and mass of one 3-DOF leg; defaults are the paper's Table 1.

    Segment 1 (coxa) hangs along the joint-1 axis, segments 2 (femur) and 3 (tibia) turn about
    parallel horizontal axes. Lengths in m, masses in kg. ``r_i`` is the distance from segment
    i's proximal joint to its centre of mass (Table 1 puts it at the middle, ``l_i / 2``).
    """

    l1: float = 0.10  # m, Table 1
    l2: float = 0.50  # m, Table 1
    l3: float = 0.70  # m, Table 1
    r1: float = 0.05  # m, Table 1
    r2: float = 0.25  # m, Table 1
    r3: float = 0.35  # m, Table 1
    m1: float = 0.25  # kg, Table 1
    m2: float = 1.25  # kg, Table 1
    m3: float = 1.76  # kg, Table 1
    width: float = 0.03  # m, bar width w_i (Sec. 2: 3 cm), along the segment x axis
    height: float = 0.03  # m, bar height h_i (Sec. 2: 3 cm), along the joint 2/3 axes
    foot_radius: float = 0.02  # m, massless contact sphere centred on the foot point (our choice)

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ValueError(f"LegParams.{f.name} must be a finite number > 0, got {value!r}")
        for i in (1, 2, 3):
            r, length = getattr(self, f"r{i}"), getattr(self, f"l{i}")
            if r > length:
                raise ValueError(
                    f"LegParams.r{i}={r} puts the centre of mass beyond the segment (l{i}={length})"
                )

    @property
    def lengths(self) -> np.ndarray:
        """(l1, l2, l3) in m."""
        return np.array([self.l1, self.l2, self.l3])

    @property
    def com_distances(self) -> np.ndarray:
        """(r1, r2, r3) in m."""
        return np.array([self.r1, self.r2, self.r3])

    @property
    def masses(self) -> np.ndarray:
        """(m1, m2, m3) in kg."""
        return np.array([self.m1, self.m2, self.m3])

    @property
    def total_mass(self) -> float:
        return self.m1 + self.m2 + self.m3

    @property
    def reach(self) -> tuple[float, float]:
        """(min, max) distance from joint 2 to the foot point, in m."""
        return abs(self.l2 - self.l3), self.l2 + self.l3

    def inertia(self, segment: int) -> np.ndarray:
        """Principal moments (I_x, I_y, I_z) of segment 1, 2 or 3 about its CoM, see
        :func:`segment_inertia`."""
        if segment not in (1, 2, 3):
            raise ValueError(f"segment must be 1, 2 or 3, got {segment!r}")
        return segment_inertia(
            getattr(self, f"m{segment}"), getattr(self, f"l{segment}"), self.width, self.height
        )

    def scaled(self, mass_scale: float = 1.0) -> LegParams:
        """A copy with every segment mass multiplied by ``mass_scale`` (domain randomisation)."""
        return LegParams(
            **{
                **{f.name: getattr(self, f.name) for f in fields(self)},
                "m1": self.m1 * mass_scale,
                "m2": self.m2 * mass_scale,
                "m3": self.m3 * mass_scale,
            }
        )


@dataclass(frozen=True)
class ContactParams:
    """Foot-ground contact, the paper's spring-damper F = -(k x + c xdot) (Eq. 12).

    MuJoCo's contact is a soft constraint. With ``solref = (-k, -c)`` (the "direct" form) the
    constraint's reference acceleration is ``a_ref = -k x - c xdot``: Eq. 12 written per unit of
    the contact's effective mass, so ``stiffness`` is in N/m per kg (1/s^2) and ``damping`` in
    N s/m per kg (1/s). ``impedance`` is MuJoCo's ``solimp`` d (0 < d < 1, constant here): the
    contact follows ``x'' = (1 - d) a0 - k x - c x'`` (a0: the acceleration the load alone would
    give), so at rest a load F compresses it by ``x = (1 - d) F / (m_eff k)``, reached in about
    ``c / k`` when overdamped (tests/test_physics_integrity.py: a ball of known mass). The
    defaults give a stiff, critically damped foot pad (natural period 2 pi / sqrt(k) = 89 ms,
    far above the 1 ms step). The envs accept k in [100, 1e6] (`hexapod_env.scenario`).
    """

    stiffness: float = 5000.0  # 1/s^2 (N/m per kg of effective mass)
    damping: float = 141.0  # 1/s, 2 sqrt(k): critically damped
    impedance: float = 0.95  # MuJoCo solimp d, dimensionless
    friction: float = 1.0  # sliding friction coefficient (rubber foot on concrete)

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "friction"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"ContactParams.{name} must be finite and > 0, got {value!r}")
        if not 0.0 < self.impedance < 1.0:
            raise ValueError(f"ContactParams.impedance must be in (0, 1), got {self.impedance!r}")

    @property
    def solref(self) -> tuple[float, float]:
        """MuJoCo ``solref`` in the direct (negative) form."""
        return (-self.stiffness, -self.damping)

    @property
    def solimp(self) -> tuple[float, float, float, float, float]:
        """MuJoCo ``solimp`` with a constant impedance."""
        return (self.impedance, self.impedance, 0.001, 0.5, 2.0)


@dataclass(frozen=True)
class BodyParams:
    """The hexapod body: three modules, each a "bipedal robot" carrying a left and a right leg.

    The paper (Sec. 2, Fig. 1a) describes the platform as three linked modules but gives no
    dimensions. Our choice, scaled to Table 1's legs:

    * module plate 0.50 m long (x) by 0.50 m wide (y) by 0.06 m thick, 4.0 kg: an aluminium frame
      of about the mass of one leg pair's upper segments; the body (12 kg) then weighs about 60 %
      of the six legs (19.6 kg), typical of hexapods with heavy legs;
    * modules in a row along x, 0.55 m centre to centre, so feet 0.55 m apart never collide with
      a 0.30 m step;
    * hips (joint 1) at the plate's side edges, y = +-0.25 m, on its underside; with q1 = 0 each
      leg works in its own vertical x-z plane, as in the paper's single-leg experiment.
    """

    module_length: float = 0.50  # m, along x
    module_width: float = 0.50  # m, along y
    module_thickness: float = 0.06  # m
    module_mass: float = 4.0  # kg
    module_spacing: float = 0.55  # m, centre to centre along x
    hip_lateral: float = 0.25  # m, |y| of joint 1 from the module centre
    modules: tuple[str, ...] = field(default=("front", "middle", "rear"))

    def __post_init__(self) -> None:
        for name in (
            "module_length",
            "module_width",
            "module_thickness",
            "module_mass",
            "module_spacing",
            "hip_lateral",
        ):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"BodyParams.{name} must be finite and > 0, got {value!r}")
        if self.module_spacing < self.module_length:
            raise ValueError("BodyParams.module_spacing must be >= module_length (modules overlap)")

    @property
    def total_mass(self) -> float:
        return self.module_mass * len(self.modules)

    def module_x(self) -> np.ndarray:
        """x of each module centre in the body frame, front first, in m."""
        n = len(self.modules)
        return (np.arange(n)[::-1] - (n - 1) / 2.0) * self.module_spacing
