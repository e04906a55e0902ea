"""Convert a model of an older ``hexapod_env.train.train`` run (pickled statistics) into the
pickle-free form.

    python -m hexapod_env.train.convert_run runs/old/best --trust-pickle --out runs/converted

Runs made before the pickle-free formats keep their VecNormalize statistics as
``vecnormalize.pkl`` and a ``run.json`` without the rl-zoo3 hyperparameter entry, so
:func:`hexapod_env.baselines.models.load_trained_policy` refuses them. This command, run *once,
where you trust the file* (a pickle runs code when opened: ``--trust-pickle`` says you made it),
writes a folder that it loads: ``model.zip`` (copied), ``vecnormalize.json`` and a ``run.json``
whose ``hyperparams`` are the shipped file's entry for the run's algorithm and mode, after
checking that they equal the hyperparameters the run was trained with (a mismatch is an error),
plus a ``converted_from`` record (source folder, its run record, the model file's SHA-256).
Files are read from the source without following a link (regular files only, bounded sizes) and
written atomically (:mod:`hexapod_env.folder_files`). Paths are stored relative: the source
folder to the working directory, the model's TensorBoard folder (SB3 keeps it in the zip's
``data`` entry) to its run folder (``tb``), so no file names a folder of the machine it was made
on.

    python -m hexapod_env.train.convert_run --update baselines/trained/ppo_gains_s1

``--update`` brings a current run folder's stored names up to date in place (no pickle is read):
a ``callback`` in ``hyperparams`` under a module's old name (``train.callbacks.X``, before the
tools moved under ``hexapod_env``) gets its current one, an absolute TensorBoard folder in the
model's ``data`` entry becomes relative, and ``converted_from.model_sha256`` is recomputed from
the model file the folder then holds (:func:`update_run`). Old folders load without it.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import pickle
import zipfile
from pathlib import Path

from hexapod_env.cli import check_output_folder
from hexapod_env.folder_files import (
    MAX_LARGE_BYTES,
    FolderFileError,
    atomic_write_bytes,
    atomic_write_text,
    kind_inside,
    read_bytes_inside,
    read_json_inside,
    read_text_inside,
)

__all__ = [
    "OLD_MODULE_NAMES",
    "ConversionError",
    "convert_run",
    "main",
    "relative_tensorboard_log",
    "update_run",
]

# module names stored in older files -> their names now (the tools moved under hexapod_env)
OLD_MODULE_NAMES = {"train.callbacks": "hexapod_env.train.callbacks"}


class ConversionError(ValueError):
    """A run folder that cannot be converted (the message says why)."""


def _same_hyperparameters(old: dict, entry: dict) -> list[str]:
    """Differences between an old run's ``config`` and an rl-zoo3 entry (empty: the same)."""
    from hexapod_env.baselines.models import parse_expression

    diffs = []
    kwargs = parse_expression(entry["policy_kwargs"]) if "policy_kwargs" in entry else {}
    old_kwargs = dict(old.get("policy_kwargs") or {})
    if "activation_fn" in old_kwargs:
        old_kwargs["activation_fn"] = old_kwargs["activation_fn"]
        kwargs = {**kwargs, "activation_fn": getattr(kwargs.get("activation_fn"), "__name__", None)}
    if {k: (list(v) if isinstance(v, tuple) else v) for k, v in kwargs.items()} != old_kwargs:
        diffs.append(f"policy_kwargs: {old_kwargs} vs {kwargs}")
    skip = {"policy_kwargs", "normalize", "env_kwargs", "n_timesteps", "callback"}
    for key, value in entry.items():
        if key in skip:
            continue
        if old.get(key) != value:
            diffs.append(f"{key}: {old.get(key)!r} vs {value!r}")
    normalize = (
        parse_expression(entry["normalize"])
        if isinstance(entry.get("normalize"), str)
        else entry.get("normalize")
    )
    if bool(old.get("normalize", True)) != bool(normalize):
        diffs.append(f"normalize: {old.get('normalize')!r} vs {normalize!r}")
    return diffs


# what an older hexapod_env.train.train wrote into run.json, and what each field must be
_OLD_FIELDS = {
    "env_id": str,
    "algo": str,
    "seed": int,
    "n_envs": int,
    "timesteps": int,
    "env_kwargs": dict,
    "config": dict,
}


