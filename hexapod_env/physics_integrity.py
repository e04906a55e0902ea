"""Physics that cannot be cheated: the hexapod's episode ends on states no real robot reaches.

A policy that finds a flaw of the simulation (a foot that chatters on the ground thousands of
times a second, a body that skates on feet that barely touch, a joint driven through its stop)
must not be paid for it. :class:`PhysicsIntegrity` watches every agent step of a walking env
(the 1 kHz record the env already has, ``env._last_log``, and the joint angles) and flags three
rules; :class:`hexapod_env.envs.tasks.WalkingTask` ends the episode, with the termination
penalty, when one fires, and the env reports each in ``info`` (docs/physics_integrity.md):

``joint_out_of_range``
    a joint more than ``joint_range_tolerance`` (rad) past its range (the MJCF's ``range``,
    a soft limit in MuJoCo). The strongest motor pressing a joint against its stop pushes it
    ~2 mrad past; 0.02 rad takes impacts no real stop gives (the lateral skate drives the coxa
    0.04 rad past).
``contact_chatter``
    one foot striking the ground more than ``max_impact_rate`` times per second over the last
    :data:`WINDOW_S`; a strike is a touchdown (the true contact force > 0 after a tick at 0)
    that already reads more than :data:`IMPACT_FORCE_N` on its first tick. The built-in walk
    lands softly (99 % of its touchdowns under 50-170 N on the first tick; its lightly loaded
    feet flicker on and off up to 100 times a second at a few newtons, which is not counted);
    a stance foot rocking on the step's edge strikes up to 16 times a second (~360 N); the
    glide strikes one foot 123 times a second (gains +1, commanded to stand; 560 N median).
``glide``
    the torso travelling more than ``max_glide`` (m, horizontally) over the last
    :data:`WINDOW_S` while its feet do not carry it: they touch the ground less than
    :data:`MIN_SUPPORT_FRACTION` of the foot-ticks, or the feet in contact slide at more than
    :data:`MAX_FOOT_SLIP` on average. The built-in walk keeps 32-75 % of foot-ticks in contact
    (a robot stumbling under 100 N pushes 25 %) with its stance feet sliding at 3-30 mm/s (70
    mm/s stumbling); the glide (gains +1) touches 11 % of the time, undamped ground
    (``ground_damping_range=(1e-9, 1e-9)``) slides the feet at 0.5-1.3 m/s, the lateral skate
    at 0.1 m/s and more. For ``glide_push_grace`` (:data:`PUSH_GRACE_S`, 2 s) after an agent
    step in which an external force acted on the robot (a push: MuJoCo's ``xfrc_applied``, the
    env's ``push_force`` or a study's own) the rule does not fire: feet that slide and stumble
    under a shove are physics. Measured (`improved`, walking, seed 20000, 48 N s forward for
    0.1 s): in the window that ends 1.1 s after the push the feet touch 17.9 % of the
    foot-ticks while the torso travels 23 cm, and a second later 60 % with 11 cm: the robot
    recovers, which a 1 s grace (the window alone) would have ended as a glide.

The rules look at whole windows: none fires in the first :data:`WINDOW_S` of an episode. Each
threshold is a kwarg (None: the rule is off, as in Hexapod-v0). ``height_reference`` (also
declared here) says what the torso height is measured from: the terrain under the hips, or the
world's z = 0.
"""

from __future__ import annotations

import collections
import math
import types
from typing import Any

import numpy as np

from hexapod_env import layout
from hexapod_env.compiled.integrity_step import integrity_step, joint_excess
from hexapod_env.settings import Choice, Number, Optional, Setting, Settings

__all__ = [
    "HEIGHT_REFERENCES",
    "IMPACT_FORCE_N",
    "INTEGRITY_FLAGS",
    "INTEGRITY_SETTINGS",
    "MAX_FOOT_SLIP",
    "MIN_SUPPORT_FRACTION",
    "PUSH_GRACE_S",
    "WINDOW_S",
    "PhysicsIntegrity",
]

