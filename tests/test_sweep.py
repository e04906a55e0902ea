"""Sweeps on Ray Tune (hexapod_env.train.sweep): bad files fail before Ray, a two-trial sweep with
its aggregate table, a killed worker restarts from its checkpoint, a killed driver resumes, Ray
stays on loopback and sends no usage stats, and a sweep attaches to a head started by the test.

Only local Ray runtimes that the tests start themselves, with RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0
(Ray then binds 127.0.0.1 for all its sockets) and RAY_USAGE_STATS_ENABLED=0 (tests/conftest.py
sets both for the whole session); each is stopped through its own process group,
never with a machine-wide ``ray stop``. The drivers run as subprocesses so a killed driver (and
the runtime it started) is a process tree the test owns.
"""

from __future__ import annotations

import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from hexapod_env.train.sweep import SweepError, load_sweep, main, parse_sweep

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ROOT / "train" / "sweeps"
LOOPBACK = ("127.0.0.1", "::ffff:127.0.0.1", "::1")
_STARTED: list[int] = []  # process groups of the drivers a test started


@pytest.fixture
def ray_env(monkeypatch):
    """The environment of a Ray driver or head: loopback only, no usage stats."""
    monkeypatch.setenv("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")
    env = dict(os.environ)
    env.update(
        RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER="0",
        RAY_USAGE_STATS_ENABLED="0",
        TUNE_GLOBAL_CHECKPOINT_S="1",  # save the experiment state every second (resume test)
        PYTHONUNBUFFERED="1",
        MUJOCO_GL="egl",
    )
    env.pop("RAY_ADDRESS", None)
    _STARTED.clear()
    yield env
    leftovers = []
    for pgid in _STARTED:  # every driver the test started, with the Ray runtime it started
        deadline = time.monotonic() + 20.0  # ray.shutdown's processes take a moment to exit
        while _group(pgid) and time.monotonic() < deadline:
            time.sleep(0.5)
        if _group(pgid):
            leftovers.append(pgid)
            _stop_group(pgid)
    assert not leftovers, f"process groups {leftovers} outlived their sweep"


# --- helpers --------------------------------------------------------------------------------------
def _group(pgid: int) -> list[int]:
    out = subprocess.run(["ps", "-eo", "pid=,pgid="], capture_output=True, text=True).stdout
    return [int(p) for p, g in (line.split() for line in out.splitlines()) if int(g) == pgid]


