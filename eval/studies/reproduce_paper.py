"""Reproduce the paper's experiment (Sec. 6-7, Fig. 17-22) with both controller variants.

    python -m hexapod_env.eval.studies.reproduce_paper [--json PATH] [--plots DIR]
    python -m hexapod_env.eval.studies.reproduce_paper --mount rail --payload-kg 10
    python -m hexapod_env.eval.studies.reproduce_paper --preset paper-loaded --fidelity
    python -m hexapod_env.eval.studies.reproduce_paper --model printed --fidelity

The leg of Table 1 on its fixed mount homes (2 s) and takes the paper's three steps (7 s each:
3 s swing, 1 s touchdown dwell, 3 s support stroke) under the hybrid controller, once with the
``paper`` variant (hard switch, the paper's sharp-cornered reference) and once with ``improved``
(bumpless transfer, kinematic feed-forward, smooth reference). It prints the foot error per axis
(mean and max |e| in mm, overall and per phase), the number of law switches and the time spent
in each law, and can write them as JSON and the paper-style figures as PNGs.
``--ablation`` adds the two mixed runs (each variant with the other reference shape), which
separates what the bumpless switch and what the smooth reference contribute.

Force belief: on the fixed mount the leg carries no load, so its foot force reads 0 N through
support as in swing; the experiment uses
:data:`~hexapod_env.decision.neutrosophic.FIXED_MOUNT_FORCE_PROFILE` there (an unloaded foot is
uncertain, the proximity sensor decides) and the default ``FORCE_PROFILE`` (X = 5 N) on the rail,
where the leg carries its load. ``--force-profile loaded`` runs the fixed mount with X = 5 N
(the numbers before this choice, where the masses flip between contradiction and D every few
ticks and only the contradiction timer holds the law).

Opt-in options (the default run is unchanged; docs/paper_fidelity.md uses them):

* ``--preset paper-loaded``: the experiment as the paper's text describes it, as far as it
  does: the leg carries the platform in support ("the robot leg supported the weight at this
  stage"), so it runs on the rail with a 30 kg payload; "high gains" on the kinematic law, so its
  four gains are x2 (:data:`PRESETS`); the stable-state input with the specific points
  (below). Explicit options override the preset's.
* ``--model printed``: the dynamic law's f_hat with the paper's printed H, C, G
  (:mod:`hexapod_env.paper_printed_model`, errors included); ``printed_gravity`` only its G.
  It runs the numpy controller (``backend="python"``, about 10 s a run): the compiled tick
  carries the correct model only.
* ``--stable-state homing+dwell``: the switching block's third input (Sec. 6: "when the robot
  was homing or reached specific points, it was controlled only by the kinematic control law")
  with the specific points read as the 1 s touchdown dwell, where the foot has "reached the
  vertical reference position" ([5-6 s], Sec. 7): the controller sees the dwell as stable
  state and holds the kinematic law there; the metrics keep the true phase (the dwell counts
  as support). ``homing`` (default): homing only.
* ``--kinematic-gain-scale``: factor on the kinematic law's four gains.
* ``--fidelity``: adds, per run, the numbers docs/paper_fidelity.md holds against the paper's
  statements (:func:`fidelity_numbers`) and the two laws forced alone (``law=``); printed and
  stored under ``"fidelity"`` and ``"<variant>:<law> alone"``.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hexapod_env import layout
from hexapod_env.assets import load_leg
from hexapod_env.controllers import VARIANTS, ControllerGains, HybridController, KinematicGains
from hexapod_env.controllers.sliding_mode import MODELS
from hexapod_env.decision.dsmt import RULES
from hexapod_env.decision.neutrosophic import (
    FIXED_MOUNT_FORCE_PROFILE,
    FORCE_PROFILE,
    SensorBeliefProfile,
)
from hexapod_env.eval.metrics import AXES, tracking_metrics
from hexapod_env.kinematics import inverse_kinematics
from hexapod_env.rail import RailSupport
from hexapod_env.reference import FootReference, GaitParams, Phase
from hexapod_env.robot import LegParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.simulation import LegSimulation

__all__ = [
    "FORCE_PROFILES",
    "PRESETS",
    "STABLE_STATES",
    "PaperRun",
    "fidelity_numbers",
    "main",
    "run_paper_experiment",
    "scaled_kinematic_gains",
]

SHAPE_OF_VARIANT = {"paper": "paper", "improved": "smooth"}
FORCE_PROFILES = {"auto": None, "loaded": FORCE_PROFILE, "fixed": FIXED_MOUNT_FORCE_PROFILE}
# the switching block's stable-state input: the phases the controller holds kinematic in
STABLE_STATES = ("homing", "homing+dwell")
# --preset NAME: option values (the CLI's dest names); explicit options override them
PRESETS = {
    "paper-loaded": {
        "mount": "rail",
        "payload_kg": 30.0,
        "kinematic_gain_scale": 2.0,
        "stable_state": "homing+dwell",
    },
}


DEFAULT_GAINS = ControllerGains()


def scaled_kinematic_gains(factor: float, gains: ControllerGains = DEFAULT_GAINS):
    """``gains`` with the kinematic law's four gains (both PI loops) multiplied by ``factor``."""
    k = gains.kinematic
    scaled = KinematicGains(
        position_kp=tuple(factor * np.asarray(k.position_kp)),
        position_ki=tuple(factor * np.asarray(k.position_ki)),
        speed_kp=tuple(factor * np.asarray(k.speed_kp)),
        speed_ki=tuple(factor * np.asarray(k.speed_ki)),
        speed_limit=k.speed_limit,
    )
    return ControllerGains(kinematic=scaled, sliding=gains.sliding)