WINDOW_S = 1.0  # s, the window every rule looks at
MIN_SUPPORT_FRACTION = 0.18  # of the foot-ticks in the window: "feet mostly off the ground"
MAX_FOOT_SLIP = 0.1  # m/s, mean horizontal speed of the feet in contact: "feet skating"
IMPACT_FORCE_N = 200.0  # N, contact force on a touchdown's first tick that makes it a strike
PUSH_GRACE_S = 2.0  # s after a pushed step without the glide rule: the window and a recovery
HEIGHT_REFERENCES = ("terrain", "world")
INTEGRITY_FLAGS = ("joint_out_of_range", "contact_chatter", "glide")

INTEGRITY_SETTINGS = Settings(
    (
        Setting(
            "height_reference",
            "terrain",
            "what the torso height (reward, `healthy_height_range`, observation) is measured from: "
            '`"terrain"`, the mean ground height under the six hips '
            '(`hexapod_env.terrain.terrain_height`); `"world"`, z = 0 (the nominal floor)',
            Choice(HEIGHT_REFERENCES),
            group="episode end",
        ),
        Setting(
            "joint_range_tolerance",
            0.02,
            "end the episode (`joint_out_of_range`) when a joint is more than this past its "
            "range; None: never",
            Optional(Number(0.0, False, math.pi)),
            "rad",
            "episode end",
        ),
        Setting(
            "max_impact_rate",
            40.0,
            f"end the episode (`contact_chatter`) when a foot strikes the ground (a touchdown "
            f"over {IMPACT_FORCE_N:g} N on its first tick) more often over the last "
            f"{WINDOW_S:g} s; None: never",
            Optional(Number(0.0, True, 1000.0)),
            "1/s",
            "episode end",
        ),
        Setting(
            "max_glide",
            0.05,
            f"end the episode (`glide`) when the torso travels farther over the last "
            f"{WINDOW_S:g} s while its feet touch less than {MIN_SUPPORT_FRACTION:g} of the "
            f"time or slide at more than {MAX_FOOT_SLIP:g} m/s; None: never",
            Optional(Number(0.0, True, 100.0)),
            "m",
            "episode end",
        ),
        Setting(
            "glide_push_grace",
            PUSH_GRACE_S,
            "seconds after the last agent step with an external force on the robot (a push) "
            "during which the glide rule does not fire: feet that slide and stumble under a "
            f"shove are physics (the {WINDOW_S:g} s window and a second to recover); 0: pushed "
            "windows are judged too",
            Number(0.0, False, 100.0),
            "s",
            "episode end",
        ),
    )
)


