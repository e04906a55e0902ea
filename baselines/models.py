"""Trained Stable-Baselines3 agents as policies, and the project's pickle-free model files.

What :mod:`hexapod_env.train.train` and :mod:`hexapod_env.eval.evaluate` both need lives here,
below both of them:

* :data:`ALGORITHMS` (CLI name -> SB3 class) and :data:`OFF_POLICY`;
* the hyperparameter files' values turned into SB3 keyword arguments
  (:func:`algorithm_kwargs`), with a parser for rl-zoo3's ``"dict(activation_fn=nn.Tanh, ...)"``
  strings that evaluates no code (:func:`parse_expression`);
* VecNormalize statistics as JSON (:data:`NORMALIZATION_FILE`, :func:`save_normalization`,
  :func:`load_normalization`, :func:`make_vecnormalize`): running mean / variance / count of the
  observations and of the returns, ``clip_obs``, ``clip_reward``, ``epsilon``, ``gamma`` and the
  ``norm_obs`` / ``norm_reward`` flags -- numbers only, no pickle;
* :class:`ModelPolicy` (a model and its statistics behind the predict protocol) and
  :func:`load_trained_policy`, which rebuilds the network from the ``run.json`` written beside the
  model and loads only its tensors (``torch.load(weights_only=True)``): the pickled part of the
  ``.zip`` (its ``data`` entry) is never read.

A ``run.json`` may be untrusted, so the network it describes is bounded before it is built
(:func:`check_network`): at most :data:`MAX_HIDDEN_LAYERS` hidden layers of at most
:data:`MAX_LAYER_WIDTH` units each, and at most :data:`MAX_NETWORK_PARAMETERS` parameters over
every network the algorithm builds (actor, critics, their target copies): 80 MB of float32,
nearly 300 times the kept models' largest (Hexapod-v0's [128, 128] PPO, 72 thousand); a
model built only to predict gets a rollout or replay buffer of a couple of transitions, whatever
the file asks. The weights are loaded only into the tensors the architecture declares (the
names SB3 saves, with their shapes), never set on another attribute of the model.

The kept models (package data under :data:`TRAINED_DIR`, one folder per run) are found by their
folder's name from any folder: :func:`kept_model_names`, :func:`find_kept_model`
(``--policy model:ppo_gains_s1``).

Every file is read with :mod:`hexapod_env.folder_files` from the folder of the ``run.json``
(the run folder): no link inside it is followed, only regular files are read (a FIFO is refused,
not waited on), sizes are bounded, and statistics are written atomically.
"""

from __future__ import annotations

import ast
import itertools
import math
import zipfile
from pathlib import Path

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO, SAC, TD3

from hexapod_env.folder_files import (
    MAX_JSON_BYTES,
    MAX_LARGE_BYTES,
    FolderFileError,
    atomic_write_json,
    kind_inside,
    open_inside,
    read_json_inside,
    relative_name,
)

__all__ = [
    "ALGORITHMS",
    "MODEL_FILE",
    "NORMALIZATION_FILE",
    "OFF_POLICY",
    "TRAINED_DIR",
    "ModelError",
    "ModelPolicy",
    "algorithm_kwargs",
    "build_model",
    "check_network",
    "find_kept_model",
    "kept_model_names",
    "load_normalization",
    "load_trained_policy",
    "load_weights",
    "make_vecnormalize",
    "normalization_state",
    "normalize_kwargs",
    "parse_expression",
    "run_metadata",
    "save_normalization",
]

ALGORITHMS = {"ppo": PPO, "sac": SAC, "td3": TD3}
OFF_POLICY = ("sac", "td3")  # algorithms with a replay buffer
NORMALIZATION_FILE = "vecnormalize.json"
NORMALIZATION_FORMAT = "hexapod_env/vecnormalize/1"
# the kept models: <name>/model.zip beside its run.json (package data, installed with the module)
TRAINED_DIR = Path(__file__).resolve().parent / "trained"
MODEL_FILE = "model.zip"

