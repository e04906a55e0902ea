"""Reproduce the paper's experiment (Sec. 6-7, Fig. 17-22) with both controller variants.

    python -m eval.studies.reproduce_paper [--json PATH] [--plots DIR]
    python -m eval.studies.reproduce_paper --mount rail --payload-kg 10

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
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from eval.metrics import AXES, tracking_metrics
from hexapod_env import layout
from hexapod_env.assets import load_leg
from hexapod_env.controllers import HybridController
from hexapod_env.decision.dsmt import RULES
from hexapod_env.decision.neutrosophic import (
    FIXED_MOUNT_FORCE_PROFILE,
    FORCE_PROFILE,
    SensorBeliefProfile,
)
from hexapod_env.kinematics import inverse_kinematics
from hexapod_env.reference import FootReference, GaitParams
from hexapod_env.robot import LegParams
from hexapod_env.sensors import ForceSensorModel, ProximitySensorModel
from hexapod_env.simulation import LegSimulation, RailSupport

__all__ = ["FORCE_PROFILES", "PaperRun", "main", "run_paper_experiment"]

SHAPE_OF_VARIANT = {"paper": "paper", "improved": "smooth"}
FORCE_PROFILES = {"auto": None, "loaded": FORCE_PROFILE, "fixed": FIXED_MOUNT_FORCE_PROFILE}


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
) -> PaperRun:
    """Simulate homing + 3 steps; ``shape`` defaults to the variant's own reference shape.

    ``force_profile``: the force sensor's reading -> belief map; default
    ``FIXED_MOUNT_FORCE_PROFILE`` on the fixed mount (the unloaded foot), ``FORCE_PROFILE`` on
    the rail (see the module docstring).
    """
    shape = shape or SHAPE_OF_VARIANT[variant]
    if force_profile is None:
        force_profile = FIXED_MOUNT_FORCE_PROFILE if mount == "fixed" else FORCE_PROFILE
    params = LegParams()
    model = load_leg(params, mount=mount, payload_kg=payload_kg)
    controller = HybridController(params, variant=variant, rule=rule, force_profile=force_profile)
    rail = RailSupport(payload_kg + params.total_mass) if mount == "rail" else None
    sim = LegSimulation(
        model,
        [""],
        controller,
        params,
        proximity=ProximitySensorModel(noise_std=proximity_noise),
        force=ForceSensorModel(noise_std=force_noise),
        rail=rail,
        backend="numba" if backend == "numba" else "python",
    )
    reference = FootReference(GaitParams(shape=shape))
    q0 = inverse_kinematics(reference.start, params)
    qpos = q0 if mount == "fixed" else np.r_[0.0, 0.0, q0]
    sim.reset(qpos, np.zeros(model.nv), [reference])
    n = sim.n_ticks
    noise = np.random.default_rng(seed).standard_normal((n, 1, 2))
    ticks, status, log = sim.advance(n, noise)
    table = sim.table[:ticks, 0]
    ref_pos = table[:, layout.R_POS : layout.R_POS + 3]
    foot = log[:, 0, layout.L_FOOT : layout.L_FOOT + 3]
    phase = table[:, layout.R_PHASE].astype(int)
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
    from eval import plots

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
    parser.add_argument("--mount", choices=("fixed", "rail"), default="fixed")
    parser.add_argument("--payload-kg", type=float, default=0.0, help="platform mass on the rail")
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
    args = parser.parse_args(argv)
    if args.mount == "rail" and args.payload_kg <= 0:
        parser.error("--mount rail needs --payload-kg > 0")
    common = dict(
        mount=args.mount,
        payload_kg=args.payload_kg,
        rule=args.rule,
        seed=args.seed,
        force_noise=args.force_noise,
        proximity_noise=args.proximity_noise,
        force_profile=FORCE_PROFILES[args.force_profile],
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
    )
    print(format_table(runs))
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