class PhysicsIntegrity:
    """The three rules of the module docstring over one env's episode.

    Args:
        arguments: the env's checked arguments (:data:`INTEGRITY_SETTINGS`' names).

    :meth:`update` after each agent step (before the episode-end check) reads the step's
    ticks from the walking env (``model``, ``data``, ``physics``, ``sim.dt``, ``n_legs``,
    ``_prefixes``, ``_last_log``, ``_last_step_ticks``, ``_step_start``); :attr:`flags` are the
    rules that fired on it (all False while the window fills).
    """

    def __init__(self, arguments):
        self.joint_range_tolerance = arguments.joint_range_tolerance
        self.max_impact_rate = arguments.max_impact_rate
        self.max_glide = arguments.max_glide
        self.glide_push_grace = arguments.glide_push_grace
        thresholds = (self.joint_range_tolerance, self.max_impact_rate, self.max_glide)
        self.rules = tuple(
            f for f, v in zip(INTEGRITY_FLAGS, thresholds, strict=True) if v is not None
        )
        self.active = bool(self.rules)
        self._joints = None
        self.reset()

    def _bind_joints(self, env) -> None:
        model = env.model
        ids = [
            model.joint(prefix + name).id
            for prefix in env._prefixes
            for name in ("coxa", "femur", "tibia")
        ]
        self._qpos = model.jnt_qposadr[ids]
        self._low = model.jnt_range[ids, 0].copy()
        self._high = model.jnt_range[ids, 1].copy()
        self._joints = True

    def reset(self) -> None:
        """Start an episode: empty window, no flag."""
        # the flags of the rules that are on (a rule that is off has no info key)
        self.flags = dict.fromkeys(self.rules, False)
        # per step of the window: (ticks, foot-ticks in contact, strikes per foot (legs,),
        # slide of the feet in contact m, its foot-ticks, torso x, y at the step's start), and
        # their running sums over the window
        self._window: collections.deque[tuple] = collections.deque()
        self._window_ticks = 0
        self._ticks = 0  # ticks since the reset
        self._pushed_until = -1  # the tick up to which the glide rule waits after a push
        self._contact = 0
        self.strikes: np.ndarray | None = None  # (legs,) strikes per foot in the window
        self._slip = 0.0
        self._slip_ticks = 0
        self._last_contact: np.ndarray | None = None  # the last tick's (legs,) force, N
        self._last_ground: np.ndarray | None = None  # and (legs, 2) feet's world x, y
        self._scratch = np.empty(0)  # the compiled record's slides (ticks x legs)
        # (travel m, support fraction, slip speed m/s) of the glide rule
        self.last_window: dict[str, float] | None = None

    def _add(self, record: tuple, sign: int) -> None:
        """Put a step's record into the window (sign 1) or take the oldest out (-1)."""
        if sign > 0:
            self._window.append(record)
        ticks, contact, strikes, slip, slip_ticks = record[:5]
        self._window_ticks += sign * ticks
        self._contact += sign * contact
        if self.strikes is None:
            self.strikes = strikes.copy()
        elif sign > 0:  # whole counts: in place, the same as a new sum
            self.strikes += strikes
        else:
            self.strikes -= strikes
        self._slip += sign * slip
        self._slip_ticks += sign * slip_ticks
        if not self._window:  # empty: no rounding left over
            self._slip = 0.0

    @property
    def violated(self) -> bool:
        """Whether a rule fired on the last step."""
        return any(self.flags.values())

    def joint_excess(self, env) -> float:
        """The largest distance of a joint of ``env`` past its range now, rad (< 0: inside)."""
        if self._joints is None:
            self._bind_joints(env)
        q = env.data.qpos[self._qpos]
        return float(max(np.max(self._low - q), np.max(q - self._high)))

    def _numpy_record(self, log: np.ndarray, x0: float, y0: float) -> tuple:
        """The step's window record from its ticks ``log`` (ticks, legs, LOG_SIZE), numpy: the
        oracle of :meth:`_compiled_record`."""
        ticks = log.shape[0]
        force = log[:, :, layout.L_CONTACT]  # (ticks, legs) true contact force, N
        ground = log[:, :, layout.L_GROUND : layout.L_GROUND + 2]  # the feet's world x, y
        last_contact, last_ground = self._last_contact, self._last_ground
        if last_contact is not None and last_ground is not None:  # set together
            force_seq = np.concatenate([last_contact[None], force])
            ground_seq = np.concatenate([last_ground[None], ground])
        else:
            force_seq, ground_seq = force, ground
        contact_seq = force_seq > 0.0
        strikes = (force_seq[1:] > IMPACT_FORCE_N) & ~contact_seq[:-1]
        held = contact_seq[1:] & contact_seq[:-1]
        step = np.sqrt(np.add.reduce(np.diff(ground_seq, axis=0) ** 2, axis=2))
        slip = float(np.add.reduce(step[held])) if held.any() else 0.0
        self._last_contact, self._last_ground = force[-1].copy(), ground[-1].copy()
        return (
            ticks,
            int(np.count_nonzero(contact_seq[-ticks:])),
            np.add.reduce(strikes, axis=0),
            slip,
            int(np.count_nonzero(held)),
            x0,
            y0,
        )

    def _compiled_record(self, log: np.ndarray, x0: float, y0: float) -> tuple:
        """:meth:`_numpy_record` by the compiled twin
        (:func:`hexapod_env.compiled.integrity_step.integrity_step`), the same numbers."""
        ticks, legs = log.shape[0], log.shape[1]
        has_last = self._last_contact is not None and self._last_contact.shape[0] == legs
        if not has_last:
            self._last_contact, self._last_ground = np.empty(legs), np.empty((legs, 2))
        if self._scratch.shape[0] < ticks * legs:
            self._scratch = np.empty(ticks * legs)
        strikes = np.empty(legs, dtype=np.int64)  # kept in the window: a new array per step
        contact, slip, held = integrity_step(
            log,
            has_last,
            self._last_contact,
            self._last_ground,
            IMPACT_FORCE_N,
            strikes,
            self._scratch,
        )
        return (ticks, contact, strikes, slip, held, x0, y0)

    def update(self, env) -> dict[str, bool]:
        """Read the last step of ``env`` and evaluate the rules; returns :attr:`flags`."""
        if not self.active:
            return self.flags
        flags = self.flags
        compiled = getattr(env, "backend", "python") == "numba"
        if self.joint_range_tolerance is not None:
            if compiled:
                if self._joints is None:
                    self._bind_joints(env)
                excess = joint_excess(env.data.qpos, self._qpos, self._low, self._high)
            else:
                excess = self.joint_excess(env)
            flags["joint_out_of_range"] = excess > self.joint_range_tolerance
        ticks = env._last_step_ticks
        if not ticks or (self.max_impact_rate is None and self.max_glide is None):
            return flags
        log = env._last_log[len(env._last_log) - ticks :]
        _, x0, y0, _ = env._step_start
        if compiled:
            record = self._compiled_record(log, x0, y0)
        else:
            record = self._numpy_record(log, x0, y0)
        self._add(record, 1)
        self._ticks += ticks
        if self.max_glide is not None and np.any(env.data.xfrc_applied):
            self._pushed_until = self._ticks + round(self.glide_push_grace / env.sim.dt)
        limit = round(WINDOW_S / env.sim.dt)
        window = self._window
        while self._window_ticks - window[0][0] >= limit:
            self._add(window.popleft(), -1)
        if self._window_ticks < limit:  # the window is not full yet
            return flags
        seconds = self._window_ticks * env.sim.dt
        if self.max_impact_rate is not None:
            assert self.strikes is not None  # a full window has strikes
            worst = max(self.strikes.tolist())  # ints: strikes.max()
            flags["contact_chatter"] = worst > self.max_impact_rate * seconds
        if self.max_glide is not None:
            root = env.physics.root_qpos
            x, y = env.data.qpos[root : root + 2].tolist()
            start = window[0]
            travel = math.hypot(x - start[5], y - start[6])
            support = self._contact / (self._window_ticks * env.n_legs)
            slip_ticks = self._slip_ticks
            slip_speed = self._slip / (slip_ticks * env.sim.dt) if slip_ticks else 0.0
            unsupported = support < MIN_SUPPORT_FRACTION or slip_speed > MAX_FOOT_SLIP
            pushed = self._ticks < self._pushed_until
            flags["glide"] = travel > self.max_glide and unsupported and not pushed
            self.last_window = {"travel": travel, "support": support, "slip_speed": slip_speed}
        return flags