def _stop_group(pgid: int, timeout: float = 20.0) -> None:
    """SIGTERM, then SIGKILL, the process group ``pgid`` (a driver or head the test started)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(pgid, sig)
        except ProcessLookupError:
            return
        deadline = time.monotonic() + (timeout if sig == signal.SIGTERM else 5.0)
        while time.monotonic() < deadline and _group(pgid):
            time.sleep(0.2)
        if not _group(pgid):
            return


def _listening(pids: list[int]) -> list[tuple[str, str]]:
    """(local address, process) of every listening TCP socket of ``pids`` (``ss -tlnp``)."""
    out = subprocess.run(["ss", "-tlnpH"], capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        parts = line.split()
        owners = {int(p.split(",")[0]) for p in line.split("pid=")[1:]}
        if owners & set(pids):
            found.append((parts[3], parts[-1]))
    return found


def _host(address: str) -> str:
    return address.rsplit(":", 1)[0].strip("[]").split("%")[0]


def _sockets(pids: list[int]) -> set[tuple[str, str, str, str]]:
    """(protocol, local address, peer address, process) of every TCP and UDP socket of
    ``pids`` in any state: listening, connecting, connected (``ss -tuanp``)."""
    out = subprocess.run(["ss", "-tuanpH"], capture_output=True, text=True).stdout
    found = set()
    for line in out.splitlines():
        parts = line.split()
        owners = {int(p.split(",")[0]) for p in line.split("pid=")[1:]}
        if owners & set(pids):
            found.add((parts[0], parts[4], parts[5], parts[-1]))
    return found


def _beyond_loopback(sockets) -> list:
    """The sockets with a local or a peer address off loopback (a wildcard peer is none)."""
    return [
        s
        for s in sockets
        if _host(s[1]) not in LOOPBACK or _host(s[2]) not in (*LOOPBACK, "*", "0.0.0.0", "::")
    ]


def _environ(pid: int) -> dict[str, str] | None:
    """The environment of process ``pid`` (None if it is gone)."""
    try:
        raw = Path(f"/proc/{pid}/environ").read_bytes()
        comm = Path(f"/proc/{pid}/comm").read_text().strip()
    except OSError:
        return None
    env = dict(
        item.split("=", 1) for item in raw.decode(errors="replace").split("\0") if "=" in item
    )
    env["_comm"] = comm
    return env


def _driver(args: list[str], env: dict, log: Path) -> subprocess.Popen:
    """``python -m hexapod_env.train.sweep ARGS`` in its own session (its Ray runtime in its
    group)."""
    with open(log, "w") as fh:
        proc = subprocess.Popen(
            [sys.executable, "-m", "hexapod_env.train.sweep", *args],
            cwd=ROOT,
            env=env,
            stdout=fh,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    _STARTED.append(proc.pid)
    return proc


def _wait(proc: subprocess.Popen, log: Path, timeout: float) -> int:
    try:
        return proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        _stop_group(proc.pid)
        pytest.fail(f"sweep driver timed out; log tail:\n{log.read_text()[-3000:]}")


def _until(predicate, proc: subprocess.Popen, log: Path, timeout: float, what: str):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = predicate()
        if value:
            return value
        if proc.poll() is not None:
            pytest.fail(f"driver ended before {what}; log tail:\n{log.read_text()[-3000:]}")
        time.sleep(0.2)
    _stop_group(proc.pid)
    pytest.fail(f"timed out waiting for {what}; log tail:\n{log.read_text()[-3000:]}")


def _sweep_file(tmp_path: Path, name: str, **changes) -> Path:
    """smoke.yaml with ``changes`` (``space`` entries merged) written to ``tmp_path``."""
    data = yaml.safe_load((SWEEPS / "smoke.yaml").read_text())
    space = changes.pop("space", {})
    data.update(changes, name=name)
    data["space"].update(space)
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _starts(out: Path) -> dict[str, list[dict]]:
    return {
        p.parent.name: [json.loads(line) for line in p.read_text().splitlines()]
        for p in (out / "trials").glob("*/starts.jsonl")
    }


def _results(out: Path) -> dict[str, list[dict]]:
    """Tune's result.json lines per trial id (trial dirs are named <trainable>_<id>_...)."""
    found = {}
    for path in (out / "tune").glob("*/result.json"):
        trial_id = "_".join(path.parent.name.split("_")[2:4])
        found[trial_id] = [json.loads(line) for line in path.read_text().splitlines() if line]
    return found


def _first_result(out: Path, min_steps: int = 1):
    for trial_id, lines in _results(out).items():
        if any(r.get("timesteps", 0) >= min_steps for r in lines):
            return trial_id
    return None


# --- bad sweep files: clear errors before any trial -----------------------------------------------
def _train(**space) -> dict:
    return {"trainable": "train", "space": {"timesteps": 64, "env_kwargs": {"n_steps": 1}, **space}}


