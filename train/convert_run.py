"""Convert a model of an older ``hexapod_env.train.train`` run (pickled statistics) into the pickle-free form.

    python -m hexapod_env.train.convert_run runs/old/best --trust-pickle --out docs/models/ppo_gains_s1

Runs made before the pickle-free formats keep their VecNormalize statistics as
``vecnormalize.pkl`` and a ``run.json`` without the rl-zoo3 hyperparameter entry, so
:func:`hexapod_env.baselines.models.load_trained_policy` refuses them. This command, run *once, where you
trust the file* (a pickle runs code when opened: ``--trust-pickle`` says you made it), writes a
folder that it loads: ``model.zip`` (copied), ``vecnormalize.json`` and a ``run.json`` whose
``hyperparams`` are the shipped file's entry for the run's algorithm and mode, after checking
that they equal the hyperparameters the run was trained with (a mismatch is an error), plus a
``converted_from`` record (source folder, its run record, the model file's SHA-256). Files are
read from the source without following a link (regular files only, bounded sizes) and written
atomically (:mod:`hexapod_env.folder_files`).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import pickle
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
)

__all__ = ["ConversionError", "convert_run", "main"]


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
            f"{where} is not a complete run record of an older hexapod_env.train.train: missing or wrong "
            f"{', '.join(bad)}; nothing converted"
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
            "folder": str(model_dir),
            "run": old,
            "model_sha256": hashlib.sha256(model_bytes).hexdigest(),
        },
    }
    atomic_write_text(out, "run.json", json.dumps(record, indent=2))
    return out


def main(argv: list[str] | None = None) -> Path:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("model_dir", type=Path, help="folder with model.zip + vecnormalize.pkl")
    parser.add_argument("--out", type=Path, required=True, help="folder to write")
    parser.add_argument("--trust-pickle", action="store_true", help="you made the pickle")
    args = parser.parse_args(argv)
    check_output_folder(parser, "--out", args.out)
    try:
        return convert_run(args.model_dir, args.out, args.trust_pickle)
    except ConversionError as exc:
        parser.exit(2, f"error: {exc}\n")


if __name__ == "__main__":
    main()