# bounds on a network described by a (possibly untrusted) hyperparameter entry
MAX_LAYER_WIDTH = 4096  # units in one hidden layer
MAX_HIDDEN_LAYERS = 8  # hidden layers of one network (actor, critic, value function)
MAX_CRITICS = 10  # SAC's / TD3's n_critics
MAX_NETWORK_PARAMETERS = 20_000_000  # over every network of the model (80 MB of float32)
# SB3's default hidden layers when policy_kwargs names none
_DEFAULT_NET_ARCH = {"ppo": [64, 64], "sac": [256, 256], "td3": [400, 300]}

# keys of an rl-zoo3 hyperparameter entry that are not keyword arguments of the algorithm
# (rl-zoo3's exp_manager removes the same ones before it builds the model)
NON_ALGORITHM_KEYS = frozenset(
    {
        "n_timesteps",
        "n_envs",
        "env_kwargs",
        "normalize",
        "normalize_kwargs",
        "policy",
        "policy_kwargs",
        "env_wrapper",
        "vec_env_wrapper",
        "callback",
        "frame_stack",
        "monitor_kwargs",
        "noise_type",
        "noise_std",
    }
)


class ModelError(ValueError):
    """A model, statistics or hyperparameter file that cannot be used (the message says why)."""


# --- hyperparameters ------------------------------------------------------------------------------
def _torch_nn(name: str):
    import torch

    cls = getattr(torch.nn, name, None)
    if not (isinstance(cls, type) and issubclass(cls, torch.nn.Module)):
        raise ModelError(f"nn.{name} is not a torch.nn module")
    return cls


def parse_expression(text: str):
    """The value of an rl-zoo3 hyperparameter string such as
    ``"dict(activation_fn=nn.Tanh, net_arch=[64, 64], log_std_init=-1.5)"`` or
    ``"{'norm_obs': True, 'norm_reward': True}"``, without evaluating code.

    Allowed: literals (numbers, strings, booleans, None, lists, tuples, dicts), ``dict(k=v, ...)``
    and ``nn.<Module>`` / ``torch.nn.<Module>`` (a torch.nn class). Anything else is a
    :class:`ModelError` (rl-zoo3 itself ``eval`` s these strings; this project never does)."""
    try:
        tree = ast.parse(text.strip(), mode="eval")
    except SyntaxError as exc:
        raise ModelError(f"cannot parse {text!r}: {exc.msg}") from None

    def value(node):
        if isinstance(node, ast.Constant):
            return node.value
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            v = value(node.operand)
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                return -v if isinstance(node.op, ast.USub) else v
        if isinstance(node, ast.List):
            return [value(e) for e in node.elts]
        if isinstance(node, ast.Tuple):
            return tuple(value(e) for e in node.elts)
        if isinstance(node, ast.Dict) and None not in node.keys:
            return {value(k): value(v) for k, v in zip(node.keys, node.values, strict=True)}
        if (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id == "dict"
            and not node.args
            and all(k.arg is not None for k in node.keywords)
        ):
            return {k.arg: value(k.value) for k in node.keywords}
        if isinstance(node, ast.Attribute):
            owner = node.value
            if isinstance(owner, ast.Name) and owner.id == "nn":
                return _torch_nn(node.attr)
            if (
                isinstance(owner, ast.Attribute)
                and owner.attr == "nn"
                and isinstance(owner.value, ast.Name)
                and owner.value.id in ("th", "torch")
            ):
                return _torch_nn(node.attr)
        raise ModelError(
            f"{text!r}: {ast.unparse(node)!r} is not allowed (literals, dict(...), nn.<Module>)"
        )

    return value(tree.body)