# --- measuring the rules' margins (python -m hexapod_env.physics_integrity) ----------------------
def measure(env_id: str, seed: int = 0, action: float = 0.0, steps: int | None = None, **kwargs):
    """Run one episode of ``env_id`` (Hexapod-v*; ``kwargs`` to ``gymnasium.make``) with a
    constant action and return, over its full windows, the worst value of each rule's quantity:
    joint excess (rad), strikes per second of one foot, the least contact fraction, the largest
    slide speed of the feet in contact (m/s) and travel (m), with how the episode ended."""
    import gymnasium as gym

    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    u: Any = env.unwrapped  # the project's env (episode_steps)
    # a watcher whose rules never fire: it only records the windows
    watch = PhysicsIntegrity(
        types.SimpleNamespace(
            joint_range_tolerance=1e9, max_impact_rate=1e9, max_glide=1e9, glide_push_grace=0.0
        )
    )
    shape = env.action_space.shape
    assert shape is not None  # a Box
    act = np.full(shape, action, np.float32)
    worst = {"joint_excess": -math.inf, "strikes_per_s": 0, "support": 1.0, "slip": 0.0}
    worst["travel"] = 0.0
    info: dict[str, Any] = {}
    taken, terminated = 0, False
    while taken < (steps or u.episode_steps):
        _, _, terminated, truncated, info = env.step(act)
        taken += 1
        watch.update(u)
        worst["joint_excess"] = max(worst["joint_excess"], watch.joint_excess(u))
        if watch.last_window is not None and watch.strikes is not None:  # a full window
            worst["strikes_per_s"] = max(worst["strikes_per_s"], int(watch.strikes.max()))
            worst["support"] = min(worst["support"], watch.last_window["support"])
            worst["slip"] = max(worst["slip"], watch.last_window["slip_speed"])
            worst["travel"] = max(worst["travel"], watch.last_window["travel"])
        if terminated or truncated:
            break
    flags = [k for k in (*INTEGRITY_FLAGS, "fell", "diverged") if info.get(k)]
    return {"steps": taken, "terminated": bool(terminated), "flags": flags, **worst}


