"""The run folder of :mod:`hexapod_env.train.train`: what it holds, how it is written and read back.

A run folder (``--out``) is the run's whole state on disk. This module writes it (JSON written
atomically, the model with its VecNormalize statistics as JSON and its replay buffer as npz,
``checkpoints/step_<N>/`` folders made complete under a temporary name and then renamed, the
``checkpoints/latest.json`` manifest, ``run.json`` once the first checkpoint exists) and reads it
back without unpickling anything: the manifest and every file name in it checked to stay inside
the folder, the newest intact checkpoint found even when the manifest is lost, the run record
compared field by field on ``--resume``, the RNG state restored. :func:`lock_folder` keeps a second
process out of a folder being trained into (``train.lock``, an OS lock freed when the process
dies). :class:`RunFolder` is the state of one folder while it trains; what is trained and how it
is scored is :mod:`hexapod_env.train.train`'s.

Every file of the folder is read and written with :mod:`hexapod_env.folder_files`, by its name
inside the run folder: no link in the folder is followed (a linked ``train.lock``, output,
``step_<N>`` folder or ``best/`` is refused or skipped, never written through or copied in),
only regular files are read (a FIFO is refused, not waited on), sizes are bounded, and every
file is written atomically (a full disk leaves the previous file, never half of one).
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import random
import re
import time
import zipfile
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.vec_env import VecNormalize

from hexapod_env.baselines.models import NORMALIZATION_FILE, save_normalization
from hexapod_env.eval.metrics import jsonable
from hexapod_env.folder_files import (
    MAX_LARGE_BYTES,
    FolderFileError,
    FolderLockedError,
    atomic_write,
    atomic_write_text,
    copy_file_inside,
    copy_tree_inside,
    kind_inside,
    list_inside,
    lock_inside,
    make_dirs_inside,
    open_inside,
    read_json_inside,
    relative_name,
    remove_inside,
    replace_inside,
)

__all__ = [
    "CHECKPOINT_FORMAT",
    "LOCK_FILE",
    "RESUMABLE_CHANGES",
    "RUN_FORMAT",
    "RUN_OUTPUTS",
    "RunFolder",
    "TrainingError",
    "check_evaluations",
    "check_outputs",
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
    "resumable_steps",
    "rng_state",
    "run_folder_relative_log",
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
# what each of them is when present (anything else, a link above all, is refused on --resume)
_OUTPUT_KINDS = {name: "dir" for name in RUN_OUTPUTS} | {
    "evaluations.json": "file",
    "learning_curve.png": "file",
    "run.json": "file",
}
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


def _sub(*parts: str) -> str:
    """A name inside a folder from its parts (empty parts dropped)."""
    return "/".join(p for p in parts if p)


def _where(path: Path, folder: Path | None) -> tuple[Path, str]:
    """(the folder to read from, ``path``'s name inside it): ``path`` itself by default."""
    if folder is None:
        return Path(path), ""
    return Path(folder), relative_name(folder, path)


def read_json(folder: Path, name: str, what: str):
    """The JSON file ``name`` of ``folder`` (a regular file reached without following a link)."""
    try:
        return read_json_inside(folder, name)
    except FolderFileError as exc:
        raise TrainingError(f"{exc} ({what})") from None
    except ValueError as exc:
        raise TrainingError(f"{Path(folder) / name} ({what}) is not valid JSON: {exc}") from None


def write_json(folder: Path, name: str, data) -> None:
    """``data`` as JSON into the file ``name`` of ``folder``, atomically."""
    text = json.dumps(jsonable(data), indent=1, allow_nan=False)
    atomic_write_text(folder, name, text)


def _check_count(value, name: str, where: Path) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise TrainingError(f"{where}: {name} must be an integer >= 0, got {value!r}")
    return value


_CURVE_KEYS = ("return", "error_mm", "energy_J")  # what every evaluation holds (the curve's)


def _check_point(point, what: str, where: Path) -> None:
    """A curve point (the baseline's or one evaluation's): the curve's numbers, its metrics."""
    if not isinstance(point, dict):
        raise TrainingError(f"{where}: {what} must be a mapping, got {point!r}")
    for key in _CURVE_KEYS:
        value = point.get(key)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise TrainingError(f"{where}: {what} {key} must be a number, got {value!r}")
    metrics = point.get("metrics", {})
    if not isinstance(metrics, dict) or any(
        isinstance(v, bool) or not isinstance(v, (int, float)) for v in metrics.values()
    ):
        raise TrainingError(f"{where}: {what} metrics must map names to numbers")


def check_evaluations(data, where: Path, upto: int | None = None) -> dict:
    """``data`` if it is what ``evaluations.json`` holds (the baseline's and every evaluation's
    return, error and energy as numbers, timesteps increasing up to ``upto``), else a
    :class:`TrainingError` naming what is wrong."""
    if not isinstance(data, dict) or not isinstance(data.get("history"), list):
        raise TrainingError(f"{where}: evaluations must be a mapping with a 'history' list")
    if not isinstance(data.get("seeds"), list) or not isinstance(data.get("baseline"), dict):
        raise TrainingError(f"{where}: evaluations need 'seeds' and the 'baseline' scores")
    _check_point(data["baseline"], "baseline", where)
    last = -1
    for entry in data["history"]:
        if not isinstance(entry, dict):
            raise TrainingError(f"{where}: every history entry must be a mapping")
        steps = _check_count(entry.get("timesteps"), "history timesteps", where)
        if steps <= last or (upto is not None and steps > upto):
            raise TrainingError(
                f"{where}: history timesteps must increase and stay <= {upto}, got {steps}"
            )
        _check_point(entry, "history", where)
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


_BIT_GENERATORS = ("PCG64", "PCG64DXSM", "MT19937", "Philox", "SFC64")


def _check_rng(state, where: Path) -> None:
    """A state of :func:`rng_state` that :func:`set_rng_state` can restore: tried on fresh
    generators (never the process's own), so a corrupt one is refused before any is set."""
    try:
        if not isinstance(state, dict):
            raise TypeError(f"a mapping expected, got {type(state).__name__}")
        version, internal, gauss = state["python"]
        random.Random().setstate((version, tuple(internal), gauss))
        name, keys, pos, has_gauss, cached = state["numpy"]
        keys = np.asarray(keys, dtype=np.int64)
        if keys.shape != (624,) or keys.min() < 0 or keys.max() > 2**32 - 1:
            raise ValueError("numpy keys must be 624 integers in [0, 2**32 - 1]")
        np.random.RandomState().set_state((name, keys.astype(np.uint32), pos, has_gauss, cached))
        torch_state = np.asarray(state["torch"], dtype=np.int64)
        if torch_state.shape != tuple(torch.get_rng_state().shape) or not (
            torch_state.min() >= 0 and torch_state.max() <= 255
        ):
            raise ValueError(f"torch state must be {torch.get_rng_state().numel()} bytes")
        torch.Generator().set_state(torch.tensor(torch_state, dtype=torch.uint8))
        action = state["action_space"]
        kind = action.get("bit_generator") if isinstance(action, dict) else None
        if kind not in _BIT_GENERATORS:
            raise ValueError(f"action_space bit_generator {kind!r}")
        getattr(np.random, kind)().state = action
    except (TypeError, ValueError, KeyError, IndexError, OverflowError, RuntimeError) as exc:
        raise TrainingError(f"{where}: rng is not a saved random state ({exc})") from None


_BUFFER_ARRAYS = ("observations", "next_observations", "actions", "rewards", "dones", "timeouts")


def _save_buffer(buffer, folder: Path, name: str) -> None:
    """A replay buffer as npz (its filled part, numbers only)."""
    n = buffer.buffer_size if buffer.full else buffer.pos
    arrays = {k: getattr(buffer, k)[:n] for k in _BUFFER_ARRAYS if hasattr(buffer, k)}
    meta = np.array([buffer.pos, int(buffer.full), buffer.buffer_size], dtype=np.int64)
    atomic_write(folder, name, lambda fh: np.savez(fh, meta=meta, **arrays))


def load_buffer(buffer, folder: Path, name: str) -> None:
    """Fill ``buffer`` from the npz file ``name`` of run folder ``folder``."""
    path = Path(folder) / name
    # the file holds at most the buffer's arrays (npz without compression) and its headers
    limit = sum(getattr(buffer, k).nbytes for k in _BUFFER_ARRAYS if hasattr(buffer, k)) + 2**20
    try:
        fh = open_inside(folder, name, "rb", limit)
    except FolderFileError as exc:
        raise TrainingError(f"--resume: replay buffer not loaded: {exc}") from None
    try:
        with fh, np.load(fh, allow_pickle=False) as data:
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


@contextlib.contextmanager
def run_folder_relative_log(model, folder: Path):
    """While saving: the model's TensorBoard folder (``tensorboard_log``, which SB3 stores in the
    zip's ``data`` entry) relative to the run folder (``tb``), so that a model file names no
    folder of the machine it was trained on; restored afterwards (training logs where it did)."""
    log = getattr(model, "tensorboard_log", None)
    if log is not None:
        model.tensorboard_log = Path(os.path.relpath(log, folder)).as_posix()
    try:
        yield
    finally:
        if log is not None:
            model.tensorboard_log = log


def save_model(model, folder: Path, name: str, with_buffer: bool = False) -> dict:
    """Model (+ VecNormalize statistics as JSON, + the replay buffer as npz if asked) into the
    folder ``name`` of run folder ``folder``; returns the file names (those
    :mod:`hexapod_env.eval.evaluate` looks for). The model names its TensorBoard folder relative
    to the run folder (:func:`run_folder_relative_log`)."""
    make_dirs_inside(folder, name)
    files = {"model": "model.zip"}
    with run_folder_relative_log(model, folder):
        atomic_write(folder, _sub(name, files["model"]), model.save)  # SB3 saves into a file
    venv = model.get_env()
    if isinstance(venv, VecNormalize):
        files["vecnormalize"] = NORMALIZATION_FILE
        save_normalization(venv, Path(folder) / name / NORMALIZATION_FILE, folder)
    if with_buffer and getattr(model, "replay_buffer", None) is not None:
        files["replay_buffer"] = "replay_buffer.npz"
        _save_buffer(model.replay_buffer, folder, _sub(name, files["replay_buffer"]))
    return files


# --- checkpoints ----------------------------------------------------------------------------------
def _step_folders(out: Path) -> list[str]:
    """The ``step_<N>`` folders of ``out/checkpoints`` (real folders, not links), oldest first."""
    try:
        entries = list_inside(out, "checkpoints")
    except FolderFileError as exc:
        raise TrainingError(f"--resume: {exc}; start a new run with another --out") from None
    names = [n for n, kind in entries.items() if kind == "dir" and _STEP_DIR.match(n)]
    return sorted(names, key=lambda n: int(n.split("_")[1]))


def find_checkpoint(out: Path, quiet: bool = False) -> Path:
    """The folder of the newest intact checkpoint of the run in ``out``.

    ``checkpoints/latest.json`` names it; when that manifest is missing or unreadable the newest
    intact ``step_<N>`` folder is used instead (with a warning, unless ``quiet``). A name that
    leaves the run folder is refused; a ``step_<N>`` that is a link is never followed.
    TrainingError when no checkpoint is intact."""
    folder = out / "checkpoints"
    manifest = folder / "latest.json"
    problem = "no latest.json"
    candidates = _step_folders(out)[::-1]  # checks that checkpoints/ is a folder, not a link
    if kind_inside(out, "checkpoints/latest.json") is not None:
        try:
            data = read_json_inside(out, "checkpoints/latest.json")
            name, steps = data["checkpoint"], data["timesteps"]
        except FolderFileError as exc:
            problem = str(exc)
        except (ValueError, KeyError, TypeError) as exc:
            problem = f"{manifest} is corrupt ({type(exc).__name__}: {exc})"
        else:
            path = inside(folder, name)  # a name leaving the run folder is refused, not skipped
            if _STEP_DIR.match(name) is None:
                problem = f"{manifest}: checkpoint {name!r} is not a step_<N> folder"
            elif isinstance(steps, bool) or not isinstance(steps, int) or steps < 0:
                problem = f"{manifest}: timesteps must be an integer >= 0, got {steps!r}"
            else:
                reason = _intact(path, out)
                if reason is None and checkpoint_state(path, out)["timesteps"] == steps:
                    return path
                problem = f"{manifest} names {name}, which is not intact ({reason or 'timesteps'})"
    for name in candidates:
        if _intact(folder / name, out) is None:
            if not quiet:
                print(f"warning: {problem}; resuming from {name}, the newest intact checkpoint")
            return folder / name
    raise TrainingError(
        f"--resume: no intact checkpoint in {folder} ({problem}; {len(candidates)} step folders, "
        "none complete); start a new run with another --out"
    )


def resumable_steps(out: Path) -> int | None:
    """The timesteps of the newest intact checkpoint in ``out`` (None: none), found quietly."""
    try:
        return checkpoint_state(find_checkpoint(out, quiet=True), out)["timesteps"]
    except (TrainingError, FolderFileError):
        return None


def checkpoint_state(path: Path, folder: Path | None = None) -> dict:
    """The checked ``state.json`` of checkpoint folder ``path`` (inside run folder ``folder``:
    nothing between the two is a link; by default ``path`` stands alone)."""
    root, prefix = _where(path, folder)
    where = Path(path) / "state.json"
    state = read_json(root, _sub(prefix, "state.json"), "checkpoint state")
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise TrainingError(f"{where}: not a {CHECKPOINT_FORMAT} file")
    _check_count(state.get("timesteps"), "timesteps", where)
    _check_count(state.get("n_updates", 0), "n_updates", where)
    _check_count(state.get("last_eval", 0) or 0, "last_eval", where)
    best = state.get("best_return")
    if best is not None and (isinstance(best, bool) or not isinstance(best, (int, float))):
        raise TrainingError(f"{where}: best_return must be a number or null, got {best!r}")
    _check_rng(state.get("rng"), where)
    files = state.get("files")
    if not isinstance(files, dict) or "model" not in files:
        raise TrainingError(f"{where}: files must name the model")
    for name in files.values():
        inside(Path(path), name)
    return state


# an entry each zip of a checkpoint holds (SB3's network, the buffer's counters)
_ZIP_MEMBERS = {".zip": "policy.pth", ".npz": "meta.npy"}
_END_OF_ZIP = b"PK\x05\x06"  # the end-of-central-directory record: a whole zip ends with it


def _damaged(folder: Path, name: str) -> str | None:
    """None if the checkpoint file ``name`` of ``folder`` reads whole, else what is wrong: a
    ``.zip`` / ``.npz`` (model, replay buffer) must end with its central directory, hold its
    entries and pass their CRC checks (a truncated or overwritten one does not: a truncated SB3
    zip can even look like the zip of one of its own tensors), a ``.json`` must parse."""
    suffix = Path(name).suffix
    try:
        if suffix in _ZIP_MEMBERS:
            with open_inside(folder, name, "rb", MAX_LARGE_BYTES) as fh:
                size = fh.seek(0, os.SEEK_END)
                fh.seek(max(size - 22, 0))  # the record's size without a comment (none is written)
                if size < 22 or fh.read(4) != _END_OF_ZIP:
                    return "it does not end with a zip directory: truncated or overwritten"
                with zipfile.ZipFile(fh) as zf:
                    if _ZIP_MEMBERS[suffix] not in zf.namelist():
                        return f"no {_ZIP_MEMBERS[suffix]} in it"
                    bad = zf.testzip()
            return None if bad is None else f"{bad} fails its CRC check"
        if suffix == ".json":
            read_json_inside(folder, name)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


def _intact(path: Path, folder: Path | None = None) -> str | None:
    """None if the checkpoint folder is complete and readable, else why not: every field of its
    ``state.json`` of the right kind (the RNG state restorable), every file it names whole
    (:func:`_damaged`), its evaluations well formed; a link anywhere in it makes it not intact
    (nothing is followed out of it)."""
    root, prefix = _where(path, folder)
    try:
        kind = kind_inside(root, prefix) if prefix else "dir"
        if kind != "dir":
            return f"{path} is {'missing' if kind is None else f'a {kind}, not a folder'}"
        state = checkpoint_state(path, folder)
        for name in state["files"].values():
            kind = kind_inside(root, _sub(prefix, name))
            if kind != "file":
                return f"{name} is {'missing' if kind is None else f'a {kind}, not a file'}"
            damage = _damaged(root, _sub(prefix, name))
            if damage:
                return f"{name} is damaged ({damage})"
        if kind_inside(root, _sub(prefix, "evaluations.json")) is not None:
            check_evaluations(
                read_json(root, _sub(prefix, "evaluations.json"), "evaluations"),
                Path(path) / "evaluations.json",
                state["timesteps"],
            )
        kind = kind_inside(root, _sub(prefix, "best"))
        if kind not in (None, "dir"):
            return f"best is a {kind}, not a folder"
        if kind == "dir":
            odd = {n: k for n, k in list_inside(root, _sub(prefix, "best")).items() if k != "file"}
            if odd:
                return f"best/ holds what is not a regular file: {odd}"
    except (TrainingError, FolderFileError) as exc:
        return str(exc)
    return None


# --- the folder -----------------------------------------------------------------------------------
def check_writable(out: Path) -> None:
    if not os.access(out, os.W_OK | os.X_OK):
        raise TrainingError(f"--out {out} is not writable")


def check_outputs(out: Path) -> None:
    """Refuse a run folder whose outputs are not what this module writes there (a link above
    all: it would be written through, or what it points to copied in), before any work."""
    try:
        entries = list_inside(out)
        tb = list_inside(out, "tb") if entries.get("tb") == "dir" else {}
    except FolderFileError as exc:
        raise TrainingError(f"{exc}; use another --out") from None
    odd = [(name, kind) for name, kind in entries.items() if name in _OUTPUT_KINDS]
    odd = [(name, kind) for name, kind in odd if kind != _OUTPUT_KINDS[name]]
    odd += [(f"tb/{name}", kind) for name, kind in tb.items() if kind != "dir"]
    if odd:
        name, kind = odd[0]
        expected = _OUTPUT_KINDS.get(name, "dir").replace("dir", "folder")
        raise TrainingError(
            f"{out / name} is a {kind}, not the {expected} the run keeps there (a run folder "
            "holds no links, FIFOs or devices, and nothing is read or written through them): "
            "remove it, or use another --out"
        )


def lock_folder(out: Path):
    """Hold an exclusive OS lock on ``out/train.lock`` (freed by the OS when the process
    dies, so a restarted worker never meets a stale lock); a lock file that is a link or not a
    regular file is refused, never written through."""
    try:
        return lock_inside(out, LOCK_FILE)
    except FolderLockedError as exc:
        raise TrainingError(
            f"{out} is being trained into by another process (pid {exc.holder}); wait for it or "
            "use another --out"
        ) from None
    except FolderFileError as exc:
        raise TrainingError(f"{exc}; the run folder cannot be locked: use another --out") from None


def restore_run(checkpoint_dir: str | Path, out: str | Path) -> Path:
    """Make ``out`` a run folder that ``--resume`` continues from ``checkpoint_dir`` (a
    ``step_<N>`` folder as passed to ``report``, e.g. restored by Ray Tune). ``out`` must be
    empty, absent, or the run the checkpoint came from. Returns ``out``."""
    src, out = Path(checkpoint_dir), Path(out)
    reason = _intact(src)
    if reason is not None:
        raise TrainingError(f"{src} is not an intact checkpoint: {reason}")
    record = read_json(src, "run.json", "run record")
    out.mkdir(parents=True, exist_ok=True)
    if kind_inside(out, "run.json") is not None:
        current = read_json(out, "run.json", "run record")
        compare_records(current, record, out)
    elif any(name in RUN_OUTPUTS for name in list_inside(out)):
        clear_outputs(out)
    steps = checkpoint_state(src)["timesteps"]
    dest = f"checkpoints/step_{steps}"  # whatever the copy's folder is called
    make_dirs_inside(out, "checkpoints")
    if not (kind_inside(out, dest) == "dir" and os.path.samefile(out / dest, src)):
        remove_inside(out, dest)
        copy_tree_inside(src, "", out, dest)  # regular files only: a link in it is refused
    write_json(out, "checkpoints/latest.json", {"checkpoint": f"step_{steps}", "timesteps": steps})
    write_json(out, "run.json", record)
    if kind_inside(out, f"{dest}/evaluations.json") == "file":
        copy_file_inside(out, f"{dest}/evaluations.json", out, "evaluations.json")
    if kind_inside(out, f"{dest}/best") == "dir":
        remove_inside(out, "best")
        copy_tree_inside(out, f"{dest}/best", out, "best")
    return out


def clear_outputs(out: Path) -> None:
    """Remove what a run writes (a link among them is removed, not followed)."""
    for name in RUN_OUTPUTS:
        remove_inside(out, name)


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
        """A complete, self-contained checkpoint of this step; returns its folder. It is made
        under a temporary name and renamed when complete: a failure (a full disk) removes the
        partial folder and leaves the checkpoints as they were."""
        out = self.out
        final, tmp = f"checkpoints/step_{steps}", f"checkpoints/step_{steps}.tmp"
        remove_inside(out, tmp)
        try:
            self._write_checkpoint(model, steps, tmp)
        except BaseException:
            with contextlib.suppress(OSError):
                remove_inside(out, tmp)
            raise
        remove_inside(out, final)
        replace_inside(out, tmp, final)
        write_json(
            out, "checkpoints/latest.json", {"checkpoint": f"step_{steps}", "timesteps": steps}
        )
        self.last_checkpoint = steps
        if kind_inside(out, "run.json") is None:  # the run record follows the first checkpoint
            write_json(out, "run.json", self.record)
        for stale in _step_folders(out)[: -self.keep_checkpoints]:
            with contextlib.suppress(OSError):
                remove_inside(out, f"checkpoints/{stale}")
        return out / final

    def _write_checkpoint(self, model, steps: int, tmp: str) -> None:
        files = save_model(model, self.out, tmp, with_buffer=True)
        if kind_inside(self.out, "best") == "dir":
            copy_tree_inside(self.out, "best", self.out, f"{tmp}/best")
        if self.baseline is not None:
            write_json(self.out, f"{tmp}/evaluations.json", self.evaluations())
        write_json(self.out, f"{tmp}/run.json", self.record)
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
        write_json(self.out, f"{tmp}/state.json", state)

    def restore(self, checkpoint: Path, model) -> None:
        """Roll the folder's evaluations and ``best/`` back to ``checkpoint``."""
        out = self.out
        state = checkpoint_state(checkpoint, out)
        self.last_checkpoint = state["timesteps"]
        self.last_eval = int(state.get("last_eval", 0) or 0)
        best = state.get("best_return")
        self.best = float(best) if isinstance(best, (int, float)) else -math.inf
        name = relative_name(out, checkpoint)
        evals = f"{name}/evaluations.json"
        if kind_inside(out, evals) is not None:
            data = check_evaluations(read_json(out, evals, "evaluations"), out / evals)
            self.baseline, self.history = data["baseline"], data["history"]
            copy_file_inside(out, evals, out, "evaluations.json")
        else:
            remove_inside(out, "evaluations.json")
        remove_inside(out, "best")
        if kind_inside(out, f"{name}/best") == "dir":
            copy_tree_inside(out, f"{name}/best", out, "best")