BAD = [
    ({**_train(), "spaces": {}}, "unknown keys ['spaces']"),
    ({"trainable": "train", "space": {}}, "empty search space"),
    ({"trainable": "train"}, "empty search space"),
    ({"trainable": "trian", "space": {"timesteps": 1}}, "trainable must be one of"),
    (_train(algo="dqn"), "unknown algorithm 'dqn'; allowed ['ppo', 'sac', 'td3']"),
    (_train(algo={"grid_search": ["ppo", "a2c"]}), "unknown algorithm 'a2c'"),
    (_train(control_mode="position"), "unknown mode 'position'"),
    (_train(env_kwargs={"terrian": "rough"}), "env kwarg 'terrian' is not accepted by"),
    (_train(env_kwargs={"terrain": {"grid_search": ["flat", "lava"]}}), "rejects env kwargs"),
    (_train(hyperparameters={"n_stepz": 8}), "['n_stepz'] are not hyperparameters of ppo"),
    (_train(foo=1), "unknown keys ['foo'] for trainable 'train'"),
    ({**_train(), "search": {"algorithm": "bayes"}}, "search.algorithm must be one of"),
    (
        {**_train(seed={"grid_search": [1, 2]}), "search": {"algorithm": "tpe"}},
        "grid_search cannot be combined with the Optuna sampler 'tpe'",
    ),
    (_train(seed={"randint": [0, 9]}), "search.algorithm 'grid' takes grid_search"),
    (
        {**_train(hyperparameters={"learning_rate": {"loguniform": [0, 1]}})},
        "loguniform needs a positive lower bound",
    ),
    (_train(seed={"grid_search": []}), "grid_search needs a non-empty list"),
    ({**_train(), "scheduler": {"type": "pbt"}}, "scheduler must be null or {type: asha"),
    (
        {"trainable": "gains", "train_seeds": [1], "validation_seeds": [2], "space": {"x": 1}},
        "unknown keys ['x'] for trainable 'gains'",
    ),
    (
        {
            "trainable": "gains",
            "train_seeds": [1],
            "validation_seeds": [2],
            "space": {"gain_factors": {"kv": {"loguniform": [0.1, 2]}}},
        },
        "space.gain_factors.kv: 0.1 lies outside [1/4.0, 4.0]",
    ),
    (
        {
            "trainable": "gains",
            "train_seeds": [1],
            "validation_seeds": [2],
            "space": {
                "gain_factors": dict.fromkeys(
                    (
                        "position_kp",
                        "position_ki",
                        "speed_kp",
                        "speed_ki",
                        "lambda1",
                        "lambda2",
                        "kv",
                        "k_switch",
                        "phi",
                    ),
                    1.0,
                )
            },
        },
        "empty search space: every gain factor and env kwarg is a constant",
    ),
    (
        {"trainable": "gains", "train_seeds": [1], "validation_seeds": [1], "space": {}},
        "empty search space",
    ),
    (
        {
            "trainable": "gains",
            "train_seeds": [1],
            "validation_seeds": [1],
            "space": {"env_id": "HexapodLeg-v1"},
        },
        "share seeds [1]",
    ),
    (
        {"trainable": "gains", "validation_seeds": [2], "space": {"env_id": "HexapodLeg-v1"}},
        "train_seeds must be a non-empty list",
    ),
    ({**_train(env_id="Ant-v5")}, "unknown env id 'Ant-v5'"),
]


@pytest.mark.parametrize(("data", "message"), BAD, ids=[m[:40] for _, m in BAD])
def test_bad_sweep_files_are_clear_errors(data, message):
    with pytest.raises(SweepError) as info:
        parse_sweep(data)
    assert message in str(info.value)


def test_bad_sweep_file_fails_before_ray_starts(tmp_path, capsys, ray_env):
    import ray

    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_train(env_kwargs={"terrian": "rough"})))
    out = tmp_path / "out"
    with pytest.raises(SystemExit) as info:
        main(["--config", str(bad), "--out", str(out)])
    assert info.value.code == 2
    assert "env kwarg 'terrian' is not accepted by HexapodLeg-v1" in capsys.readouterr().err
    assert not out.exists() and not ray.is_initialized()
    with pytest.raises(SweepError, match="no sweep file"):
        load_sweep(tmp_path / "missing.yaml")
    (tmp_path / "broken.yaml").write_text("space: [")
    with pytest.raises(SweepError, match="not valid YAML"):
        load_sweep(tmp_path / "broken.yaml")
    with pytest.raises(SystemExit):
        main(["--out", str(out), "--resume"])
    assert "holds no sweep" in capsys.readouterr().err


