"""The paper's hybrid position/force controller: sensors -> DSmT -> law -> torque (Fig. 4).

One :class:`HybridController` drives one leg or a batch of legs. Every control tick it

1. maps the foot force and proximity readings to beliefs and fuses them (Sec. 4, DSmT, rule
   ``dsm_classic``, ``pcr5`` or ``dempster``), then applies the Table 4 decision (largest mass
   wins; uncertainty keeps the current law; a contradiction switches to dynamic after it has
   lasted ``contradiction_delay``; the reference's homing phase is the "stable state" input and
   forces the kinematic law);
2. turns the decision into a law with the offline Extenics stage (Sec. 3): evidence of support
   (D) selects the law Extenics chose for the support phase, evidence of swing (C) the one it
   chose for swing, computed by :func:`hexapod_env.decision.extenics.decide` (R2 dynamic for
   support, R1 kinematic for swing, with the paper's matter elements);
3. runs the selected law (:mod:`~hexapod_env.controllers.kinematic`,
   :mod:`~hexapod_env.controllers.sliding_mode`), both of which output joint torque.

Variants:

* ``"paper"``: hard switch, as in the paper. Only the active law runs; a law that takes over
  starts from a reset state. This reproduces the error spikes at switches the paper reports.
* ``"improved"``: what the paper leaves to future work. Bumpless transfer: a kinematic law that
  takes over sets its speed integrator so its torque equals the torque being applied
  (back-calculation: it inherits the gravity load the dynamic law was carrying); a dynamic law
  that takes over keeps the integral it had when it last ran; any remaining torque jump is
  absorbed by an offset that decays with time constant ``blend_time``. The kinematic law gets
  the reference's joint speed as feed-forward (``speed_feed_forward``, which can give it to
  ``paper`` too, or take it from ``improved``), the dynamic law the torque ``J^T (0, 0, F)`` that
  carries the measured foot force F (a payload), and a newly selected law is held for at least
  ``min_dwell`` (a debounce: a proximity reading hovering at its threshold, as when a smooth
  reference lands the foot slowly, would otherwise flip the decision back and forth). The
  smooth reference shape is chosen by the caller (:class:`hexapod_env.reference.GaitParams`).

Forced law: ``law="kinematic"`` or ``"dynamic"`` runs that law at every tick instead of the
decided one (for comparing the laws alone; ``"decide"``, the default, is the hybrid);
``law="threshold"`` runs the dynamic law while the measured foot force exceeds the force
profile's threshold X and the kinematic law otherwise (the "simple control switch" of the
paper's Sec. 4, with the same integrator handling). The
decision still runs and is reported (:attr:`HybridController.law`, ``state[:, S_LAW]``); the
applied law is ``state[:, S_BLEND]``. A forced law gets the ``improved`` variant's integrator
handling whatever ``variant`` says (see docs/controller.md, "Forced law"); its feed-forwards
follow ``variant``. ``blend`` and ``torque`` commands override it, ``gain_scale`` and
``residual`` act on top.

Commands (what the env's action modes use): a continuous ``blend`` w in [0, 1] replaces the
decision (tau = (1 - w) tau_kin + w tau_dyn), ``residual`` adds torque, ``gain_scale``
multiplies the gains, ``torque`` bypasses both laws (the decision still runs, for
observations). Torques are clipped to the motor limits.

Dynamic model: ``model="correct"`` (the default) builds f_hat from :mod:`hexapod_env.dynamics`,
equal to MuJoCo's; ``"printed"`` from the paper's printed Eq. 21-26 with their errors
(:mod:`hexapod_env.paper_printed_model`), ``"printed_gravity"`` only its G
(:data:`~hexapod_env.controllers.sliding_mode.MODELS`). A printed model runs on the
``"python"`` backend only (the compiled tick carries the correct model).

Two backends compute exactly the same thing: ``"numba"`` (compiled, the default and what the
envs use, :mod:`hexapod_env.compiled.controller_tick`) and ``"python"`` (or its synonym ``"numpy"``:
this module's readable composition of the laws and the decision modules, the reference the
compiled one is tested against; the simulation and the envs use the same two names).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hexapod_env import layout
from hexapod_env.compiled.controller_tick import (
    FORCED_THRESHOLD,
    LAWS,
    MODE_BLEND,
    MODE_DECIDE,
    MODE_TORQUE,
    controller_tick,
    make_config,
    reset_state,
)
from hexapod_env.controllers.gains import GAIN_NAMES, ControllerGains
from hexapod_env.controllers.kinematic import KinematicLaw
from hexapod_env.controllers.sliding_mode import MODELS, SlidingModeLaw
from hexapod_env.decision import extenics
from hexapod_env.decision.dsmt import RULES, combine
from hexapod_env.decision.neutrosophic import (
    FORCE_PROFILE,
    PROXIMITY_PROFILE,
    Law,
    SensorBeliefProfile,
    decide,
    sensor_belief,
)
from hexapod_env.kinematics import jacobian
from hexapod_env.readouts import default_torque_limit
from hexapod_env.reference import Phase
from hexapod_env.robot import LegParams

__all__ = [
    "BACKENDS",
    "FEED_FORWARDS",
    "LAWS",
    "VARIANTS",
    "HybridController",
    "JointReference",
    "canonical_backend",
    "extenics_law_map",
]

VARIANTS = ("paper", "improved")
# the load the dynamic law feeds forward as J^T (0, 0, F): index = controller_tick.FEED_FORWARD_*
FEED_FORWARDS = ("none", "measured", "plan")
# "numba": the compiled tick; "python" and "numpy" (synonyms): this module's numpy reference
# (the simulation's and the envs' "python" backend runs it in the Python loop)
BACKENDS = ("numba", "python", "numpy")


def canonical_backend(backend: str) -> str:
    """``"numba"`` or ``"python"`` for a name of :data:`BACKENDS` (``"numpy"`` is
    ``"python"``); anything else raises ``ValueError`` naming the allowed names."""
    if backend not in BACKENDS:
        raise ValueError(
            f"backend must be one of {BACKENDS} ('python' and 'numpy' are the same: the "
            f"reference), got {backend!r}"
        )
    return "python" if backend == "numpy" else backend


_LAW_BY_OBJECT = {"Kinematic control": Law.KINEMATIC, "Dynamic control": Law.DYNAMIC}


def extenics_law_map(decision: extenics.ExtenicsDecision | None = None) -> tuple[Law, Law]:
    """(law for support evidence D, law for swing evidence C) from an Extenics decision.

    Default: :func:`hexapod_env.decision.extenics.decide` on the paper's R1, R2.
    """
    decision = decision if decision is not None else extenics.decide()
    try:
        return _LAW_BY_OBJECT[decision.choice["support"]], _LAW_BY_OBJECT[decision.choice["swing"]]
    except KeyError as exc:
        raise ValueError(
            f"the Extenics decision must choose among {sorted(_LAW_BY_OBJECT)} for the phases "
            f"'support' and 'swing', got {decision.choice}"
        ) from exc


@dataclass(frozen=True)
class JointReference:
    """One tick of reference for n legs: foot position (m), joint reference q, q', q'' and the
    ground-truth phase (:class:`~hexapod_env.reference.Phase`), arrays (n, 3) / (n,)."""

    position: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_rows(cls, rows: np.ndarray) -> JointReference:
        """From reference-table rows (n, layout.REF_SIZE), see ``layout.R_*``."""
        return cls(
            position=rows[:, layout.R_POS : layout.R_POS + 3],
            q=rows[:, layout.R_Q : layout.R_Q + 3],
            qd=rows[:, layout.R_QD : layout.R_QD + 3],
            qdd=rows[:, layout.R_QDD : layout.R_QDD + 3],
            phase=rows[:, layout.R_PHASE],
        )


def _check_feed_forward(feed_forward) -> None:
    if feed_forward not in FEED_FORWARDS:
        raise ValueError(f"feed_forward must be one of {FEED_FORWARDS}, got {feed_forward!r}")


def _vector(value, n: int, name: str, width: int | None = None) -> np.ndarray:
    shape = (n,) if width is None else (n, width)
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        try:
            arr = np.broadcast_to(arr, shape)
        except ValueError:
            raise ValueError(f"{name} must have shape {shape}, got {arr.shape}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} contains NaN or inf")
    return np.ascontiguousarray(arr, dtype=float)


class HybridController:
    """The hybrid controller for ``n_legs`` legs; see the module docstring.

    Args:
        params: nominal leg parameters (the model f_hat uses).
        gains: nominal gains of both laws.
        variant: ``"paper"`` or ``"improved"``.
        rule: DSmT combination rule, one of :data:`hexapod_env.decision.dsmt.RULES`.
        n_legs: legs driven by this controller.
        dt: control tick, s (the env ticks at the 1 kHz physics rate).
        torque_limit: motor limits (coxa, femur, tibia), N m; default: the leg's MJCF motors
            (:func:`hexapod_env.readouts.default_torque_limit`).
        force_profile, proximity_profile: sensor-reading -> belief maps (Fig. 3, Table 2).
        contradiction_delay: how long a contradiction must last before the switch to the
            dynamic law, s.
        blend_time: decay time constant of the bumpless-transfer offset (``improved``), s.
        min_dwell: minimum time a newly selected law is kept, s (debounces the decision when a
            sensor hovers at its threshold); default 0.1 s for ``improved``, 0 for ``paper``.
        law_map: (law for support, law for swing); default from :func:`extenics_law_map`.
        backend: ``"numba"`` (compiled) or ``"numpy"`` (reference; ``"python"`` is a synonym,
            stored as ``"python"``).
        law: ``"decide"`` (the decision picks the law, the hybrid), ``"kinematic"`` or
            ``"dynamic"`` (that law at every tick, the decision only reported), or
            ``"threshold"`` (the dynamic law while the measured foot force exceeds the force
            profile's threshold X, the kinematic law otherwise: the simple trigger of the
            paper's Sec. 4); stored as :attr:`forced_law` (the :attr:`law` property is the
            decided law).
        feed_forward: the load F fed forward as the torque ``J^T (0, 0, F)``: ``"none"``,
            ``"measured"`` (the foot force sensor's reading, inside the dynamic law) or
            ``"plan"`` (the planned load, :meth:`tick`'s ``load``: in the simulation the
            reference row's ``R_LOAD``, written by the hexapod's body layer; added to the output
            of whichever law runs, since a support leg must carry its share under the kinematic
            law too: measured on the hexapod, docs/hexapod_walking.md); None (default): the
            variant's, ``"measured"`` for ``improved``, ``"none"`` for ``paper``.
        model: the H, C, G of the dynamic law's f_hat, a name of
            :data:`~hexapod_env.controllers.sliding_mode.MODELS`: ``"correct"`` (default),
            ``"printed"`` (the paper's printed Eq. 21-26) or ``"printed_gravity"`` (only its G);
            anything but ``"correct"`` needs ``backend="python"``.
        speed_feed_forward: whether the kinematic law adds the reference's joint speed to its
            speed reference (Fig. 6's speed loop then only corrects the error, instead of its
            position PI building the speed up, which makes the foot lag a moving reference: the
            ``paper`` legs' feet by 26-39 mm in mid-swing, landing 60-150 ms late); None
            (default): the variant's, on for ``improved``, off for ``paper``.

    State lives in :attr:`state`, an array (n_legs, layout.STATE_SIZE) whose columns are named
    by the ``layout.S_*`` constants; :meth:`reset` zeroes it. :attr:`diagnostics` holds the
    fused masses, decided law and applied blend of the last tick.
    """

    def __init__(
        self,
        params: LegParams = LegParams(),
        gains: ControllerGains = ControllerGains(),
        variant: str = "paper",
        rule: str = "dsm_classic",
        n_legs: int = 1,
        dt: float = 0.001,
        torque_limit=None,
        force_profile: SensorBeliefProfile = FORCE_PROFILE,
        proximity_profile: SensorBeliefProfile = PROXIMITY_PROFILE,
        contradiction_delay: float = 0.02,
        blend_time: float = 0.05,
        min_dwell: float | None = None,
        law_map: tuple[Law, Law] | None = None,
        backend: str = "numba",
        law: str = "decide",
        feed_forward: str | None = None,
        model: str = "correct",
        speed_feed_forward: bool | None = None,
    ):
        if law not in LAWS:
            raise ValueError(f"law must be one of {LAWS}, got {law!r}")
        if variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {variant!r}")
        if rule not in RULES:
            raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
        backend = canonical_backend(backend)
        if model not in MODELS:
            raise ValueError(f"model must be one of {tuple(MODELS)}, got {model!r}")
        if model != "correct" and backend != "python":
            raise ValueError(
                f"model={model!r} runs on backend='python' only (the numpy laws); the compiled "
                "tick carries the correct model"
            )
        if not (isinstance(n_legs, (int, np.integer)) and n_legs >= 1):
            raise ValueError(f"n_legs must be a positive int, got {n_legs!r}")
        for name, value in (("dt", dt), ("blend_time", blend_time)):
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be finite and > 0, got {value!r}")
        if not (math.isfinite(contradiction_delay) and contradiction_delay >= 0):
            raise ValueError(f"contradiction_delay must be >= 0, got {contradiction_delay!r}")
        if rule == "dempster" and min(force_profile.masses[2], proximity_profile.masses[2]) <= 0:
            raise ValueError(
                "rule='dempster' needs sensor profiles with an uncertain mass p_U > 0: "
                "otherwise the two sensors can be in total conflict, where it is undefined"
            )
        self.params = params
        self.gains = gains
        self.variant = variant
        self.rule = rule
        self.n_legs = int(n_legs)
        self.dt = float(dt)
        if torque_limit is None:
            torque_limit = default_torque_limit()
        self.torque_limit = _vector(torque_limit, 3, "torque_limit")
        self.force_profile = force_profile
        self.proximity_profile = proximity_profile
        self.contradiction_delay = float(contradiction_delay)
        self.blend_time = float(blend_time)
        if min_dwell is None:
            min_dwell = 0.1 if variant == "improved" else 0.0
        if not (math.isfinite(min_dwell) and min_dwell >= 0):
            raise ValueError(f"min_dwell must be >= 0, got {min_dwell!r}")
        self.min_dwell = float(min_dwell)
        self.law_map = law_map if law_map is not None else extenics_law_map()
        self.backend = backend
        self.model = model
        self.forced_law = law
        self._forced = LAWS.index(law) - 1  # -1 decide, 0 kinematic, 1 dynamic
        if speed_feed_forward is None:
            speed_feed_forward = variant == "improved"
        if not isinstance(speed_feed_forward, (bool, np.bool_)):
            raise ValueError(
                f"speed_feed_forward must be a bool or None, got {speed_feed_forward!r}"
            )
        self.speed_feed_forward = bool(speed_feed_forward)
        if feed_forward is None:
            feed_forward = "measured" if variant == "improved" else "none"
        _check_feed_forward(feed_forward)
        self.feed_forward = feed_forward
        self._config_kwargs = dict(
            torque_limit=self.torque_limit,
            dt=self.dt,
            speed_limit=gains.kinematic.speed_limit,
            sdot_filter=gains.sliding.sdot_filter,
            contradiction_delay=self.contradiction_delay,
            blend_time=self.blend_time,
            improved=variant == "improved",
            rule=RULES.index(rule),
            law_map=self.law_map,
            force_profile=force_profile,
            proximity_profile=proximity_profile,
            min_dwell=self.min_dwell,
            forced_law=self._forced,
            feed_forward=FEED_FORWARDS.index(feed_forward),
            speed_feed_forward=self.speed_feed_forward,
        )
        self.config = make_config(params=params, **self._config_kwargs)
        self.nominal_gains = gains.as_array()  # (len(GAIN_NAMES), 3)
        self._nominal_per_leg = np.ascontiguousarray(
            np.broadcast_to(self.nominal_gains, (self.n_legs, *self.nominal_gains.shape))
        )
        self.state = np.zeros((self.n_legs, layout.STATE_SIZE))
        self._work = np.empty(layout.WORK_SIZE)
        self._kinematic = KinematicLaw(params, gains.kinematic, self.torque_limit, self.n_legs)
        self._sliding = SlidingModeLaw(
            params, gains.sliding, self.torque_limit, self.n_legs, model=model
        )
        self.reset()

    def set_params(self, params: LegParams) -> None:
        """Replace the leg model the controller uses (f_hat, the Jacobian, FK), in place.

        For per-episode model error (:mod:`hexapod_env.realism`): the compiled tick reads the
        model from :attr:`config`, which is rewritten, so nothing recompiles. The state is kept;
        call :meth:`reset` (the simulation's reset does) to start an episode.
        """
        if not isinstance(params, LegParams):
            raise TypeError(f"params must be a LegParams, got {type(params).__name__}")
        self.config[:] = make_config(params=params, **self._config_kwargs)
        self.params = params
        self._kinematic.params = params
        self._sliding.params = params

    def set_feed_forward(self, feed_forward: str) -> None:
        """Change the dynamic law's load feed-forward (see the ``feed_forward`` argument), in
        place (the compiled tick reads it from :attr:`config`)."""
        _check_feed_forward(feed_forward)
        self._config_kwargs["feed_forward"] = FEED_FORWARDS.index(feed_forward)
        self.config[layout.C_FEED_FORWARD] = FEED_FORWARDS.index(feed_forward)
        self.feed_forward = feed_forward

    # --- state ---------------------------------------------------------------------------------
    def reset(self) -> None:
        """Zero every integrator and filter, decide kinematic, forget the last torque."""
        reset_state(self.state)
        self._kinematic.reset()
        self._sliding.reset()

    @property
    def law(self) -> np.ndarray:
        """Law decided at the last tick for each leg (:class:`Law` values), (n_legs,); with a
        forced law it is what the decision would pick, not the applied law (``blend``)."""
        return self.state[:, layout.S_LAW].astype(int)

    @property
    def diagnostics(self) -> dict[str, np.ndarray]:
        """Fused masses (D, C, D u C, D n C), decided law, applied blend, switch count."""
        s = self.state
        return {
            "masses": s[:, layout.S_MASSES : layout.S_MASSES + 4].copy(),
            "law": s[:, layout.S_LAW].astype(int),
            "blend": s[:, layout.S_BLEND].copy(),
            "switches": s[:, layout.S_SWITCHES].astype(int),
        }

    def effective_gains(self, gain_scale=None, check: bool = True) -> np.ndarray:
        """Per-leg gains (n_legs, len(GAIN_NAMES), 3): nominal times ``gain_scale`` (n_legs, 9).

        The result must not be modified. ``check=False`` skips validating ``gain_scale`` (for
        callers that built it themselves from checked actions, once per agent step).
        """
        if gain_scale is None:
            return self._nominal_per_leg
        if not check:
            return self._nominal_per_leg * gain_scale[:, :, None]
        scale = _vector(gain_scale, self.n_legs, "gain_scale", len(GAIN_NAMES))
        if np.any(scale <= 0):
            raise ValueError("gain_scale must be > 0")
        return self._nominal_per_leg * scale[:, :, None]

    # --- the tick ------------------------------------------------------------------------------
    def tick(
        self,
        q,
        qd,
        force,
        gap,
        reference: JointReference,
        *,
        blend=None,
        residual=None,
        gain_scale=None,
        torque=None,
        load=None,
    ) -> np.ndarray:
        """One control tick; returns the joint torques (n_legs, 3), N m.

        Args:
            q, qd: measured joint angles (rad) and speeds (rad/s), (n_legs, 3).
            force: foot force sensor readings, N, (n_legs,).
            gap: foot proximity readings (foot-ground gap), m, (n_legs,).
            reference: the reference at this tick.
            blend: optional (n_legs,) weight of the dynamic law in [0, 1], replacing the
                decision.
            residual: optional (n_legs, 3) torque added to the controller's output.
            gain_scale: optional (n_legs, 9) factors on the gains (order ``GAIN_NAMES``).
            torque: optional (n_legs, 3) torque applied instead of the laws' output.
            load: optional (n_legs,) planned vertical foot force, N: what the dynamic law feeds
                forward with ``feed_forward="plan"`` (None: 0; the reference row's ``R_LOAD``).
        """
        n = self.n_legs
        q = _vector(q, n, "q", 3)
        qd = _vector(qd, n, "qd", 3)
        force = np.asarray(force, dtype=float).reshape(n)
        gap = np.asarray(gap, dtype=float).reshape(n)
        ref = np.zeros((n, layout.REF_SIZE))
        ref[:, layout.R_POS : layout.R_POS + 3] = reference.position
        ref[:, layout.R_Q : layout.R_Q + 3] = reference.q
        ref[:, layout.R_QD : layout.R_QD + 3] = reference.qd
        ref[:, layout.R_QDD : layout.R_QDD + 3] = reference.qdd
        ref[:, layout.R_PHASE] = reference.phase
        if load is not None:
            ref[:, layout.R_LOAD] = _vector(load, n, "load")
        mode = MODE_DECIDE
        command = np.zeros((n, 3))
        blend_arr = np.zeros(n)
        if torque is not None:
            mode = MODE_TORQUE
            command = _vector(torque, n, "torque", 3)
        elif blend is not None:
            mode = MODE_BLEND
            blend_arr = np.clip(_vector(blend, n, "blend"), 0.0, 1.0)
        if residual is not None:
            command = command + _vector(residual, n, "residual", 3)
        gains = self.effective_gains(gain_scale)
        tau = np.empty((n, 3))
        self.tick_arrays(q, qd, force, gap, ref, mode, blend_arr, command, gains, tau)
        return tau

    def tick_arrays(self, q, qd, force, gap, ref, mode, blend, command, gains, tau) -> None:
        """One tick on the loop's own arrays, unchecked, in this controller's backend: what
        :meth:`tick` runs once it has packed its arguments, and what the simulation's Python
        loop calls (the compiled loop calls the compiled tick itself).

        Args:
            q, qd, force, gap: the readings, (n_legs, 3), (n_legs, 3), (n_legs,), (n_legs,).
            ref: reference rows (n_legs, layout.REF_SIZE).
            mode: ``MODE_DECIDE``, ``MODE_BLEND`` or ``MODE_TORQUE``
                (:mod:`hexapod_env.compiled.controller_tick`).
            blend: (n_legs,) dynamic-law weights in [0, 1] (read in ``MODE_BLEND``).
            command: (n_legs, 3) the residual torque, or in ``MODE_TORQUE`` the torque.
            gains: (n_legs, 9, 3) effective gains (:meth:`effective_gains`).
            tau: (n_legs, 3) output, the joint torques, N m.
        """
        if self.backend == "numba":
            controller_tick(
                self.config,
                gains,
                self.state,
                q,
                qd,
                force,
                gap,
                ref,
                mode,
                blend,
                command,
                tau,
                self._work,
            )
        else:
            self._reference_tick(q, qd, force, gap, ref, mode, blend, command, gains, tau)

    # --- reference implementation ----------------------------------------------------------------
    def _reference_tick(self, q, qd, force, gap, ref, mode, blend, command, gains, tau) -> None:
        """Numpy reference of :func:`hexapod_env.compiled.controller_tick.controller_tick`,
        built from the readable modules."""
        s = self.state
        dt = self.dt
        law_support, law_swing = self.law_map
        # 1-2: beliefs, fusion, Table 4 decision, Extenics mapping
        for i in range(self.n_legs):
            m1 = sensor_belief(force[i], self.force_profile)
            m2 = sensor_belief(gap[i], self.proximity_profile)
            fused = combine(m1, m2, self.rule)
            evidence, timer = decide(
                fused,
                Law(int(s[i, layout.S_EVIDENCE])),
                s[i, layout.S_TIMER],
                dt,
                bool(ref[i, layout.R_PHASE] == Phase.HOMING),
                self.contradiction_delay,
            )
            s[i, layout.S_EVIDENCE] = evidence
            s[i, layout.S_TIMER] = timer
            s[i, layout.S_MASSES : layout.S_MASSES + 4] = fused.as_tuple()
            homing = ref[i, layout.R_PHASE] == Phase.HOMING
            if homing:
                law = Law.KINEMATIC
            else:
                law = law_support if evidence == Law.DYNAMIC else law_swing
            # improved: hold a newly selected law for min_dwell (debounce near thresholds)
            s[i, layout.S_SINCE] += dt
            held = s[i, layout.S_SINCE] < self.min_dwell - 1e-12
            if law != s[i, layout.S_LAW] and (homing or not held):
                s[i, layout.S_LAW] = law
                s[i, layout.S_SINCE] = 0.0
        if mode == MODE_TORQUE:
            out = np.clip(command, -self.torque_limit, self.torque_limit)
            tau[:] = out
            s[:, layout.S_BLEND] = np.nan
            s[:, layout.S_TAU_PREV : layout.S_TAU_PREV + 3] = out
            return
        if mode == MODE_BLEND:
            w = blend
        elif self._forced == FORCED_THRESHOLD:
            w = (force > self.force_profile.threshold) * 1.0
        elif self._forced >= 0:
            w = np.full(self.n_legs, float(self._forced))
        else:
            w = (s[:, layout.S_LAW] == Law.DYNAMIC) * 1.0
        w_prev = s[:, layout.S_BLEND]
        had_prev = ~np.isnan(w_prev)
        kin_on, dyn_on = w < 1.0, w > 0.0
        kin_new = kin_on & ~(had_prev & (w_prev < 1.0))
        dyn_new = dyn_on & ~(had_prev & (w_prev > 0.0))
        improved = self.variant == "improved"
        bumpless = improved or self._forced >= 0  # a forced law: improved integrator handling
        self._sync_laws_from_state()
        if not bumpless:  # paper: a law that takes over starts from scratch
            self._kinematic.reset(kin_new)
            self._sliding.reset(dyn_new)
        scale = gains / self.nominal_gains[None]
        p_ref = ref[:, layout.R_POS : layout.R_POS + 3]
        q_ref = ref[:, layout.R_Q : layout.R_Q + 3]
        qd_ref = ref[:, layout.R_QD : layout.R_QD + 3]
        qdd_ref = ref[:, layout.R_QDD : layout.R_QDD + 3]
        # improved: a kinematic law taking over matches the torque being applied (its speed
        # integrator holds what the other law was giving, e.g. gravity); see the compiled tick
        track = (kin_new & had_prev & (w == 0.0)) if bumpless else None
        tau_kin = self._kinematic.step(
            q,
            qd,
            p_ref,
            dt,
            w_ff=qd_ref if self.speed_feed_forward else None,
            scale=scale[:, 0:4, 0],
            update=kin_on,
            track=track,
            target=s[:, layout.S_TAU_PREV : layout.S_TAU_PREV + 3],
        )
        tau_dyn = self._sliding.step(
            q,
            qd,
            q_ref,
            qd_ref,
            qdd_ref,
            dt,
            scale=scale[:, 4:9, 0],
            update=dyn_on,
            foot_force=force if self.feed_forward == "measured" else None,
        )
        tau_law = (1.0 - w)[:, None] * np.where(kin_on[:, None], tau_kin, 0.0) + w[
            :, None
        ] * np.where(dyn_on[:, None], tau_dyn, 0.0)
        if self.feed_forward == "plan":  # the planned load, whichever law runs
            tau_law = tau_law + jacobian(q, self.params)[:, 2, :] * ref[:, layout.R_LOAD, None]
        offset = s[:, layout.S_OFFSET : layout.S_OFFSET + 3]
        if bumpless:
            takeover = (kin_new | dyn_new) & had_prev
            offset[takeover] = (
                s[takeover, layout.S_TAU_PREV : layout.S_TAU_PREV + 3] - tau_law[takeover]
            )
        out = np.clip(tau_law + offset + command, -self.torque_limit, self.torque_limit)
        offset *= math.exp(-dt / self.blend_time)
        switched = had_prev & ((w > 0.5) != (w_prev > 0.5))
        s[:, layout.S_SWITCHES] += switched
        s[:, layout.S_BLEND] = w
        s[:, layout.S_TAU_PREV : layout.S_TAU_PREV + 3] = out
        self._sync_state_from_laws()
        tau[:] = out

    def _sync_laws_from_state(self) -> None:
        s = self.state
        self._kinematic.position_integral = s[:, layout.S_KIN_POS : layout.S_KIN_POS + 3].copy()
        self._kinematic.speed_integral = s[:, layout.S_KIN_SPEED : layout.S_KIN_SPEED + 3].copy()
        self._sliding.error_integral = s[:, layout.S_SMC_INT : layout.S_SMC_INT + 3].copy()
        self._sliding.s_prev = s[:, layout.S_S_PREV : layout.S_S_PREV + 3].copy()
        self._sliding.s_dot = s[:, layout.S_S_DOT : layout.S_S_DOT + 3].copy()
        self._sliding.primed = s[:, layout.S_PRIMED] > 0.5

    def _sync_state_from_laws(self) -> None:
        s = self.state
        s[:, layout.S_KIN_POS : layout.S_KIN_POS + 3] = self._kinematic.position_integral
        s[:, layout.S_KIN_SPEED : layout.S_KIN_SPEED + 3] = self._kinematic.speed_integral
        s[:, layout.S_SMC_INT : layout.S_SMC_INT + 3] = self._sliding.error_integral
        s[:, layout.S_S_PREV : layout.S_S_PREV + 3] = self._sliding.s_prev
        s[:, layout.S_S_DOT : layout.S_S_DOT + 3] = self._sliding.s_dot
        s[:, layout.S_PRIMED] = self._sliding.primed