def _check_old_record(old: dict, where: Path) -> None:
    """An older run record with every field the conversion reads (the message names those that
    are missing or of the wrong kind)."""
    bad = [
        f"{key} ({kind.__name__})"
        for key, kind in _OLD_FIELDS.items()
        if not isinstance(old.get(key), kind) or isinstance(old.get(key), bool)
    ]
    if not bad and not isinstance(old["env_kwargs"].get("control_mode"), str):
        bad.append("env_kwargs.control_mode (str)")
    if bad:
        raise ConversionError(
            f"{where} is not a complete run record of an older hexapod_env.train.train: missing "
            f"or wrong {', '.join(bad)}; nothing converted"
        )


def convert_run(model_dir: Path, out: Path, trust_pickle: bool) -> Path:
    """Convert ``model_dir`` (holding ``model.zip`` and ``vecnormalize.pkl``; its ``run.json``
    is in it or in its parent) into ``out``; returns ``out``."""
    if not trust_pickle:
        raise ConversionError(
            "reading vecnormalize.pkl unpickles it, which runs code if the file was crafted: "
            "pass --trust-pickle only for a run you made yourself"
        )
    model_dir = Path(model_dir)
    try:
        record_dir = next(
            (p for p in (model_dir, model_dir.parent) if kind_inside(p, "run.json") is not None),
            None,
        )
        if kind_inside(model_dir, "model.zip") != "file" or record_dir is None:
            raise ConversionError(
                f"{model_dir} needs model.zip and a run.json (beside or above it)"
            )
        record_path = record_dir / "run.json"
        old = read_json_inside(record_dir, "run.json")
        model_bytes = read_bytes_inside(model_dir, "model.zip", MAX_LARGE_BYTES)
        stats = None
        if kind_inside(model_dir, "vecnormalize.pkl") is not None:
            stats = read_bytes_inside(model_dir, "vecnormalize.pkl", MAX_LARGE_BYTES)
    except (FolderFileError, ValueError) as exc:
        raise ConversionError(f"{exc}; nothing converted") from None
    if not isinstance(old, dict):
        raise ConversionError(f"{record_path} must hold a JSON mapping")
    if "hyperparams" in old:
        raise ConversionError(f"{record_path} is already a current run record: nothing to do")
    _check_old_record(old, record_path)
    from hexapod_env.baselines.models import save_normalization
    from hexapod_env.train.run_folder import TrainingError
    from hexapod_env.train.train import load_config

    mode = old["env_kwargs"]["control_mode"]
    try:
        config = load_config(old["env_id"], mode, old["algo"])
    except TrainingError as exc:
        raise ConversionError(f"{record_path}: {exc}; nothing converted") from None
    try:
        diffs = _same_hyperparameters(old["config"], config["hyperparams"])
    except (TypeError, ValueError) as exc:  # a config whose entries are not what it held
        raise ConversionError(f"{record_path}: config cannot be compared ({exc})") from None
    if diffs:
        raise ConversionError(
            f"the run was trained with other hyperparameters than {config['path']}: {diffs}"
        )
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    source_sha256 = hashlib.sha256(model_bytes).hexdigest()
    model_bytes = relative_tensorboard_log(model_bytes, record_dir)
    atomic_write_bytes(out, "model.zip", model_bytes)
    if stats is not None:
        import gymnasium as gym
        from stable_baselines3.common.vec_env import DummyVecEnv

        import hexapod_env  # noqa: F401  (registers the env)

        venv = DummyVecEnv([lambda: gym.make(old["env_id"], **old["env_kwargs"])])
        # what VecNormalize.load(path, venv) does, on the bytes read above (--trust-pickle)
        normalization = pickle.loads(stats)
        normalization.set_venv(venv)
        save_normalization(normalization, out / "vecnormalize.json")
        venv.close()
    record = {
        "format": "hexapod_env/run/1",
        "env_id": old["env_id"],
        "algo": old["algo"],
        "seed": old["seed"],
        "n_envs": old["n_envs"],
        "timesteps": old["timesteps"],
        "env_kwargs": old["env_kwargs"],
        "hyperparams": config["hyperparams"],
        "config_file": Path(config["path"]).name,
        "converted_from": {
            "folder": Path(os.path.relpath(model_dir)).as_posix(),
            "run": old,
            "model_sha256": hashlib.sha256(model_bytes).hexdigest(),
        },
    }
    if record["converted_from"]["model_sha256"] != source_sha256:
        record["converted_from"]["source_model_sha256"] = source_sha256
    atomic_write_text(out, "run.json", json.dumps(record, indent=2))
    return out


