"""The comparison tables :func:`hexapod_env.eval.evaluate.evaluate` prints: tracking per phase,
contact quality, a walking robot's body and legs."""

from __future__ import annotations

import numpy as np


def format_table(result: dict) -> str:
    """The comparison table printed by :func:`evaluate`."""
    head = (
        f"{'policy':<30}{'mode':<9}{'phase':<9}"
        + "".join(f"{a + ' mean':>9}{a + ' max':>9}" for a in "xyz")
        + f"{'switch':>8}{'energy J':>10}{'return':>10}{'env us/tick':>12}{'ctrl us':>9}"
        + f"{'policy us':>11}"
    )
    lines = [
        f"{result['env']} {result['env_kwargs']}, seeds {result['seeds']}, errors in mm",
        head,
        "-" * len(head),
    ]
    for label, m in result["policies"].items():
        for i, phase in enumerate(("all", "homing", "swing", "support")):
            stats = m if phase == "all" else m["phases"][phase]
            cells = "".join(f"{stats[a]['mean_mm']:9.2f}{stats[a]['max_mm']:9.2f}" for a in "xyz")
            tail = ""
            if i == 0:
                tail = (
                    f"{m['switches']:8.1f}{m['energy_J']:10.1f}{m['return']:10.1f}"
                    f"{m['env_us_per_tick']:12.2f}{m['builtin_controller_us_per_leg_tick']:9.2f}"
                    f"{m['policy_us_per_step']:11.1f}"
                )
            name = label if i == 0 else ""
            mode = m["control_mode"] if i == 0 else ""
            lines.append(f"{name:<30}{mode:<9}{phase:<9}{cells}{tail}")
    lines.append(
        "env us/tick: the whole env step (physics, built-in controller, sensors, bookkeeping) "
        "per 1 ms tick; ctrl us: the built-in controller per leg-tick (compiled); policy us: "
        "predict() per agent step"
    )
    lines += ["", *_contact_table(result["policies"])]
    floors = {k: m for k, m in result["policies"].items() if "calibration_floor_mm" in m}
    if floors:
        lines += ["", *_floor_table(floors)]
    walking = {k: m for k, m in result["policies"].items() if "body" in m}
    if walking:
        lines += ["", *_body_table(walking)]
    multi_leg = {k: m for k, m in result["policies"].items() if "legs" in m}
    if multi_leg:
        lines += ["", *_legs_table(multi_leg)]
    return "\n".join(lines)


CONTACT_COLUMNS = (
    ("touchdown_peak_N", "peak N", 1),
    ("support_force_std_N", "std N", 1),
    ("support_force_max_N", "max N", 1),
    ("support_load_error_N", "load err N", 1),
    ("contact_breaks", "breaks", 1),
    ("airborne_fraction", "airborne %", 100),
    ("swing_contact_fraction", "scuff %", 100),
    ("slip_mm", "slip mm", 1),
)

__all__ = ["CONTACT_COLUMNS", "format_table"]


def _defined_mean(values) -> float:
    """The mean of the finite ``values`` (NaN if none)."""
    finite = [v for v in values if np.isfinite(v)]
    return float(np.mean(finite)) if finite else float("nan")


def _contact_table(policies: dict) -> list[str]:
    """Contact quality per policy (a walking robot: the mean over its legs; breaks summed)."""
    columns = CONTACT_COLUMNS
    head = f"{'policy':<30}" + "".join(f"{title:>11}" for _, title, _ in CONTACT_COLUMNS)
    lines = ["contact (true contact force): touchdown peak, landed support force", head]
    lines.append("-" * len(head))
    for label, m in policies.items():
        if "contact" in m:
            c = m["contact"]
        elif "legs" in m:
            legs = [lm["contact"] for lm in m["legs"].values() if "contact" in lm]
            c = {k: _defined_mean([lc.get(k, np.nan) for lc in legs]) for k, *_ in columns}
            c["contact_breaks"] = float(sum(lc.get("contact_breaks", 0.0) for lc in legs))
        else:
            continue
        cells = "".join(f"{scale * c.get(k, np.nan):11.1f}" for k, _, scale in columns)
        lines.append(f"{label:<30}{cells}")
    lines.append(
        "peak: largest force in the 50 ms after a touchdown; std, max, load err: the force over "
        "landed support (err: against the load the foot is meant to carry); breaks: the foot "
        "leaving the ground in landed support; airborne: planned support without contact; scuff: "
        "planned swing with contact (definitions: docs/metrics.md)"
    )
    return lines


