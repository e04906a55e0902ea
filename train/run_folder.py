"""The run folder of :mod:`train.train`: what it holds, how it is written and read back.

A run folder (``--out``) is the run's whole state on disk. This module writes it (JSON written
atomically, the model with its VecNormalize statistics as JSON and its replay buffer as npz,
``checkpoints/step_<N>/`` folders made complete under a temporary name and then renamed, the
``checkpoints/latest.json`` manifest, ``run.json`` once the first checkpoint exists) and reads it
back without unpickling anything: the manifest and every file name in it checked to stay inside
the folder, the newest intact checkpoint found even when the manifest is lost, the run record
compared field by field on ``--resume``, the RNG state restored. :func:`lock_folder` keeps a second
process out of a folder being trained into (``train.lock``, an OS lock freed when the process
dies). :class:`RunFolder` is the state of one folder while it trains; what is trained and how it
is scored is :mod:`train.train`'s.
"""

from __future__ import annotations

import fcntl
import json
import math
import os
import random
import re
import shutil
import time
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize

from baselines.models import NORMALIZATION_FILE, atomic_write, save_normalization
from eval.metrics import jsonable

__all__ = [
    "CHECKPOINT_FORMAT",
    "LOCK_FILE",
    "RESUMABLE_CHANGES",
    "RUN_FORMAT",
    "RUN_OUTPUTS",
    "RunFolder",
    "TrainingError",
    "check_writable",
    "checkpoint_state",
    "clear_outputs",
    "compare_records",
    "find_checkpoint",
    "inside",
    "load_buffer",
    "lock_folder",
    "read_json",
    "restore_run",
    "rng_state",
    "save_model",
    "set_rng_state",
    "write_json",
]

LOCK_FILE = "train.lock"
CHECKPOINT_FORMAT = "hexapod_env/checkpoint/1"
RUN_FORMAT = "hexapod_env/run/1"
# run-record fields a resumed run may change (everything else must match)
RESUMABLE_CHANGES = ("timesteps", "test_seed", "test_episodes", "config_file", "hexapod_env")
# what a run folder holds; a folder without run.json holds no run and these are cleared
RUN_OUTPUTS = (
    "tb",
    "checkpoints",
    "best",
    "final",
    "final_eval",
    "evaluations.json",
    "learning_curve.png",
)
_STEP_DIR = re.compile(r"^step_(\d+)$")


class TrainingError(RuntimeError):
    """A run that cannot start or resume as asked (the message says why and what to do)."""


# --- files of the folder --------------------------------------------------------------------------
def inside(folder: Path, name) -> Path:
    """``folder / name`` for a plain file name; a name that leaves the folder is refused."""
    if (
        not isinstance(name, str)
        or name in ("", ".", "..")
        or Path(name).name != name
        or "\\" in name
    ):
        raise TrainingError(
            f"{folder}: the name {name!r} in a manifest is not a file name inside the run "
            "folder; refusing to follow it"
        )
    return folder / name


def read_json(path: Path, what: str):
    try:
        return json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise TrainingError(f"{path} ({what}) is not valid JSON: {exc}") from None


def write_json(path: Path, data) -> None:
    text = json.dumps(jsonable(data), indent=1, allow_nan=False)
    atomic_write(path, lambda p: Path(p).write_text(text))


def _check_count(value, name: str, where: Path) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise TrainingError(f"{where}: {name} must be an integer >= 0, got {value!r}")
    return value


def _check_evaluations(data, where: Path, upto: int | None = None) -> dict:
    if not isinstance(data, dict) or not isinstance(data.get("history"), list):
        raise TrainingError(f"{where}: evaluations must be a mapping with a 'history' list")
    if not isinstance(data.get("seeds"), list) or not isinstance(data.get("baseline"), dict):
        raise TrainingError(f"{where}: evaluations need 'seeds' and the 'baseline' scores")
    last = -1
    for entry in data["history"]:
        if not isinstance(entry, dict):
            raise TrainingError(f"{where}: every history entry must be a mapping")
        steps = _check_count(entry.get("timesteps"), "history timesteps", where)
        if steps <= last or (upto is not None and steps > upto):
            raise TrainingError(
                f"{where}: history timesteps must increase and stay <= {upto}, got {steps}"
            )
        ret = entry.get("return")
        if isinstance(ret, bool) or not isinstance(ret, (int, float)):
            raise TrainingError(f"{where}: history return must be a number, got {ret!r}")
        last = steps
    return data