def _schedule(key: str, raw):
    """rl-zoo3's schedules: a number is constant, ``lin_<x>`` decays linearly from x to 0."""
    if isinstance(raw, str):
        kind, _, start = raw.partition("_")
        try:
            initial = float(start)
        except ValueError:
            initial = None
        if kind != "lin" or initial is None:
            raise ModelError(f"{key}: {raw!r} is neither a number nor 'lin_<number>'")
        return lambda progress_remaining: progress_remaining * initial
    if isinstance(raw, bool) or not isinstance(raw, (int, float)):
        raise ModelError(f"{key} must be a number or 'lin_<number>', got {raw!r}")
    return float(raw)


def _as_mapping(key: str, raw) -> dict:
    if raw is None:
        return {}
    if isinstance(raw, str):
        raw = parse_expression(raw)
    if not isinstance(raw, dict):
        raise ModelError(f"{key} must be a mapping (or a 'dict(...)' string), got {raw!r}")
    return dict(raw)


def normalize_kwargs(hyperparams: dict) -> dict | None:
    """VecNormalize keyword arguments of a hyperparameter entry (None: no normalisation).

    rl-zoo3's spellings: ``normalize: true``, or a dict / ``"{'norm_obs': ..., ...}"`` string;
    the discount of the algorithm (``gamma``) is used for the returns, as rl-zoo3 does."""
    raw = hyperparams.get("normalize", False)
    if raw is False or raw is None:
        return None
    kwargs = {} if raw is True else _as_mapping("normalize", raw)
    allowed = {"norm_obs", "norm_reward", "clip_obs", "clip_reward", "epsilon", "gamma"}
    unknown = set(kwargs) - allowed
    if unknown:
        raise ModelError(f"normalize: unknown keys {sorted(unknown)}; allowed {sorted(allowed)}")
    kwargs.setdefault("norm_obs", True)
    kwargs.setdefault("norm_reward", True)
    kwargs["gamma"] = float(hyperparams.get("gamma", kwargs.get("gamma", 0.99)))
    return kwargs


def algorithm_kwargs(hyperparams: dict, algo: str, n_actions: int) -> tuple[str, dict]:
    """(policy name, SB3 keyword arguments) of one rl-zoo3 hyperparameter entry.

    Args:
        hyperparams: the entry under the env id of an rl-zoo3 file (``n_timesteps``,
            ``policy``, ``policy_kwargs``, algorithm arguments, rl-zoo3's own keys).
        algo: key of :data:`ALGORITHMS`.
        n_actions: action dimension (for ``noise_type`` / ``noise_std``).
    """
    if algo not in ALGORITHMS:
        raise ModelError(f"unknown algorithm {algo!r}; choose one of {sorted(ALGORITHMS)}")
    kwargs = {k: v for k, v in hyperparams.items() if k not in NON_ALGORITHM_KEYS}
    for key in ("learning_rate", "clip_range", "clip_range_vf"):
        if key in kwargs and not (key == "clip_range_vf" and kwargs[key] is None):
            kwargs[key] = _schedule(key, kwargs[key])
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    kwargs["policy_kwargs"] = _as_mapping("policy_kwargs", hyperparams.get("policy_kwargs"))
    noise = hyperparams.get("noise_type")
    if noise is not None:
        from stable_baselines3.common.noise import NormalActionNoise

        if noise != "normal":
            raise ModelError(f"noise_type {noise!r}: only 'normal' is supported")
        std = float(hyperparams.get("noise_std", 0.1))
        kwargs["action_noise"] = NormalActionNoise(np.zeros(n_actions), std * np.ones(n_actions))
    policy = hyperparams.get("policy", "MlpPolicy")
    if not isinstance(policy, str) or policy not in ALGORITHMS[algo].policy_aliases:
        raise ModelError(
            f"policy {policy!r}: choose one of {sorted(ALGORITHMS[algo].policy_aliases)}"
        )
    return policy, kwargs