def test_shipped_sweep_files_are_valid():
    smoke = load_sweep(SWEEPS / "smoke.yaml")
    assert smoke.trainable == "train" and smoke.space["control_mode"] == {
        "grid_search": ["gains", "switch"]
    }
    seeds = load_sweep(SWEEPS / "ppo_seeds.yaml")
    assert seeds.space["seed"] == {"grid_search": [1, 2, 3, 4, 5]}
    assert seeds.space["env_kwargs"] == {
        "mount": "rail",
        "payload_kg": 10,
        "terrain": "rough",
        "force_noise_std": 0.5,
        "proximity_noise_std": 0.001,
    }
    gains = load_sweep(SWEEPS / "gains_tpe.yaml")
    assert gains.search["algorithm"] == "tpe" and gains.num_samples >= 50
    gain_range = gains.space["env_kwargs"]["gain_range"]
    assert all(
        f == {"loguniform": [1 / gain_range, gain_range]}
        for f in gains.space["gain_factors"].values()
    )
    assert not set(gains.train_seeds) & set(gains.validation_seeds)


def test_yaml_samplers_become_tune_samplers():
    from ray import tune

    from hexapod_env.train.sweep import to_tune_space

    space = to_tune_space(
        {
            "a": {"grid_search": [1, 2]},
            "b": {"loguniform": ["1e-4", 1e-2]},  # YAML reads 1e-4 as a string
            "c": {"nested": {"choice": ["x", "y"]}, "d": 3},
        }
    )
    assert space["a"] == tune.grid_search([1, 2])
    assert isinstance(space["b"], tune.search.sample.Float)
    assert space["b"].lower == pytest.approx(1e-4) and space["b"].upper == pytest.approx(1e-2)
    assert space["c"]["nested"].categories == ["x", "y"] and space["c"]["d"] == 3


# --- every Ray runtime the project starts stays local ---------------------------------------------
PROJECT = ("hexapod_env", "baselines", "train", "eval")


def test_every_ray_init_in_the_project_goes_through_start_ray():
    """No module but train/ray_runtime.py calls ``ray.init`` (or starts ``ray start``)."""
    import ast

    callers = []
    for package in PROJECT:
        for path in sorted((ROOT / package).rglob("*.py")):
            tree = ast.parse(path.read_text(), filename=str(path))
            for node in ast.walk(tree):
                ray_init = (
                    isinstance(node, ast.Attribute)
                    and node.attr == "init"
                    and isinstance(node.value, ast.Name)
                    and node.value.id == "ray"
                ) or (
                    isinstance(node, ast.ImportFrom)
                    and node.module == "ray"
                    and any(a.name == "init" for a in node.names)
                )
                ray_start = isinstance(node, ast.Constant) and node.value in ("ray start",)
                if ray_init or ray_start:
                    callers.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert callers and {c.split(":")[0] for c in callers} == {"train/ray_runtime.py"}, callers


class _InitCalled(Exception):
    pass