# --- what a checkpoint holds besides the weights --------------------------------------------------
def rng_state(model) -> dict:
    """Python, numpy, torch and the model's action-space generators, as JSON data."""
    version, internal, gauss = random.getstate()
    # SB3 seeds and draws from the legacy global generator (set_random_seed, action noise)
    name, keys, pos, has_gauss, cached = np.random.get_state()  # noqa: NPY002
    return {
        "python": [version, list(internal), gauss],
        "numpy": [name, keys.tolist(), int(pos), int(has_gauss), float(cached)],
        "torch": torch.get_rng_state().tolist(),
        "action_space": model.action_space.np_random.bit_generator.state,
    }


def set_rng_state(model, state: dict) -> None:
    version, internal, gauss = state["python"]
    random.setstate((version, tuple(internal), gauss))
    name, keys, pos, has_gauss, cached = state["numpy"]
    np.random.set_state((name, np.asarray(keys, dtype=np.uint32), pos, has_gauss, cached))  # noqa: NPY002
    torch.set_rng_state(torch.tensor(state["torch"], dtype=torch.uint8))
    model.action_space.np_random.bit_generator.state = state["action_space"]


_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _save_buffer(buffer, path: Path) -> None:
    """A replay buffer as npz (its filled part, numbers only)."""
    n = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {k: getattr(buffer, k)[:n] for k in _BUFFER_ARRAYS if hasattr(buffer, k)}
    meta = np.array([buffer.pos, int(buffer.full), buffer.buffer_size], dtype=np.int64)

    def write(p):
        with open(p, "wb") as fh:
            np.savez(fh, meta=meta, **arrays)

    atomic_write(path, write)


def load_buffer(buffer, path: Path) -> None:
    try:
        with np.load(path, allow_pickle=False) as data:
            pos, full, size = (int(v) for v in data["meta"])
            if size != buffer.buffer_size:
                raise ValueError(
                    f"{size} transitions, the model's buffer holds {buffer.buffer_size}"
                )
            n = size if full else pos
            for key in _BUFFER_ARRAYS:
                if hasattr(buffer, key):
                    target = getattr(buffer, key)
                    if data[key].shape != (n, *target.shape[1:]):
                        raise ValueError(f"{key} has shape {data[key].shape}")
                    target[:n] = data[key]
    except (OSError, KeyError, ValueError, EOFError) as exc:
        raise TrainingError(f"--resume: replay buffer {path} cannot be loaded ({exc})") from None
    buffer.pos, buffer.full = pos, bool(full)


def save_model(model, folder: Path, with_buffer: bool = False) -> dict:
    """Model (+ VecNormalize statistics as JSON, + the replay buffer as npz if asked) into
    ``folder``; returns the file names (those :mod:`eval.evaluate` looks for)."""
    folder.mkdir(parents=True, exist_ok=True)
    files = {"model": "model.zip"}
    atomic_write(folder / files["model"], lambda p: model.save(p))
    venv = model.get_env()
    if isinstance(venv, VecNormalize):
        files["vecnormalize"] = NORMALIZATION_FILE
        atomic_write(folder / NORMALIZATION_FILE, lambda p: save_normalization(venv, p))
    if with_buffer and getattr(model, "replay_buffer", None) is not None:
        files["replay_buffer"] = "replay_buffer.npz"
        _save_buffer(model.replay_buffer, folder / files["replay_buffer"])
    return files


# --- checkpoints ----------------------------------------------------------------------------------
def find_checkpoint(out: Path) -> Path:
    """The folder of the newest intact checkpoint of the run in ``out``.

    ``checkpoints/latest.json`` names it; when that manifest is missing or unreadable the newest
    intact ``step_<N>`` folder is used instead (with a warning). A name that leaves the run
    folder is refused. TrainingError when no checkpoint is intact."""
    folder = out / "checkpoints"
    manifest = folder / "latest.json"
    problem = "no latest.json"
    if manifest.exists():
        try:
            data = json.loads(manifest.read_text())
            name, steps = data["checkpoint"], data["timesteps"]
        except (OSError, UnicodeDecodeError, json.JSONDecodeError, KeyError, TypeError) as exc:
            problem = f"{manifest} is corrupt ({type(exc).__name__}: {exc})"
        else:
            path = inside(folder, name)  # a name leaving the run folder is refused, not skipped
            if _STEP_DIR.match(name) is None:
                problem = f"{manifest}: checkpoint {name!r} is not a step_<N> folder"
            elif isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
                problem = f"{manifest}: timesteps must be an integer >= 0, got {steps!r}"
            else:
                reason = _intact(path)
                if reason is None and checkpoint_state(path)["timesteps"] == steps:
                    return path
                problem = f"{manifest} names {name}, which is not intact ({reason or 'timesteps'})"
    candidates = sorted(
        (p for p in folder.glob("step_*") if _STEP_DIR.match(p.name) and p.is_dir()),
        key=lambda p: int(p.name.split("_")[1]),
        reverse=True,
    )
    for path in candidates:
        if _intact(path) is None:
            print(f"warning: {problem}; resuming from {path.name}, the newest intact checkpoint")
            return path
    raise TrainingError(
        f"--resume: no intact checkpoint in {folder} ({problem}; {len(candidates)} step folders, "
        "none complete); start a new run with another --out"
    )