def _layers(key: str, widths) -> list[int]:
    if not isinstance(widths, (list, tuple)) or len(widths) > MAX_HIDDEN_LAYERS:
        raise ModelError(
            f"policy_kwargs net_arch {key}: a list of at most {MAX_HIDDEN_LAYERS} layer widths "
            f"expected, got {widths!r}"
        )
    for width in widths:
        if (
            isinstance(width, bool)
            or not isinstance(width, int)
            or not 1 <= width <= MAX_LAYER_WIDTH
        ):
            raise ModelError(
                f"policy_kwargs net_arch {key}: every layer width must be an integer in "
                f"1..{MAX_LAYER_WIDTH}, got {width!r}"
            )
    return list(widths)


def _mlp_parameters(n_in: int, widths: list[int], n_out: int) -> int:
    sizes = [n_in, *widths, n_out]
    return sum((a + 1) * b for a, b in itertools.pairwise(sizes))


def check_network(algo: str, policy_kwargs: dict, n_obs: int, n_actions: int) -> int:
    """The parameters of the networks ``policy_kwargs`` describe (an upper bound: target copies
    counted for every network of an off-policy algorithm); a :class:`ModelError` if a layer is
    wider than :data:`MAX_LAYER_WIDTH`, a network deeper than :data:`MAX_HIDDEN_LAYERS`, or the
    whole larger than :data:`MAX_NETWORK_PARAMETERS` -- found before anything is allocated.

    Args:
        algo: key of :data:`ALGORITHMS`.
        policy_kwargs: the policy's keyword arguments (``net_arch``, ``n_critics``, ...).
        n_obs: observation size (flat).
        n_actions: action size (flat).
    """
    arch = policy_kwargs.get("net_arch", _DEFAULT_NET_ARCH[algo])
    second = "vf" if algo not in OFF_POLICY else "qf"
    if isinstance(arch, dict):
        unknown = set(arch) - {"pi", second}
        if unknown:
            raise ModelError(
                f"policy_kwargs net_arch: {algo} takes 'pi' and {second!r}, got {sorted(unknown)}"
            )
        pi = _layers("pi", arch.get("pi", []))
        other = _layers(second, arch.get(second, []))
    else:
        pi = other = _layers("", arch)
    if algo in OFF_POLICY:
        critics = policy_kwargs.get("n_critics", 2)
        if (
            isinstance(critics, bool)
            or not isinstance(critics, int)
            or not 1 <= critics <= MAX_CRITICS
        ):
            raise ModelError(
                f"policy_kwargs n_critics must be in 1..{MAX_CRITICS}, got {critics!r}"
            )
        actor = _mlp_parameters(n_obs, pi, 2 * n_actions)
        total = 2 * (actor + critics * _mlp_parameters(n_obs + n_actions, other, 1))
    else:
        total = _mlp_parameters(n_obs, pi, n_actions) + n_actions + _mlp_parameters(n_obs, other, 1)
    if total > MAX_NETWORK_PARAMETERS:
        raise ModelError(
            f"policy_kwargs net_arch {arch!r} makes about {total:,} parameters for {algo}; at most "
            f"{MAX_NETWORK_PARAMETERS:,} are built (layers of at most {MAX_LAYER_WIDTH} units)"
        )
    return total


class _SpacesEnv(gym.Env):
    """An env that only declares spaces: enough to build a network for inference."""

    def __init__(self, observation_space, action_space):
        self.observation_space = observation_space
        self.action_space = action_space

    def reset(self, *, seed=None, options=None):  # pragma: no cover - never stepped
        super().reset(seed=seed)
        return self.observation_space.sample(), {}

    def step(self, action):  # pragma: no cover - never stepped
        raise RuntimeError("a spaces-only env cannot step")