def relative_tensorboard_log(model_bytes: bytes, run_folder: Path) -> bytes:
    """An SB3 model file whose ``data`` entry's ``tensorboard_log``, when absolute, is made
    relative to ``run_folder`` (the bytes unchanged when it is relative or unset); every other
    entry is copied as it was."""
    with zipfile.ZipFile(io.BytesIO(model_bytes)) as source:
        data = json.loads(source.read("data"))
        log = data.get("tensorboard_log")
        if not isinstance(log, str) or not os.path.isabs(log):
            return model_bytes
        data["tensorboard_log"] = Path(os.path.relpath(log, os.path.abspath(run_folder))).as_posix()
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w") as target:
            for info in source.infolist():
                body = json.dumps(data, indent=4) if info.filename == "data" else source.read(info)
                target.writestr(info, body)
    return buffer.getvalue()


def update_run(folder: Path) -> list[str]:
    """Bring the stored names of the current run folder ``folder`` (``run.json`` and
    ``model.zip``) up to date in place; returns what changed (empty: nothing to do). See the
    module docstring."""
    folder = Path(folder)
    try:
        text = read_text_inside(folder, "run.json")
        record = json.loads(text)
        model_bytes = read_bytes_inside(folder, "model.zip", MAX_LARGE_BYTES)
    except (FolderFileError, ValueError) as exc:
        raise ConversionError(f"{exc}; nothing updated") from None
    lines = text.splitlines()  # written back with the indent it has (1: train's, 2: this one's)
    indent = (len(lines[1]) - len(lines[1].lstrip())) if len(lines) > 1 else 2
    if not isinstance(record, dict) or not isinstance(record.get("hyperparams"), dict):
        raise ConversionError(f"{folder}/run.json is not a current run record; nothing updated")
    changed = []
    callback = record["hyperparams"].get("callback")
    if isinstance(callback, str):
        module, _, name = callback.rpartition(".")
        if module in OLD_MODULE_NAMES:
            record["hyperparams"]["callback"] = f"{OLD_MODULE_NAMES[module]}.{name}"
            changed.append(
                f"hyperparams.callback: {callback} -> {record['hyperparams']['callback']}"
            )
    new_bytes = relative_tensorboard_log(model_bytes, folder)
    if new_bytes != model_bytes:
        atomic_write_bytes(folder, "model.zip", new_bytes)
        changed.append("model.zip: tensorboard_log relative to the run folder")
    converted = record.get("converted_from")
    if isinstance(converted, dict):
        sha256 = hashlib.sha256(new_bytes).hexdigest()
        if converted.get("model_sha256") != sha256:
            converted["model_sha256"] = sha256
            changed.append("converted_from.model_sha256 recomputed")
    if changed:
        atomic_write_text(folder, "run.json", json.dumps(record, indent=indent or 2))
    return changed


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "model_dir",
        type=Path,
        help="folder with model.zip + vecnormalize.pkl (with --update: a current run folder)",
    )
    parser.add_argument("--out", type=Path, help="folder to write (required unless --update)")
    parser.add_argument("--trust-pickle", action="store_true", help="you made the pickle")
    parser.add_argument(
        "--update", action="store_true", help="update a current run folder's stored names"
    )
    args = parser.parse_args(argv)
    if args.update:
        try:
            changed = update_run(args.model_dir)
        except ConversionError as exc:
            parser.exit(2, f"error: {exc}\n")
        print("\n".join(changed) if changed else f"{args.model_dir}: up to date")
        return args.model_dir
    if args.out is None:
        parser.error("--out is required (unless --update)")
    check_output_folder(parser, "--out", args.out)
    try:
        return convert_run(args.model_dir, args.out, args.trust_pickle)
    except ConversionError as exc:
        parser.exit(2, f"error: {exc}\n")


if __name__ == "__main__":
    main()