@pytest.fixture
def fake_ray_init(monkeypatch):
    """``ray.init`` replaced by a recorder of the environment and arguments it was called with
    (it raises, so nothing after it runs and no runtime starts); the Ray settings unset."""
    import ray

    calls: list[dict] = []

    def init(*args, **kwargs):
        calls.append({"env": dict(os.environ), "args": args, "kwargs": kwargs})
        raise _InitCalled

    monkeypatch.setattr(ray, "init", init)
    monkeypatch.setattr(ray, "is_initialized", lambda: False)
    for name in ("RAY_USAGE_STATS_ENABLED", "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "RAY_ADDRESS"):
        monkeypatch.delenv(name, raising=False)
    return calls


def test_a_local_runtime_starts_with_usage_stats_off(fake_ray_init, monkeypatch):
    from hexapod_env.train import sweep

    with pytest.raises(_InitCalled):
        sweep._init_ray(None)
    env = fake_ray_init[-1]["env"]
    assert env["RAY_USAGE_STATS_ENABLED"] == "0"
    assert env["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] == "0"
    assert "address" not in fake_ray_init[-1]["kwargs"]
    # an explicit choice of the user wins: RAY_USAGE_STATS_ENABLED=1 turns them back on
    monkeypatch.setenv("RAY_USAGE_STATS_ENABLED", "1")
    with pytest.raises(_InitCalled):
        sweep._init_ray(None)
    assert fake_ray_init[-1]["env"]["RAY_USAGE_STATS_ENABLED"] == "1"


def test_the_sweep_command_sets_it_before_ray_is_imported(monkeypatch, tmp_path):
    """``python -m hexapod_env.train.sweep`` without --address: the settings are in the environment
    before anything imports Ray (Ray reads the loopback switch at import)."""
    from hexapod_env.train import sweep

    seen = {}

    def fake_run_sweep(*args, **kwargs):
        seen.update({k: os.environ.get(k) for k in ("RAY_USAGE_STATS_ENABLED",)})
        seen["address"] = kwargs["address"]
        return []

    monkeypatch.delenv("RAY_USAGE_STATS_ENABLED", raising=False)
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    monkeypatch.setattr(sweep, "run_sweep", fake_run_sweep)
    sweep.main(["--config", "x.yaml", "--out", str(tmp_path)])
    assert seen["RAY_USAGE_STATS_ENABLED"] == "0" and seen["address"] is None
    monkeypatch.delenv("RAY_USAGE_STATS_ENABLED")
    sweep.main(["--config", "x.yaml", "--out", str(tmp_path), "--address", "auto"])
    assert seen["RAY_USAGE_STATS_ENABLED"] is None and seen["address"] == "auto"


@pytest.mark.parametrize("how", ["argument", "RAY_ADDRESS"])
def test_attaching_to_a_cluster_leaves_its_settings_alone(fake_ray_init, monkeypatch, how):
    from hexapod_env.train import sweep

    if how == "RAY_ADDRESS":
        monkeypatch.setenv("RAY_ADDRESS", "127.0.0.1:6379")
    with pytest.raises(_InitCalled):
        sweep._init_ray("auto" if how == "argument" else None)
    env = fake_ray_init[-1]["env"]
    assert "RAY_USAGE_STATS_ENABLED" not in env
    assert "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER" not in env


def test_the_sweep_benchmark_starts_its_runtime_the_same_way(fake_ray_init):
    from hexapod_env.eval.studies import bench

    with pytest.raises(_InitCalled):
        bench.bench_sweep(quick=True)
    env = fake_ray_init[-1]["env"]
    assert env["RAY_USAGE_STATS_ENABLED"] == "0"
    assert env["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] == "0"
    assert fake_ray_init[-1]["kwargs"]["num_cpus"] == 2


def test_ray_imported_too_early_is_a_warning(fake_ray_init, monkeypatch):
    """Ray fixed its bind address at its first import: a local start says it is not loopback."""
    import ray  # noqa: F401
    from ray._private import ray_constants

    from hexapod_env.train.ray_runtime import start_ray

    monkeypatch.setattr(ray_constants, "ENABLE_RAY_CLUSTER", True)
    with pytest.warns(RuntimeWarning, match="listens on the external interface"):
        with pytest.raises(_InitCalled):
            start_ray()


def test_the_socket_sampler_sees_a_peer_beyond_loopback():
    """The check of the end-to-end test, on sockets of this process: a UDP socket connected to a
    documentation address (TEST-NET-2; connect sends nothing on UDP) is off loopback, a loopback
    TCP connection is not."""
    outside, inside = socket.socket(socket.AF_INET, socket.SOCK_DGRAM), socket.socket()
    server = socket.socket()
    with outside, inside, server:
        outside.connect(("198.51.100.1", 9))
        server.bind(("127.0.0.1", 0))
        server.listen(1)
        port = server.getsockname()[1]
        inside.connect(("127.0.0.1", port))
        found = _sockets([os.getpid()])
        flagged = _beyond_loopback(found)
    assert [s[2] for s in flagged] == ["198.51.100.1:9"], found
    assert any(s[2] == f"127.0.0.1:{port}" for s in found), found


def test_the_tests_and_ci_run_ray_with_usage_stats_off():
    assert os.environ["RAY_USAGE_STATS_ENABLED"] == "0"
    assert os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] == "0"
    ci = (ROOT / ".ci" / "run").read_text()
    assert "export RAY_USAGE_STATS_ENABLED=0" in ci
    assert "export RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER=0" in ci


# --- end to end -----------------------------------------------------------------------------------
@pytest.mark.slow
def test_smoke_sweep_two_trials_aggregate_and_loopback(tmp_path, ray_env):
    out = tmp_path / "smoke"
    log = tmp_path / "smoke.log"
    proc = _driver(["--config", str(SWEEPS / "smoke.yaml"), "--out", str(out)], ray_env, log)
    sockets: set[tuple[str, str]] = set()
    every_socket: set[tuple[str, str, str, str]] = set()
    usage_stats: dict[int, tuple[str, str | None]] = {}  # pid -> (process, its setting)
    while proc.poll() is None:  # sample every Ray process's sockets while it runs
        pids = _group(proc.pid)
        sockets.update(_listening(pids))
        every_socket.update(_sockets(pids))
        for pid in pids:
            env = usage_stats.get(pid) or _environ(pid)
            if env is not None and pid not in usage_stats:
                usage_stats[pid] = (env["_comm"], env.get("RAY_USAGE_STATS_ENABLED"))
        time.sleep(0.2)
    assert proc.returncode == 0, log.read_text()[-3000:]
    assert any("gcs_server" in owner for _, owner in sockets), sockets
    assert any("raylet" in owner for _, owner in sockets), sockets
    outside = [(a, o) for a, o in sockets if _host(a) not in LOOPBACK]
    assert not outside, f"Ray listened beyond loopback: {outside}"
    outside = _beyond_loopback(every_socket)
    assert not outside, f"a Ray process opened a socket beyond loopback: {outside}"
    assert any(p == "gcs_server" for p, _ in usage_stats.values()), usage_stats
    assert any(p == "raylet" for p, _ in usage_stats.values()), usage_stats
    stats_on = {pid: v for pid, v in usage_stats.items() if v[1] != "0"}
    assert not stats_on, f"Ray processes without RAY_USAGE_STATS_ENABLED=0: {stats_on}"
    results = _results(out)
    assert len(results) == 2
    for lines in results.values():
        final = lines[-1]
        assert final["timesteps"] == 2048
        for key in ("return", "energy_J", "x/mean_mm", "phases/swing/z/max_mm", "baseline/return"):
            assert isinstance(final[key], float), key
    modes = sorted(
        json.loads(p.read_text())["config"]["control_mode"]
        for p in (out / "trials").glob("*/trial.json")
    )
    assert modes == ["gains", "switch"]
    table = (out / "aggregate" / "aggregate.csv").read_text().splitlines()
    header = table[0].split(",")
    rows = [dict(zip(header, line.split(","), strict=True)) for line in table[1:]]
    entries = {r["entry"] for r in rows}
    assert entries == {"agent: control_mode=gains", "agent: control_mode=switch", "builtin"}
    ret = {r["entry"]: r for r in rows if r["metric"] == "return"}
    assert all(int(r["episodes"]) == 20 for r in ret.values())
    for r in ret.values():
        assert float(r["ci_low"]) <= float(r["iqm"]) + 1e-9 <= float(r["ci_high"]) + 2e-9
    report = json.loads((out / "aggregate" / "aggregate.json").read_text())
    assert report["test_seeds"] == list(range(20000, 20020))
    assert (out / "aggregate" / "aggregate.png").stat().st_size > 10_000


@pytest.mark.slow
def test_killed_worker_restarts_from_its_checkpoint(tmp_path, ray_env):
    config = _sweep_file(
        tmp_path,
        "fault",
        space={"control_mode": "gains"},
        aggregate={"episodes": 1},
    )
    out = tmp_path / "fault"
    log = tmp_path / "fault.log"
    proc = _driver(["--config", str(config), "--out", str(out), "--no-aggregate"], ray_env, log)
    # the driver has recorded the first result, with its checkpoint: kill the trial's worker
    trial = _until(lambda: _first_result(out), proc, log, 240, "the first checkpoint")
    reported = [r["timesteps"] for r in _results(out)[trial]]
    victim = _starts(out)[trial][0]["pid"]
    os.kill(victim, signal.SIGKILL)
    assert _wait(proc, log, 300) == 0, log.read_text()[-3000:]
    starts = _starts(out)[trial]
    assert len(starts) == 2 and starts[1]["pid"] != victim
    restored = starts[1]["restored_timesteps"]
    assert restored >= reported[0] and restored in [*reported, 2048]
    steps = [r["timesteps"] for r in _results(out)[trial]]
    assert steps[-1] == 2048  # the target
    assert steps == sorted(steps) and steps.count(1024) == 1  # continued, not retrained
    done = json.loads((out / "trials" / trial / "done.json").read_text())
    assert done["timesteps"] == 2048


@pytest.mark.slow
def test_killed_driver_resumes_without_retraining_finished_trials(tmp_path, ray_env):
    config = _sweep_file(
        tmp_path,
        "resume",
        space={"control_mode": {"grid_search": ["gains", "switch"]}, "timesteps": 3072},
        max_concurrent=1,
    )
    out = tmp_path / "resume"
    log = tmp_path / "resume.log"
    proc = _driver(["--config", str(config), "--out", str(out), "--no-aggregate"], ray_env, log)

    def state():
        """Trial id -> (status, last reported timesteps) in Tune's saved experiment state."""
        found = {}
        for path in (out / "tune").glob("experiment_state-*.json"):
            try:
                for trial, runtime in json.loads(path.read_text())["trial_data"]:
                    trial, runtime = json.loads(trial), json.loads(runtime)
                    steps = (runtime.get("last_result") or {}).get("timesteps", 0)
                    found[trial["trial_id"]] = (trial["status"], steps)
            except (OSError, ValueError, KeyError):
                return {}  # being written
        return found

    def one_finished_one_checkpointed():
        s = state()
        done = [t for t, (status, _) in s.items() if status == "TERMINATED"]
        running = [t for t, (status, steps) in s.items() if status == "RUNNING" and steps >= 1024]
        return (done, running) if done and running else None

    finished, running = _until(one_finished_one_checkpointed, proc, log, 300, "saved state")
    _stop_group(proc.pid)  # the driver and the Ray runtime it started
    assert proc.wait(timeout=10) != 0
    log2 = tmp_path / "resume2.log"
    again = _driver(["--out", str(out), "--resume", "--no-aggregate"], ray_env, log2)
    assert _wait(again, log2, 300) == 0, log2.read_text()[-3000:]
    starts = _starts(out)
    assert len(starts[finished[0]]) == 1  # the finished trial did not run again
    assert len(starts[running[0]]) == 2 and starts[running[0]][1]["restored_timesteps"] >= 1024
    for trial in starts:
        assert json.loads((out / "trials" / trial / "done.json").read_text())["timesteps"] == 3072


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_sweep_attaches_to_a_head_started_by_the_test(tmp_path, ray_env):
    port = _free_port()
    temp = Path("/tmp") / f"ray-test-{os.getpid()}-{port}"  # unix socket paths must stay short
    # the ray CLI of this interpreter's environment (PATH may not hold the venv's bin)
    ray_cli = Path(sys.executable).with_name("ray")
    head = subprocess.Popen(
        [
            str(ray_cli) if ray_cli.exists() else "ray",
            "start",
            "--head",
            f"--port={port}",
            "--num-cpus=2",
            f"--temp-dir={temp}",
            "--include-dashboard=false",
            "--disable-usage-stats",
        ],
        env=ray_env,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
    )
    try:
        assert head.wait(timeout=120) == 0, head.stdout.read()
        head_sockets = _listening(_group(head.pid))
        assert any(_host(a) in LOOPBACK and a.endswith(f":{port}") for a, _ in head_sockets)
        assert all(_host(a) in LOOPBACK for a, _ in head_sockets), head_sockets
        config = tmp_path / "gains.yaml"
        config.write_text(
            yaml.safe_dump(
                {
                    "name": "attached",
                    "trainable": "gains",
                    "num_samples": 2,
                    "search": {"algorithm": "random", "seed": 0},
                    "train_seeds": [1],
                    "validation_seeds": [2],
                    "space": {"env_kwargs": {"n_steps": 1}},
                }
            )
        )
        env = {**ray_env, "RAY_ADDRESS": f"127.0.0.1:{port}"}  # what --address auto finds
        log = tmp_path / "attached.log"
        out = tmp_path / "attached"
        proc = _driver(["--config", str(config), "--out", str(out), "--address", "auto"], env, log)
        assert _wait(proc, log, 240) == 0, log.read_text()[-3000:]
        text = log.read_text()
        assert f"Connecting to existing Ray cluster at address: 127.0.0.1:{port}" in text
        assert len(_results(out)) == 2
        from hexapod_env.baselines.tuned import load_tuned

        tuned = load_tuned(out / "tuned" / "attached.yaml")
        assert tuned.search["trials"] == 2 and tuned.search["validation_seeds"] == [2]
        assert set(tuned.validation) >= {"return", "x/mean_mm", "energy_J"}
        assert all(_host(a) in LOOPBACK for a, _ in _listening(_group(head.pid)))
    finally:
        _stop_group(head.pid)
        subprocess.run(["rm", "-rf", str(temp)], check=False)
    assert not _group(head.pid)


def test_search_algorithms_and_scheduler_are_tunes_and_optunas():
    import optuna
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.basic_variant import BasicVariantGenerator
    from ray.tune.search.optuna import OptunaSearch

    from hexapod_env.train.sweep import _scheduler, _search_alg

    gains = {
        "trainable": "gains",
        "train_seeds": [1],
        "validation_seeds": [2],
        "space": {"gain_factors": "auto"},
    }
    for name, sampler in (
        ("tpe", optuna.samplers.TPESampler),
        ("cmaes", optuna.samplers.CmaEsSampler),
    ):
        search = _search_alg(parse_sweep({**gains, "search": {"algorithm": name, "seed": 3}}))
        assert isinstance(search, OptunaSearch) and isinstance(search._sampler, sampler)
    grid = parse_sweep(_train(seed={"grid_search": [1, 2]}))
    assert isinstance(_search_alg(grid), BasicVariantGenerator) and _scheduler(grid) is None
    limited = parse_sweep({**_train(seed={"grid_search": [1, 2]}), "max_concurrent": 1})
    assert _search_alg(limited).max_concurrent == 1  # Tune would not apply it to a generator
    asha = parse_sweep(
        {**_train(timesteps=4000), "scheduler": {"type": "asha", "reduction_factor": 3}}
    )
    scheduler = _scheduler(asha)
    assert isinstance(scheduler, ASHAScheduler)
    assert scheduler._time_attr == "timesteps" and scheduler._max_t == 4000
    with pytest.raises(SweepError, match="needs trainable 'train'"):
        parse_sweep({**gains, "scheduler": {"type": "asha"}})