def build_model(
    algo: str,
    env,
    hyperparams: dict,
    *,
    seed: int | None = None,
    tensorboard_log: str | None = None,
    inference: bool = False,
):
    """A fresh SB3 model of ``algo`` for ``env`` with the hyperparameters of one entry.

    Args:
        algo: key of :data:`ALGORITHMS`.
        env: the (vectorised) env to train in; with ``inference=True`` any object with
            ``observation_space`` and ``action_space``.
        hyperparams: an rl-zoo3 hyperparameter entry (see :func:`algorithm_kwargs`).
        seed: SB3's seed.
        tensorboard_log: SB3's TensorBoard folder.
        inference: build only what prediction needs (a replay buffer of one transition).
    """
    n_actions = int(np.prod(env.action_space.shape))
    policy, kwargs = algorithm_kwargs(hyperparams, algo, n_actions)
    n_obs = int(np.prod(env.observation_space.shape))
    check_network(algo, kwargs["policy_kwargs"], n_obs, n_actions)  # before it is allocated
    if inference:
        env = _SpacesEnv(env.observation_space, env.action_space)
        if algo in OFF_POLICY:
            kwargs["buffer_size"] = 1
        else:  # the rollout buffer is never filled: two transitions, whatever the file says
            kwargs["n_steps"] = kwargs["batch_size"] = 2
    try:
        return ALGORITHMS[algo](
            policy,
            env,
            seed=seed,
            verbose=0,
            tensorboard_log=tensorboard_log,
            device="cpu",
            **kwargs,
        )
    except TypeError as exc:  # an unknown keyword in the hyperparameter file
        raise ModelError(f"{algo} does not take these hyperparameters: {exc}") from None


def _in_folder(path: str | Path, folder: str | Path | None) -> tuple[Path, str]:
    """(folder, name inside it) of ``path``: by default its own folder."""
    path = Path(path)
    if folder is None:
        return path.parent, path.name
    return Path(folder), relative_name(folder, path)


def load_weights(model, path: str | Path, folder: str | Path | None = None) -> None:
    """Load the tensors of an SB3 ``.zip`` (network, optimiser, e.g. SAC's entropy coefficient)
    into ``model`` without reading the pickled ``data`` entry of the file (tensors are read with
    ``torch.load(weights_only=True)``). The model must have the saved architecture.

    Args:
        model: the model to load into.
        path: the ``.zip``.
        folder: the run folder ``path`` lies in (no link between the two is followed; default:
            the file's own folder).
    """
    import torch
    from stable_baselines3.common.save_util import load_from_zip_file, recursive_getattr

    try:
        fh = open_inside(*_in_folder(path, folder), "rb", MAX_LARGE_BYTES)
    except FolderFileError as exc:
        raise ModelError(f"{exc}; the model is not loaded") from None
    try:
        with fh:
            _, params, variables = load_from_zip_file(fh, load_data=False, device="cpu")
        # only what the architecture declares: the state dicts and tensors SB3 saves for it
        state_dicts, tensors = model._get_torch_save_params()
        if set(params or {}) != set(state_dicts):
            raise ValueError(
                f"the file holds the state dicts {sorted(params or {})}, the model declares "
                f"{sorted(state_dicts)}"
            )
        variables = {k: v for k, v in (variables or {}).items() if v is not None}
        if not set(variables) <= set(tensors):
            raise ValueError(
                f"the file holds the tensors {sorted(variables)}, the model declares "
                f"{sorted(tensors)} (nothing else of the model is set)"
            )
        for name, tensor in variables.items():
            target = recursive_getattr(model, name)
            if not isinstance(tensor, torch.Tensor) or tensor.shape != target.shape:
                raise ValueError(f"{name} must be a tensor of shape {tuple(target.shape)}")
        model.set_parameters(params, exact_match=True, device="cpu")
        with torch.no_grad():
            for name, tensor in variables.items():
                recursive_getattr(model, name).copy_(tensor)
    except (ValueError, RuntimeError, KeyError, OSError, zipfile.BadZipFile, EOFError) as exc:
        raise ModelError(
            f"{path} cannot be loaded ({exc}); it is corrupt, from an incompatible version, or "
            "its run.json does not describe its network"
        ) from exc