def _floor_table(policies: dict) -> list[str]:
    """Under link-length error: the error beside its unobservable floor, and the rest."""
    head = f"{'policy':<30}{'3-D mean':>11}{'floor':>11}{'above':>11}"
    lines = ["calibration error (link lengths): mean 3-D error, its floor, the error above, mm"]
    lines += [head, "-" * len(head)]
    for label, m in policies.items():
        lines.append(
            f"{label:<30}{m['error_3d_mean_mm']:11.2f}{m['calibration_floor_mm']:11.2f}"
            f"{m['error_above_floor_mm']:11.2f}"
        )
    lines.append(
        "floor: |p_ref - FK_plant(q_ref)|, what perfect joint tracking leaves when the "
        "controller's link lengths are wrong (definitions: docs/metrics.md)"
    )
    return lines


def _body_table(policies: dict) -> list[str]:
    head = (
        f"{'policy':<30}{'distance m':>11}{'speed m/s':>10}{'min':>8}{'max':>8}{'cmd m/s':>9}"
        f"{'err %':>7}{'worst %':>8}{'height min':>11}{'max mm':>8}{'tilt max':>9}"
        f"{'drift cm':>9}{'max':>6}{'falls':>6}"
    )
    lines = ["body (the walk: from the end of the stand to the episode's end)", head]
    lines.append("-" * len(head))
    for label, m in policies.items():
        b = m["body"]
        lines.append(
            f"{label:<30}{b['distance_m']:11.3f}{b['forward_speed_mps']:10.4f}"
            f"{b['forward_speed_min_mps']:8.4f}{b['forward_speed_max_mps']:8.4f}"
            f"{b['command_speed_mps']:9.4f}{100 * b['speed_error_fraction']:7.1f}"
            f"{100 * b['speed_error_fraction_worst']:8.1f}{b['height_min_mm']:11.1f}"
            f"{b['height_max_mm']:8.1f}{b['tilt_max_deg']:9.2f}"
            f"{100 * b['lateral_drift_m']:9.1f}{100 * b['lateral_drift_max_m']:6.1f}"
            f"{int(b['falls']):6d}"
        )
    lines.append(
        "speed: distance / walk time (mean, min, max over episodes); cmd: mean commanded "
        "forward speed (start-up ramp included); err: (speed - cmd) / cmd, mean and worst "
        "episode; height: torso z - nominal, lowest / highest; tilt, drift: worst episode"
    )
    return lines


def _legs_table(policies: dict) -> list[str]:
    head = (
        f"{'policy':<30}{'leg':<14}"
        + "".join(f"{p[:5] + ' ' + a:>9}" for p in ("swing", "support") for a in "xyz")
        + f"{'3-D mean':>9}{'switch':>8}{'energy J':>10}{'contact %':>10}"
    )
    lines = ["per leg: mean |foot error| per phase and axis, mm", head, "-" * len(head)]
    for label, m in policies.items():
        for i, (leg, lm) in enumerate(m["legs"].items()):
            cells = "".join(
                f"{lm['phases'][p][a]['mean_mm']:9.2f}" for p in ("swing", "support") for a in "xyz"
            )
            contact = 100 * lm.get("contact_fraction", float("nan"))
            lines.append(
                f"{label if i == 0 else '':<30}{leg:<14}{cells}{lm['error_3d_mean_mm']:9.2f}"
                f"{lm['switches']:8.1f}{lm.get('energy_J', float('nan')):10.1f}{contact:10.1f}"
            )
    return lines