def checkpoint_state(path: Path) -> dict:
    state = read_json(path / "state.json", "checkpoint state")
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise TrainingError(f"{path / 'state.json'}: not a {CHECKPOINT_FORMAT} file")
    _check_count(state.get("timesteps"), "timesteps", path / "state.json")
    files = state.get("files")
    if not isinstance(files, dict) or "model" not in files:
        raise TrainingError(f"{path / 'state.json'}: files must name the model")
    for name in files.values():
        inside(path, name)
    return state


def _intact(path: Path) -> str | None:
    """None if the checkpoint folder is complete and readable, else why not."""
    try:
        state = checkpoint_state(path)
        for name in state["files"].values():
            if not (path / name).is_file():
                return f"{name} is missing"
        if (path / "evaluations.json").exists():
            _check_evaluations(
                read_json(path / "evaluations.json", "evaluations"),
                path / "evaluations.json",
                state["timesteps"],
            )
    except TrainingError as exc:
        return str(exc)
    return None


# --- the folder -----------------------------------------------------------------------------------
def check_writable(out: Path) -> None:
    if not os.access(out, os.W_OK | os.X_OK):
        raise TrainingError(f"--out {out} is not writable")


def lock_folder(out: Path):
    """Hold an exclusive OS lock on ``out/train.lock`` (freed by the OS when the process
    dies, so a restarted worker never meets a stale lock)."""
    fh = open(out / LOCK_FILE, "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.seek(0)
        holder = fh.read().strip() or "?"
        fh.close()
        raise TrainingError(
            f"{out} is being trained into by another process (pid {holder}); wait for it or "
            "use another --out"
        ) from None
    fh.seek(0)
    fh.truncate()
    fh.write(str(os.getpid()))
    fh.flush()
    return fh


def restore_run(checkpoint_dir: str | Path, out: str | Path) -> Path:
    """Make ``out`` a run folder that ``--resume`` continues from ``checkpoint_dir`` (a
    ``step_<N>`` folder as passed to ``report``, e.g. restored by Ray Tune). ``out`` must be
    empty, absent, or the run the checkpoint came from. Returns ``out``."""
    src, out = Path(checkpoint_dir), Path(out)
    reason = _intact(src)
    if reason is not None:
        raise TrainingError(f"{src} is not an intact checkpoint: {reason}")
    record = read_json(src / "run.json", "run record")
    if (out / "run.json").exists():
        current = read_json(out / "run.json", "run record")
        compare_records(current, record, out)
    elif out.exists() and any(p.name in RUN_OUTPUTS for p in out.iterdir()):
        clear_outputs(out)
    steps = checkpoint_state(src)["timesteps"]
    dest = out / "checkpoints" / f"step_{steps}"  # whatever the copy's folder is called
    dest.parent.mkdir(parents=True, exist_ok=True)
    if dest.resolve() != src.resolve():
        if dest.exists():
            shutil.rmtree(dest)
        shutil.copytree(src, dest)
    write_json(out / "checkpoints" / "latest.json", {"checkpoint": dest.name, "timesteps": steps})
    write_json(out / "run.json", record)
    if (dest / "evaluations.json").exists():
        shutil.copyfile(dest / "evaluations.json", out / "evaluations.json")
    if (dest / "best").is_dir():
        shutil.rmtree(out / "best", ignore_errors=True)
        shutil.copytree(dest / "best", out / "best")
    return out


def clear_outputs(out: Path) -> None:
    for name in RUN_OUTPUTS:
        path = out / name
        if path.is_dir():
            shutil.rmtree(path)
        elif path.exists():
            path.unlink()


def _canonical(value):
    return json.loads(json.dumps(jsonable(value), sort_keys=True, default=str))


def compare_records(old: dict, new: dict, out: Path) -> None:
    if not isinstance(old, dict) or old.get("format") != RUN_FORMAT:
        raise TrainingError(
            f"{out / 'run.json'} is not a {RUN_FORMAT} run record; resume it with the version "
            "that wrote it or use another --out"
        )
    for key in sorted(set(old) | set(new)):
        if key in RESUMABLE_CHANGES:
            continue
        a, b = _canonical(old.get(key)), _canonical(new.get(key))
        if a != b:
            if isinstance(a, dict) and isinstance(b, dict):
                sub = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
                detail = ", ".join(f"{key}.{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in sub)
            else:
                detail = f"{key}: {a!r} -> {b!r}"
            raise TrainingError(
                f"--resume: the run in {out} differs in field {key!r} ({detail}); resume with "
                f"the same settings (only {', '.join(RESUMABLE_CHANGES[:3])} may change) or use "
                "another --out"
            )


class RunFolder:
    """The state of one run folder while it trains: its run record, the held-out evaluations so
    far (``evaluations.json``), the best validation return (``best/``) and its checkpoints.

    Args:
        out: the run folder.
        record: the run record (``run.json``).
        keep_checkpoints: ``step_<N>`` folders kept (the newest).
        seeds: the validation seeds the evaluations are scored on (written beside them).
    """

    def __init__(self, out: Path, record: dict, keep_checkpoints: int, seeds: list[int]):
        self.out, self.record, self.keep_checkpoints = out, record, keep_checkpoints
        self.seeds = seeds
        self.history: list[dict] = []
        self.baseline: dict | None = None
        self.best = -math.inf
        self.last_eval = 0
        self.last_checkpoint = 0

    def evaluations(self) -> dict:
        return {"baseline": self.baseline, "seeds": self.seeds, "history": self.history}

    def save_checkpoint(self, model, steps: int) -> Path:
        """A complete, self-contained checkpoint of this step; returns its folder."""
        folder = self.out / "checkpoints"
        final = folder / f"step_{steps}"
        tmp = folder / f"step_{steps}.tmp"
        if tmp.exists():
            shutil.rmtree(tmp)
        files = save_model(model, tmp, with_buffer=True)
        if (self.out / "best").is_dir():
            shutil.copytree(self.out / "best", tmp / "best")
        if self.baseline is not None:
            write_json(tmp / "evaluations.json", self.evaluations())
        write_json(tmp / "run.json", self.record)
        state = {
            "format": CHECKPOINT_FORMAT,
            "timesteps": steps,
            "files": files,
            "n_updates": int(getattr(model, "_n_updates", 0)),
            "best_return": self.best if math.isfinite(self.best) else None,
            "last_eval": self.last_eval,
            "rng": rng_state(model),
            "time": time.time(),
        }
        write_json(tmp / "state.json", state)
        if final.exists():
            shutil.rmtree(final)
        os.replace(tmp, final)
        write_json(folder / "latest.json", {"checkpoint": final.name, "timesteps": steps})
        self.last_checkpoint = steps
        if not (self.out / "run.json").exists():  # the run record follows the first checkpoint
            write_json(self.out / "run.json", self.record)
        old = sorted(
            (p for p in folder.glob("step_*") if _STEP_DIR.match(p.name)),
            key=lambda p: int(p.name.split("_")[1]),
        )
        for stale in old[: -self.keep_checkpoints]:
            shutil.rmtree(stale, ignore_errors=True)
        return final

    def restore(self, checkpoint: Path, model) -> None:
        """Roll the folder's evaluations and ``best/`` back to ``checkpoint``."""
        state = checkpoint_state(checkpoint)
        self.last_checkpoint = state["timesteps"]
        self.last_eval = int(state.get("last_eval", 0) or 0)
        best = state.get("best_return")
        self.best = float(best) if isinstance(best, (int, float)) else -math.inf
        evals = checkpoint / "evaluations.json"
        if evals.exists():
            data = _check_evaluations(read_json(evals, "evaluations"), evals)
            self.baseline, self.history = data["baseline"], data["history"]
            shutil.copyfile(evals, self.out / "evaluations.json")
        else:
            (self.out / "evaluations.json").unlink(missing_ok=True)
        if (self.out / "best").exists():
            shutil.rmtree(self.out / "best")
        if (checkpoint / "best").is_dir():
            shutil.copytree(checkpoint / "best", self.out / "best")