# --- normalisation statistics ---------------------------------------------------------------------
def normalization_state(venv) -> dict:
    """The statistics of a VecNormalize as plain JSON data."""
    state = {
        "format": NORMALIZATION_FORMAT,
        "norm_obs": bool(venv.norm_obs),
        "norm_reward": bool(venv.norm_reward),
        "clip_obs": float(venv.clip_obs),
        "clip_reward": float(venv.clip_reward),
        "epsilon": float(venv.epsilon),
        "gamma": float(venv.gamma),
        "ret_rms": _rms_state(venv.ret_rms),
    }
    if venv.norm_obs:
        state["obs_rms"] = _rms_state(venv.obs_rms)
    return state


def _rms_state(rms) -> dict:
    mean, var = np.asarray(rms.mean, float), np.asarray(rms.var, float)
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and math.isfinite(rms.count)):
        raise ModelError("normalisation statistics are not finite; the run diverged")
    return {"mean": mean.tolist(), "var": var.tolist(), "count": float(rms.count)}


def save_normalization(venv, path: str | Path, folder: str | Path | None = None) -> None:
    """Write the statistics of VecNormalize ``venv`` as JSON to ``path`` (atomically; with
    ``folder``, no link between it and ``path`` is followed)."""
    state = normalization_state(venv)
    atomic_write_json(*_in_folder(path, folder), state, allow_nan=False)