def main(argv=None) -> None:
    """Print :func:`measure` for the cheat cases and the built-in walks (both variants, the
    three gaits, flat / rough / step, payload, pushes) of docs/physics_integrity.md."""
    import argparse
    import warnings

    parser = argparse.ArgumentParser(prog="python -m hexapod_env.physics_integrity")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--walk-time", type=float, default=8.0)
    args = parser.parse_args(argv)
    warnings.filterwarnings("ignore", message=".*out of date.*")
    rules: dict[str, Any] = {
        s.name: s.default for s in INTEGRITY_SETTINGS if s.name != "height_reference"
    }
    none: dict[str, Any] = {}  # no rule kwargs
    cheats: list[tuple[str, dict[str, Any]]] = [
        ("glide, gains +1, standing", {"action": 1.0, "forward_speed": 0.0, "steps": 300}),
        ("glide, gains +1", {"action": 1.0}),
        ("undamped ground", {"ground_damping_range": (1e-9, 1e-9), "steps": 250}),
        ("lateral skate", {"forward_speed": 0.0, "lateral_speed": 0.1, "yaw_rate": 0.05}),
    ]
    walks: list[dict[str, Any]] = [
        {"variant": v, "gait": g} for v in VARIANTS for g in ("tripod", "wave", "ripple")
    ]
    walks += [{"variant": v, "terrain": t} for v in VARIANTS for t in ("rough", "step")]
    walks += [{"variant": v, "payload_kg": 12.0} for v in VARIANTS]
    walks += [{"variant": v, "push_force": 80.0, "payload_kg": 8.0} for v in VARIANTS]
    print("case | env | steps | ended by | joint excess rad | strikes/s | support | slip m/s")
    for name, case in cheats:
        for env_id, extra in (("Hexapod-v0", none), ("Hexapod-v0", rules), ("Hexapod-v1", none)):
            _print(name, env_id + (" + rules" if extra else ""), measure(env_id, **case, **extra))
    for seed in args.seeds:
        for walk in walks:
            for env_id, extra in (("Hexapod-v1", none), ("Hexapod-v0", rules)):
                label = env_id + (" + rules" if extra else "")
                try:
                    out = measure(env_id, seed, walk_time=args.walk_time, **walk, **extra)
                except ValueError as exc:  # a command the version refuses
                    print(f"{walk} seed {seed} | {label} | refused: {exc}")
                    continue
                _print(f"{walk} seed {seed}", label, out)


VARIANTS = ("paper", "improved")


def _print(name: str, env: str, out: dict) -> None:
    ended = ", ".join(out["flags"]) or ("-" if not out["terminated"] else "?")
    print(
        f"{name} | {env} | {out['steps']} | {ended} | {out['joint_excess']:.3f} | "
        f"{out['strikes_per_s']} | {out['support']:.2f} | {out['slip']:.3f}"
    )


if __name__ == "__main__":
    main()