def dwell_mask(gait: GaitParams, t: np.ndarray) -> np.ndarray:
    """Ticks at times ``t`` (s) inside a touchdown dwell (foot still on the ground after
    touchdown, before the support stroke), (n,) bool."""
    elapsed = t - gait.homing_time
    cycle = np.mod(elapsed, gait.period)
    step = np.floor_divide(elapsed, gait.period)
    return (
        (elapsed >= 0)
        & (step < gait.n_steps)
        & (cycle >= gait.swing_time)
        & (cycle < gait.swing_time + gait.touchdown_dwell)
    )


@dataclass
class PaperRun:
    """Per-tick arrays of one run and its metrics."""

    label: str
    t: np.ndarray
    reference: np.ndarray
    foot: np.ndarray
    phase: np.ndarray
    dynamic: np.ndarray
    masses: np.ndarray
    torque: np.ndarray
    status: str
    metrics: dict


def run_paper_experiment(
    variant: str = "paper",
    shape: str | None = None,
    mount: str = "fixed",
    payload_kg: float = 0.0,
    rule: str = "dsm_classic",
    seed: int = 0,
    force_noise: float = 0.0,
    proximity_noise: float = 0.0,
    backend: str = "numba",
    label: str | None = None,
    force_profile: SensorBeliefProfile | None = None,
    gains: ControllerGains = DEFAULT_GAINS,
    model: str = "correct",
    stable_state: str = "homing",
    law: str = "decide",
) -> PaperRun:
    """Simulate homing + 3 steps; ``shape`` defaults to the variant's own reference shape.

    ``force_profile``: the force sensor's reading -> belief map; default
    ``FIXED_MOUNT_FORCE_PROFILE`` on the fixed mount (the unloaded foot), ``FORCE_PROFILE`` on
    the rail (see the module docstring). ``gains``: both laws' gains. ``model``: the dynamic
    law's H, C, G (a name of :data:`~hexapod_env.controllers.sliding_mode.MODELS`; anything but
    ``"correct"`` runs the numpy controller and the Python loop). ``stable_state``: one of
    :data:`STABLE_STATES` (module docstring). ``law``: ``"decide"`` (the hybrid) or a law
    forced at every tick (:class:`~hexapod_env.controllers.HybridController`'s ``law``).
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {tuple(MODELS)}, got {model!r}")
    if stable_state not in STABLE_STATES:
        raise ValueError(f"stable_state must be one of {STABLE_STATES}, got {stable_state!r}")
    shape = shape or SHAPE_OF_VARIANT[variant]
    if force_profile is None:
        force_profile = FIXED_MOUNT_FORCE_PROFILE if mount == "fixed" else FORCE_PROFILE
    if model != "correct":
        backend = "python"
    params = LegParams()
    mj_model = load_leg(params, mount=mount, payload_kg=payload_kg)
    controller = HybridController(
        params,
        gains=gains,
        variant=variant,
        rule=rule,
        force_profile=force_profile,
        backend="python" if model != "correct" else "numba",
        model=model,
        law=law,
    )
    rail = RailSupport(payload_kg + params.total_mass) if mount == "rail" else None
    sim = LegSimulation(
        mj_model,
        [""],
        controller,
        params,
        proximity=ProximitySensorModel(noise_std=proximity_noise),
        force=ForceSensorModel(noise_std=force_noise),
        rail=rail,
        backend="numba" if backend == "numba" else "python",
    )
    gait = GaitParams(shape=shape)
    reference = FootReference(gait)
    q0 = inverse_kinematics(reference.start, params)
    qpos = q0 if mount == "fixed" else np.r_[0.0, 0.0, q0]
    sim.reset(qpos, np.zeros(mj_model.nv), [reference])
    true_phase = sim.table[:, 0, layout.R_PHASE].copy()
    if stable_state == "homing+dwell":
        # the controller's stable-state input is the reference's phase column: the dwell
        # reads as stable (kinematic only); the metrics below keep the true phase
        dwell = dwell_mask(gait, np.arange(len(true_phase)) * sim.dt)
        sim.table[dwell, 0, layout.R_PHASE] = float(Phase.HOMING)
    n = sim.n_ticks
    noise = np.random.default_rng(seed).standard_normal((n, 1, 2))
    ticks, status, log = sim.advance(n, noise)
    table = sim.table[:ticks, 0]
    ref_pos = table[:, layout.R_POS : layout.R_POS + 3]
    foot = log[:, 0, layout.L_FOOT : layout.L_FOOT + 3]
    phase = true_phase[:ticks].astype(int)
    dynamic = log[:, 0, layout.L_BLEND]
    metrics = tracking_metrics(
        ref_pos,
        foot,
        phase,
        dynamic,
        sim.dt,
        power=log[:, 0, layout.L_POWER],
        torque=log[:, 0, layout.L_TAU : layout.L_TAU + 3],
    )
    metrics["status"] = status
    metrics["variant"] = variant
    metrics["reference_shape"] = shape
    return PaperRun(
        label=label or variant,
        t=np.arange(ticks) * sim.dt,
        reference=ref_pos,
        foot=foot,
        phase=phase,
        dynamic=dynamic,
        masses=log[:, 0, layout.L_MASSES : layout.L_MASSES + 4],
        torque=log[:, 0, layout.L_TAU : layout.L_TAU + 3],
        status=status,
        metrics=metrics,
    )


SPIKE_WINDOW = 0.3  # s: an error counts as at a switch / a reference corner within this of it
TURN_HYSTERESIS_MM = 0.05  # mm: a turning point of the error must reverse by at least this
DITHER_HYSTERESIS_MM = 0.01  # mm: the same count at this finer threshold (boundary-layer dither)
RIPPLE_WINDOW = 0.1  # s: the ripple is the error minus its moving average over this window


def _turning_points(e: np.ndarray, mask: np.ndarray, hysteresis: float) -> int:
    """Local extrema of ``e`` that reverse by more than ``hysteresis``, counted in each
    contiguous run of ``mask``."""
    count = 0
    edges = np.flatnonzero(np.diff(np.r_[0, mask.astype(np.int8), 0]))
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        seg = e[start:stop]
        if len(seg) < 3:
            continue
        direction, extreme = 0, seg[0]
        for v in seg[1:]:
            if direction == 0:
                if abs(v - seg[0]) > hysteresis:
                    direction, extreme = (1 if v > seg[0] else -1), v
            elif (v - extreme) * direction > 0:
                extreme = v
            elif (extreme - v) * direction > hysteresis:
                count, direction, extreme = count + 1, -direction, v
    return count


def _near(ticks: np.ndarray, n: int, before: int, after: int) -> np.ndarray:
    out = np.zeros(n, bool)
    for k in ticks:
        out[max(0, k - before) : min(n, k + after)] = True
    return out


def fidelity_numbers(run: PaperRun, dt: float = 0.001, gait: GaitParams | None = None) -> dict:
    """The numbers docs/paper_fidelity.md holds against the paper's Sec. 6-7, from one run.

    Errors are |reference - foot| in mm; "after homing" excludes the homing phase.

    * ``spikes``: per axis, the max error within ``SPIKE_WINDOW`` after a law switch, within
      ``SPIKE_WINDOW`` of a reference corner (a velocity jump > 5 mm/s in one tick) away from a
      switch, and elsewhere after homing; ``switch_times_s``: when the applied law changed.
    * ``law_share_dynamic``: share of time under the dynamic law in homing, swing, dwell and
      stroke.
    * ``oscillation``: per law, on the OX error after homing and away from switches (the
      ``SPIKE_WINDOW`` after each): turning points per second (reversals > 0.05 mm), the same
      at 0.01 mm (``dither_points_per_s``: the sliding mode's boundary-layer dither of a few um)
      and the ripple (std of the error minus its 0.1 s moving average), mm.
    * ``oz``: mean OZ error in swing, support, in the dwell, within 0.1 s of the stroke's
      crossing of the platform's vertical (x = x_center), over the last 0.2 s of each stroke.
    * ``homing``: max 3-D error in the homing phase and after it.
    * ``steady``: the median and the 90th percentile of the 3-D error after homing away from
      switches and corners ("minor errors ... when the control method was not changed").
    * ``worst``: time of the max 3-D error after homing and its distance to the nearest
      switch or corner, s.
    """
    gait = gait or GaitParams(shape=run.metrics["reference_shape"])
    err = np.abs(run.reference - run.foot) * 1000.0
    n = len(err)
    t = run.t
    dyn = np.nan_to_num(run.dynamic, nan=0.0) > 0.5
    after_homing = run.phase != Phase.HOMING
    switches = np.flatnonzero(dyn[1:] != dyn[:-1]) + 1
    w = round(SPIKE_WINDOW / dt)
    near_switch = _near(switches, n, 0, w)
    velocity = np.diff(run.reference, axis=0) / dt
    jump = np.linalg.norm(np.diff(velocity, axis=0), axis=1)
    corners = np.flatnonzero(jump > 0.005) + 1
    near_corner = _near(corners, n, w, w) & ~near_switch
    elsewhere = after_homing & ~near_switch & ~near_corner

    def peak(values, mask):
        return float(values[mask].max()) if mask.any() else 0.0

    spikes = {
        axis: {
            "at_switch_mm": peak(err[:, i], near_switch & after_homing),
            "at_corner_mm": peak(err[:, i], near_corner & after_homing),
            "elsewhere_mm": peak(err[:, i], elsewhere),
        }
        for i, axis in enumerate(AXES)
    }
    dwell = dwell_mask(gait, t)
    swing = run.phase == Phase.SWING
    stroke = (run.phase == Phase.SUPPORT) & ~dwell

    def share(mask):
        return float(dyn[mask].mean()) if mask.any() else float("nan")

    steady_mask = after_homing & ~near_switch & ~_near(corners, n, w, w)
    ex = (run.reference[:, 0] - run.foot[:, 0]) * 1000.0
    width = round(RIPPLE_WINDOW / dt)
    kernel = np.ones(width) / width
    smooth = np.convolve(ex, kernel, mode="same")
    oscillation = {}
    for name, on in (("kinematic", ~dyn), ("dynamic", dyn)):
        mask = on & after_homing & ~near_switch
        seconds = mask.sum() * dt
        oscillation[name] = {
            "time_s": float(seconds),
            "turning_points_per_s": _turning_points(ex, mask, TURN_HYSTERESIS_MM) / seconds
            if seconds
            else float("nan"),
            "dither_points_per_s": _turning_points(ex, mask, DITHER_HYSTERESIS_MM) / seconds
            if seconds
            else float("nan"),
            "ripple_mm": float(np.std((ex - smooth)[mask])) if mask.any() else float("nan"),
        }
    ez = err[:, 2]
    crossing = np.flatnonzero(
        stroke[1:]
        & stroke[:-1]
        & (np.sign(run.reference[1:, 0] - gait.x_center) != np.sign(run.reference[:-1, 0]))
    )
    mid = _near(crossing, n, int(0.1 / dt), int(0.1 / dt)) & stroke
    stroke_ends = np.flatnonzero(stroke[:-1] & ~stroke[1:]) + 1
    end = _near(stroke_ends, n, int(0.2 / dt), 0) & stroke
    err3 = np.linalg.norm(run.reference - run.foot, axis=1) * 1000.0
    worst = int(np.argmax(np.where(after_homing, err3, -1.0)))
    events = np.r_[switches, corners]
    return {
        "switch_times_s": [round(float(t[k]), 3) for k in switches],
        "spikes": spikes,
        "law_share_dynamic": {
            "homing": share(~after_homing),
            "swing": share(swing),
            "dwell": share(dwell),
            "stroke": share(stroke),
        },
        "oscillation": oscillation,
        "oz": {
            "swing_mean_mm": float(ez[swing].mean()),
            "support_mean_mm": float(ez[run.phase == Phase.SUPPORT].mean()),
            "dwell_mean_mm": float(ez[dwell].mean()),
            "stroke_mean_mm": float(ez[stroke].mean()),
            "mid_stroke_mean_mm": float(ez[mid].mean()) if mid.any() else float("nan"),
            "stroke_end_mean_mm": float(ez[end].mean()) if end.any() else float("nan"),
        },
        "homing": {
            "max_mm": peak(err3, ~after_homing),
            "after_max_mm": peak(err3, after_homing),
        },
        "steady": {
            "median_mm": float(np.median(err3[steady_mask])),
            "p90_mm": float(np.percentile(err3[steady_mask], 90)),
        },
        "worst": {
            "t_s": float(t[worst]),
            "max_mm": float(err3[worst]),
            "to_event_s": float(np.min(np.abs(events - worst)) * dt) if len(events) else None,
        },
    }


def law_alone_summary(run: PaperRun) -> dict:
    """One forced-law run: mean 3-D error in swing, in the support stroke and overall after
    homing, mm (the conclusion's "the dynamic controller was better at following a continuous
    reference")."""
    gait = GaitParams(shape=run.metrics["reference_shape"])
    err3 = np.linalg.norm(run.reference - run.foot, axis=1) * 1000.0
    stroke = (run.phase == Phase.SUPPORT) & ~dwell_mask(gait, run.t)
    return {
        "status": run.status,
        "swing_mean_mm": float(err3[run.phase == Phase.SWING].mean()),
        "stroke_mean_mm": float(err3[stroke].mean()),
        "after_homing_mean_mm": float(err3[run.phase != Phase.HOMING].mean()),
    }


def format_fidelity(label: str, f: dict) -> str:
    """The :func:`fidelity_numbers` of one run, as printed lines."""
    sp, osc, oz, ls = f["spikes"], f["oscillation"], f["oz"], f["law_share_dynamic"]
    lines = [
        f"{label}: fidelity numbers",
        "  spikes max mm (at switch / at corner / elsewhere): "
        + ", ".join(
            f"O{a.upper()} {sp[a]['at_switch_mm']:.2f}/{sp[a]['at_corner_mm']:.2f}/"
            f"{sp[a]['elsewhere_mm']:.2f}"
            for a in AXES
        ),
        f"  dynamic share: homing {ls['homing']:.2f}, swing {ls['swing']:.2f}, "
        f"dwell {ls['dwell']:.2f}, "
        f"stroke {ls['stroke']:.2f}; switches at {f['switch_times_s']}",
        "  OX error turning points/s (> 0.05 mm; > 0.01 mm), ripple mm: "
        + ", ".join(
            f"{k} {v['turning_points_per_s']:.2f}/s; {v['dither_points_per_s']:.1f}/s, "
            f"{v['ripple_mm']:.3f} ({v['time_s']:.1f} s)"
            for k, v in osc.items()
        ),
        f"  OZ mean mm: swing {oz['swing_mean_mm']:.2f}, support {oz['support_mean_mm']:.2f} "
        f"(dwell {oz['dwell_mean_mm']:.2f}, stroke {oz['stroke_mean_mm']:.2f}, mid-stroke "
        f"{oz['mid_stroke_mean_mm']:.2f}, stroke end {oz['stroke_end_mean_mm']:.2f})",
        f"  homing max {f['homing']['max_mm']:.1f} mm, after {f['homing']['after_max_mm']:.1f}; "
        f"steady median {f['steady']['median_mm']:.3f} mm, p90 {f['steady']['p90_mm']:.3f}; "
        f"worst {f['worst']['max_mm']:.1f} mm at {f['worst']['t_s']:.3f} s, "
        f"{f['worst']['to_event_s']} s from a switch or corner",
    ]
    for law, a in f.get("law_alone", {}).items():
        lines.append(
            f"  {law} alone: 3-D mean mm swing {a['swing_mean_mm']:.2f}, stroke "
            f"{a['stroke_mean_mm']:.2f}, after homing {a['after_homing_mean_mm']:.2f} "
            f"({a['status']})"
        )
    return "\n".join(lines)


def format_table(runs: list[PaperRun]) -> str:
    """The comparison table: mean / max |e| in mm per axis, overall and per phase."""
    head = f"{'run':<20}{'phase':<9}" + "".join(f"{a + ' mean':>9}{a + ' max':>9}" for a in AXES)
    lines = [head, "-" * len(head)]
    for run in runs:
        m = run.metrics
        rows = [("all", m)] + [(p, m["phases"][p]) for p in ("homing", "swing", "support")]
        for i, (name, stats) in enumerate(rows):
            cells = "".join(f"{stats[a]['mean_mm']:9.2f}{stats[a]['max_mm']:9.2f}" for a in AXES)
            lines.append(f"{(run.label if i == 0 else ''):<20}{name:<9}{cells}")
        lines.append(
            f"{'':<20}switches {m['switches']}, kinematic {m['time_kinematic_s']:.2f} s, "
            f"dynamic {m['time_dynamic_s']:.2f} s, energy {m['energy_J']:.1f} J, "
            f"status {m['status']}"
        )
    return "\n".join(lines)


def write_plots(runs: list[PaperRun], folder: Path) -> list[Path]:
    from hexapod_env.eval import plots

    written = []
    for run in runs:
        stem = folder / run.label
        written += [
            plots.plot_axes(
                f"{stem}_axes.png",
                run.t,
                run.reference,
                run.foot,
                run.dynamic,
                f"{run.label}: foot reference and position (Fig. 17, 19, 20)",
            ),
            plots.plot_errors(
                f"{stem}_errors.png",
                run.t,
                run.reference,
                run.foot,
                run.dynamic,
                f"{run.label}: foot positioning error (Fig. 18, 21)",
            ),
            plots.plot_trace_3d(
                f"{stem}_trace3d.png", run.reference, run.foot, f"{run.label}: foot trace (Fig. 22)"
            ),
            plots.plot_dsmt_masses(
                f"{stem}_dsmt.png", run.t, run.masses, run.dynamic, f"{run.label}: fused beliefs"
            ),
        ]
    written.append(
        plots.plot_phase_errors(
            folder / "phase_errors.png", {r.label: r.metrics for r in runs}, "Mean error per phase"
        )
    )
    return written


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--json", type=Path, help="write the metrics to this JSON file")
    parser.add_argument("--plots", type=Path, help="write the figures to this folder")
    parser.add_argument(
        "--preset",
        choices=sorted(PRESETS),
        help="paper-loaded: the paper's experiment as its text describes it (rail, 30 kg "
        "payload, kinematic gains x2, stable state homing+dwell); explicit options override it",
    )
    parser.add_argument("--mount", choices=("fixed", "rail"), help="default fixed")
    parser.add_argument("--payload-kg", type=float, help="platform mass on the rail (default 0)")
    parser.add_argument("--rule", choices=RULES, default="dsm_classic")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    parser.add_argument("--force-noise", type=float, default=0.0, help="force noise std, N")
    parser.add_argument("--proximity-noise", type=float, default=0.0, help="proximity noise, m")
    parser.add_argument("--ablation", action="store_true", help="also run the mixed variants")
    parser.add_argument(
        "--force-profile",
        choices=sorted(FORCE_PROFILES),
        default="auto",
        help="force reading -> belief: auto (fixed on the fixed mount, loaded on the rail), "
        "loaded (X = 5 N), fixed (X = 0 N: an unloaded foot is uncertain)",
    )
    parser.add_argument(
        "--model",
        choices=tuple(MODELS),
        default="correct",
        help="the dynamic law's H, C, G: correct (= MuJoCo's, default), printed (the paper's "
        "Eq. 21-26 as printed, errors included), printed_gravity (only its G); a printed model "
        "runs the numpy controller (backend python, ~10 s a run)",
    )
    parser.add_argument(
        "--stable-state",
        choices=STABLE_STATES,
        help="the switching block's stable-state input (kinematic only): homing (default), or "
        "homing+dwell (the paper's 'specific points' read as the touchdown dwell)",
    )
    parser.add_argument(
        "--kinematic-gain-scale", type=float, help="factor on the kinematic law's gains (1)"
    )
    parser.add_argument(
        "--fidelity",
        action="store_true",
        help="also print and store the numbers of docs/paper_fidelity.md (and run each law alone)",
    )
    args = parser.parse_args(argv)
    defaults = {"mount": "fixed", "payload_kg": 0.0, "kinematic_gain_scale": 1.0}
    defaults["stable_state"] = "homing"
    for name, value in (PRESETS[args.preset] if args.preset else {}).items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    for name, value in defaults.items():
        if getattr(args, name) is None:
            setattr(args, name, value)
    if args.mount == "rail" and args.payload_kg <= 0:
        parser.error("--mount rail needs --payload-kg > 0")
    if not (np.isfinite(args.kinematic_gain_scale) and args.kinematic_gain_scale > 0):
        parser.error("--kinematic-gain-scale must be > 0")
    extra = {}
    if args.kinematic_gain_scale != 1.0:
        extra["gains"] = scaled_kinematic_gains(args.kinematic_gain_scale)
    if args.model != "correct":
        extra["model"] = args.model
    if args.stable_state != "homing":
        extra["stable_state"] = args.stable_state
    common = dict(
        mount=args.mount,
        payload_kg=args.payload_kg,
        rule=args.rule,
        seed=args.seed,
        force_noise=args.force_noise,
        proximity_noise=args.proximity_noise,
        force_profile=FORCE_PROFILES[args.force_profile],
        **extra,
    )
    runs = [run_paper_experiment("paper", **common), run_paper_experiment("improved", **common)]
    if args.ablation:
        runs += [
            run_paper_experiment("paper", "smooth", label="paper+smooth_ref", **common),
            run_paper_experiment("improved", "paper", label="improved+paper_ref", **common),
        ]
    print(
        f"Paper's experiment: homing + 3 steps, mount {args.mount}"
        + (f", payload {args.payload_kg:g} kg" if args.mount == "rail" else "")
        + f", rule {args.rule}, force profile {args.force_profile}"
        + "".join(
            f", {k.replace('_', ' ')} {getattr(args, k)}"
            for k in ("preset", "model", "stable_state", "kinematic_gain_scale")
            if getattr(args, k) not in (None, "correct", "homing", 1.0)
        )
    )
    print(format_table(runs))
    if args.fidelity:
        for run in runs:
            f = fidelity_numbers(run)
            if run.label in VARIANTS:  # each law alone, same settings (not the ablation runs)
                f["law_alone"] = {
                    law: law_alone_summary(run_paper_experiment(run.label, law=law, **common))
                    for law in ("kinematic", "dynamic")
                }
            run.metrics["fidelity"] = f
            print(format_fidelity(run.label, f))
    print(
        "paper's figures: OY < 1 mm, OX mean < 10 mm, OZ mean ~10 mm with 40 mm peaks; "
        "goal for improved: OZ max <= 5 mm, OX and OZ mean <= 1 mm, OY <= 0.1 mm"
    )
    result = {run.label: run.metrics for run in runs}
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(result, indent=2))
    if args.plots:
        for path in write_plots(runs, args.plots):
            print(f"wrote {path}")
    return result


if __name__ == "__main__":
    main()