def load_normalization(
    path: str | Path, obs_shape: tuple[int, ...] | None = None, folder: str | Path | None = None
) -> dict:
    """Read and check statistics written by :func:`save_normalization` (JSON only).

    Args:
        path: the JSON file.
        obs_shape: if given, the observation shape the statistics must have.
        folder: the run folder ``path`` lies in (no link between the two is followed; default:
            the file's own folder).
    """
    path = Path(path)
    try:
        state = read_json_inside(*_in_folder(path, folder), MAX_JSON_BYTES)
    except FolderFileError as exc:
        raise ModelError(f"{exc}; normalisation statistics not read") from None
    except ValueError as exc:
        raise ModelError(f"{path}: not readable JSON normalisation statistics ({exc})") from None
    if not isinstance(state, dict) or state.get("format") != NORMALIZATION_FORMAT:
        raise ModelError(f"{path}: not a {NORMALIZATION_FORMAT} file")

    def number(key, positive=False):
        v = state.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ModelError(f"{path}: {key} must be a finite number, got {v!r}")
        if positive and v <= 0:
            raise ModelError(f"{path}: {key} must be > 0, got {v!r}")
        return float(v)

    def rms(key, shape):
        entry = state.get(key)
        if not isinstance(entry, dict):
            raise ModelError(f"{path}: {key} must be a mapping with mean, var, count")
        try:
            mean = np.asarray(entry["mean"], dtype=float)
            var = np.asarray(entry["var"], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise ModelError(f"{path}: {key} needs numeric mean and var ({exc})") from None
        if shape is not None and (mean.shape != tuple(shape) or var.shape != tuple(shape)):
            raise ModelError(f"{path}: {key} has shape {mean.shape}, expected {tuple(shape)}")
        if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
            raise ModelError(f"{path}: {key} must be finite with var >= 0")
        count = entry.get("count")
        if isinstance(count, bool) or not isinstance(count, (int, float)) or not count > 0:
            raise ModelError(f"{path}: {key}.count must be a number > 0, got {count!r}")
        return {"mean": mean, "var": var, "count": float(count)}

    for flag in ("norm_obs", "norm_reward"):
        if not isinstance(state.get(flag), bool):
            raise ModelError(f"{path}: {flag} must be true or false")
    out = {
        "norm_obs": state["norm_obs"],
        "norm_reward": state["norm_reward"],
        "clip_obs": number("clip_obs", positive=True),
        "clip_reward": number("clip_reward", positive=True),
        "epsilon": number("epsilon", positive=True),
        "gamma": number("gamma"),
        "ret_rms": rms("ret_rms", ()),
    }
    if out["norm_obs"]:
        out["obs_rms"] = rms("obs_rms", obs_shape)
    return out


def make_vecnormalize(venv, state: dict | None = None, **kwargs):
    """VecNormalize around ``venv``: fresh with ``kwargs``, or with the statistics ``state``
    of :func:`load_normalization` (then ``kwargs`` must be empty)."""
    from stable_baselines3.common.running_mean_std import RunningMeanStd
    from stable_baselines3.common.vec_env import VecNormalize

    if state is None:
        return VecNormalize(venv, **kwargs)
    if kwargs:
        raise ValueError("give statistics or keyword arguments, not both")
    vn = VecNormalize(
        venv,
        norm_obs=state["norm_obs"],
        norm_reward=state["norm_reward"],
        clip_obs=state["clip_obs"],
        clip_reward=state["clip_reward"],
        gamma=state["gamma"],
        epsilon=state["epsilon"],
    )
    for key in ("obs_rms", "ret_rms"):
        if key in state:
            rms = RunningMeanStd(shape=np.shape(state[key]["mean"]))
            rms.mean = np.array(state[key]["mean"], dtype=np.float64)
            rms.var = np.array(state[key]["var"], dtype=np.float64)
            rms.count = state[key]["count"]
            if key == "obs_rms" and rms.mean.shape != vn.observation_space.shape:
                raise ModelError(
                    f"normalisation statistics for observations of shape {rms.mean.shape}, the "
                    f"env has {vn.observation_space.shape}"
                )
            setattr(vn, key, rms)
    return vn


# --- kept models -------------------------------------------------------------------------------
def kept_model_names() -> list[str]:
    """The kept models by name: the folders of :data:`TRAINED_DIR` holding a ``model.zip``
    and its ``run.json`` (``ppo_gains_s1``, ``hexapod_gains_s0``, ...)."""
    return sorted(
        p.name
        for p in TRAINED_DIR.iterdir()
        if (p / MODEL_FILE).is_file() and (p / "run.json").is_file()
    )


def find_kept_model(name: str) -> Path:
    """The ``model.zip`` of the kept model ``name`` (a folder name of :data:`TRAINED_DIR`),
    from any folder; a :class:`ModelError` naming the kept ones when there is none."""
    names = kept_model_names()
    if name not in names:
        raise ModelError(f"no kept model {name!r}; the kept ones: {', '.join(names)}")
    return TRAINED_DIR / name / MODEL_FILE


# --- trained policies -----------------------------------------------------------------------------
class ModelPolicy:
    """An SB3 model (with its VecNormalize statistics) behind the predict protocol.

    Args:
        model: the SB3 model.
        obs_rms: running statistics of the observations (an object with ``mean`` and ``var``),
            or None for raw observations.
        clip_obs: clip of the normalised observations.
        epsilon: added to the variance, as VecNormalize does.
    """

    def __init__(self, model, obs_rms=None, clip_obs=10.0, epsilon=1e-8):
        self.model = model
        self.obs_rms = obs_rms
        self.clip_obs = clip_obs
        self.epsilon = epsilon

    @classmethod
    def from_normalization(cls, model, state: dict | None) -> ModelPolicy:
        """The policy of ``model`` with the statistics of :func:`load_normalization`."""
        if state is None or not state["norm_obs"]:
            return cls(model)
        from types import SimpleNamespace

        rms = SimpleNamespace(mean=state["obs_rms"]["mean"], var=state["obs_rms"]["var"])
        return cls(model, rms, state["clip_obs"], state["epsilon"])

    def predict(self, observation, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(observation, dtype=np.float32)
        if self.obs_rms is not None:
            obs = np.clip(
                (obs - self.obs_rms.mean) / np.sqrt(self.obs_rms.var + self.epsilon),
                -self.clip_obs,
                self.clip_obs,
            ).astype(np.float32)
        return self.model.predict(obs, state, episode_start, deterministic=deterministic)


def _run_record(model_path: str | Path) -> tuple[Path, dict]:
    """(the run folder, its ``run.json``) of a model: the folder of the ``run.json`` beside it
    or one above, read without following links; (the model's folder, {}) when there is none."""
    model_path = Path(model_path)
    for folder in (model_path.parent, model_path.parent.parent):
        meta = folder / "run.json"
        try:
            if kind_inside(folder, "run.json") is None:
                continue
            data = read_json_inside(folder, "run.json", MAX_JSON_BYTES)
        except FolderFileError as exc:
            raise ModelError(f"{exc}; the run record is not read") from None
        except ValueError as exc:
            raise ModelError(f"{meta} is not valid JSON ({exc})") from None
        if not isinstance(data, dict):
            raise ModelError(f"{meta} must hold a JSON mapping, got {type(data).__name__}")
        return folder, data
    return model_path.parent, {}


def run_metadata(model_path: str | Path) -> dict:
    """The ``run.json`` of :mod:`hexapod_env.train.train` beside a model (its folder or the one
    above), or {} when there is none; a ``run.json`` that is not a JSON mapping, or not a
    regular file in it, is a :class:`ModelError`."""
    return _run_record(model_path)[1]


def _check_run_record(meta: dict, where: Path) -> tuple[str, dict]:
    algo = meta.get("algo")
    if algo not in ALGORITHMS:
        raise ModelError(
            f"cannot tell the algorithm of {where}: its run.json has algo={algo!r} (one of "
            f"{sorted(ALGORITHMS)} expected); models are loaded only beside the run.json of "
            "hexapod_env.train.train"
        )
    hyper = meta.get("hyperparams")
    if not isinstance(hyper, dict):
        raise ModelError(
            f"the run.json of {where} has no 'hyperparams' mapping (a run of an older "
            "hexapod_env.train.train, whose files were pickles: retrain it)"
        )
    env_kwargs = meta.get("env_kwargs", {})
    if not isinstance(env_kwargs, dict):
        raise ModelError(f"the run.json of {where}: env_kwargs must be a mapping")
    return algo, hyper


def load_trained_policy(path: str | Path, env) -> ModelPolicy:
    """The policy of a model saved by :mod:`hexapod_env.train.train`, acting in ``env``, loaded
    without unpickling: the network is rebuilt from the hyperparameters in the ``run.json``
    beside it, its tensors read from the ``.zip`` with ``torch.load(weights_only=True)``, and the
    observation statistics from ``vecnormalize.json`` in the model's folder.

    A ``vecnormalize.pkl`` (older runs, rl-zoo3) is refused rather than unpickled."""
    path = Path(path)
    run_folder, meta = _run_record(path)
    algo, hyper = _check_run_record(meta, path)
    model = build_model(algo, env, hyper, inference=True)
    load_weights(model, path, run_folder)  # no link between the run folder and the model
    stats = path.parent / NORMALIZATION_FILE
    legacy = path.parent / "vecnormalize.pkl"
    try:
        has_stats = kind_inside(run_folder, relative_name(run_folder, stats)) is not None
        has_legacy = kind_inside(run_folder, relative_name(run_folder, legacy)) is not None
    except FolderFileError as exc:
        raise ModelError(str(exc)) from None
    if has_stats:
        state = load_normalization(stats, env.observation_space.shape, run_folder)
    elif has_legacy:
        raise ModelError(
            f"{legacy} is a pickle (it can run code when opened) and is not read; convert it "
            "where you trust it (VecNormalize.load, then "
            f"hexapod_env.baselines.models.save_normalization) to {stats.name}"
        )
    elif normalize_kwargs(hyper) is not None and normalize_kwargs(hyper)["norm_obs"]:
        raise ModelError(f"{path} was trained with normalised observations, {stats} is missing")
    else:
        state = None
    return ModelPolicy.from_normalization(model, state)
