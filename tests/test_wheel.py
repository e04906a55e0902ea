"""The built wheel, installed WITHOUT extras into a fresh venv, runs from a folder outside the
checkout that holds a user's own ``train.py``, ``eval.py`` and ``baselines.py``: every env
(reset, steps, a render), the main job as a console script and as ``python -m``, a tuned file
and a kept model by name, ``python -m hexapod_env.train.train --help`` and the config path.

The wheel is built from a copy of the checkout (what a clone holds) with the dev venv's
setuptools, so the checkout gets no build files. The venv is created without pip and filled by
the dev venv's pip (``pip --python``), in one resolution, without byte-compiling; torch is
pinned to the local CPU build (an unpinned torch resolves to a multi-GB CUDA build). Everything
it writes stays under the test's tmp folder: HOME, the numba and matplotlib caches, MuJoCo's
log; only pip's own cache (where the ``pip`` config puts it) is shared, as for any install.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest

import hexapod_env

ROOT = Path(__file__).resolve().parents[1]
TORCH = "torch==2.13.0"  # the local CPU build (.ci/run installs the same first)

# run by the venv's python from the user's folder: nothing from the checkout, no user module
_USER_SESSION = r"""
import importlib.util, json, sys
import gymnasium as gym
import numpy as np
import hexapod_env
assert "hexapod_env/" in hexapod_env.__file__ and "site-packages" in hexapod_env.__file__
shapes = {}
for env_id in hexapod_env.ENV_IDS:
    render = env_id in ("HexapodLeg-v2", "Hexapod-v1")
    env = gym.make(env_id, render_mode="rgb_array" if render else None)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample() * 0)
    assert np.all(np.isfinite(obs)) and not terminated
    if render:
        frame = env.render()
        assert frame.ndim == 3 and frame.std() > 0, env_id
        shapes[env_id] = list(frame.shape)
    env.close()
for name in ("eval", "train", "baselines"):  # the user's own modules, not the project's
    assert importlib.util.find_spec(name).origin.endswith(f"/user_folder/{name}.py"), name
# what `python -m <module> ...` runs (in this process: one start-up less), by namespaced names
import runpy
def python_m(module, *argv):
    sys.argv = [module, *argv]
    try:
        runpy.run_module(module, run_name="__main__", alter_sys=True)
    except SystemExit as exc:
        assert exc.code in (0, None), (module, exc.code)
# the main job with a kept Hexapod model by its bare name (the env from its run.json)
python_m("hexapod_env.eval.evaluate", "--policy", "hexapod_gains_s0", "--max-steps", "2",
         "--no-plots", "--no-progress", "--out", "out_hexapod")
python_m("hexapod_env.train.train", "--help")
import sysconfig  # every project module ran from the venv's copy, none from the checkout
site = sysconfig.get_path("purelib")
ours = [m for n, m in list(sys.modules.items()) if n.split(".")[0] == "hexapod_env"]
assert len(ours) > 50 and all(m.__file__.startswith(site) for m in ours if m.__file__)
print(json.dumps({"frames": shapes}))
"""


# (command, seconds) of the last run, printed at the end (pytest -s shows them)
TIMINGS: list[tuple[str, float]] = []


def _run(argv, env, cwd, timeout=900):
    start = time.perf_counter()
    result = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    words = [Path(str(a)).name if "\n" not in str(a) else "<script>" for a in argv[:4]]
    TIMINGS.append((" ".join(words), time.perf_counter() - start))
    assert result.returncode == 0, (argv, result.stdout[-2000:], result.stderr[-4000:])
    return result


@pytest.mark.slow
def test_the_wheel_without_extras_runs_outside_the_checkout(tmp_path):
    from test_packaging import _checkout_files, _package_data_files

    # the wheel, built from a copy of the clone's files
    src = tmp_path / "src"
    files = _checkout_files()
    for relative in files:
        (src / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / relative, src / relative)
    dist = tmp_path / "dist"
    pip = [sys.executable, "-m", "pip"]
    quiet = {**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1"}
    _run(
        [*pip, "wheel", "-q", "--no-deps", "--no-build-isolation", "--no-index", "-w", dist, src],
        quiet,
        tmp_path,
    )
    (wheel,) = dist.glob("hexapod_env-*.whl")
    assert wheel.name.startswith(f"hexapod_env-{hexapod_env.__version__}-py3-none-any")
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        dist_info = f"hexapod_env-{hexapod_env.__version__}.dist-info"
        entry_points = z.read(f"{dist_info}/entry_points.txt").decode()
        metadata = z.read(f"{dist_info}/METADATA").decode()
    assert {n.split("/")[0] for n in names} == {"hexapod_env", dist_info}
    for shipped in (
        "hexapod_env/baselines/tuned/dynamic-readme.yaml",
        "hexapod_env/baselines/trained/ppo_gains_s1/model.zip",
        "hexapod_env/train/configs/HexapodLeg-v1_gains_ppo.yaml",
        "hexapod_env/assets/leg/leg.xml",
    ):
        assert shipped in names, shipped
    # every data file the packages read, at its package's place, and the licence
    for package, relatives in _package_data_files(files).items():
        for relative in relatives:
            assert f"{package.replace('.', '/')}/{relative}" in names, (package, relative)
    assert f"{dist_info}/licenses/LICENSE" in names
    assert "hexapod-evaluate = hexapod_env.cli:evaluate" in entry_points
    assert "Requires-Python: >=3.11" in metadata and "License-Expression: MIT" in metadata

    # a fresh venv with the wheel and its dependencies only (no extra)
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], quiet, tmp_path)
    python, bin_dir = venv / "bin" / "python", venv / "bin"
    cache = subprocess.run([*pip, "cache", "dir"], capture_output=True, text=True).stdout.strip()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    home = tmp_path / "home"
    home.mkdir()
    env.update(
        HOME=str(home),
        PIP_DISABLE_PIP_VERSION_CHECK="1",
        MUJOCO_GL="egl",
        MPLCONFIGDIR=str(tmp_path / "mpl"),
        NUMBA_CACHE_DIR=str(tmp_path / "numba"),
        PATH=f"{bin_dir}{os.pathsep}{env.get('PATH', '')}",
    )
    if cache:
        env["PIP_CACHE_DIR"] = cache  # pip's own cache, shared as for any install
    _run(
        [*pip, "--python", python, "install", "-q", "--no-compile", TORCH, wheel],
        env,
        tmp_path,
    )
    # no extra came along: each extra's modules are missing there
    from hexapod_env.cli import EXTRAS

    check = "import importlib.util as u, sys; sys.exit(any(u.find_spec(m) for m in sys.argv[1:]))"
    _run([python, "-c", check, *EXTRAS["sweep"], *EXTRAS["clients"]], env, tmp_path)

    # the user's folder, with modules named like the project's tool folders
    work = tmp_path / "user_folder"
    work.mkdir()
    for name in ("train", "eval", "baselines"):
        (work / f"{name}.py").write_text(f"raise SystemExit('the user {name}.py was imported')\n")
    session = _run([python, "-c", _USER_SESSION], env, work).stdout
    assert "--control-mode" in session  # train.train's help, beside the user's train.py
    session = json.loads(session.strip().splitlines()[-1])
    assert set(session["frames"]) == {"HexapodLeg-v2", "Hexapod-v1"}

    # the main job, by console script, with a tuned file and a kept model by name
    evaluate = [
        *(
            "--policy",
            "paper",
            "--policy",
            "tuned:dynamic-readme",
            "--policy",
            "model:ppo_gains_s1",
        ),
        *("--env", "HexapodLeg-v1", "--max-steps", "3", "--no-progress", "--out", "out"),
    ]
    _run([bin_dir / "hexapod-evaluate", *evaluate], env, work)
    metrics = json.loads((work / "out" / "metrics.json").read_text())
    assert list(metrics["policies"]) == ["paper", "dynamic-readme", "trained-ppo_gains_s1"]
    assert any((work / "out").glob("*.png"))  # the figures (matplotlib, a base dependency)
    # (the session ran python -m hexapod_env.eval.evaluate on a kept Hexapod model by name)
    hexapod = json.loads((work / "out_hexapod" / "metrics.json").read_text())
    assert hexapod["env"] == "Hexapod-v0" and list(hexapod["policies"]) == [
        "trained-hexapod_gains_s0"
    ]
    config = _run([bin_dir / "hexapod-config-path", "HexapodLeg-v1_gains_ppo"], env, work)
    assert Path(config.stdout.strip()).is_relative_to(venv)
    assert "HexapodLeg-v1:" in Path(config.stdout.strip()).read_text()
    # a command that needs an extra names it, before any work
    law = subprocess.run(
        [bin_dir / "hexapod-law-study", "--out", "law"],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert law.returncode == 2 and 'pip install "hexapod_env[sweep]"' in law.stderr
    assert not (work / "law").exists()
    print("\n".join(f"{seconds:7.1f} s  {command}" for command, seconds in TIMINGS))

    # a clone beside a plain (non-editable) install: from the clone's root, hexapod_env is the
    # clone's folder, and its tool packages resolve to the clone's eval/, train/, baselines/
    # (hexapod_env.checkout_names.find_tool_packages_in_checkout), by either name
    probe = (
        "import hexapod_env, hexapod_env.eval.metrics as m, eval.metrics as short\n"
        "assert short is m and m.__file__.startswith(sys.argv[1]), m.__file__\n"
        "assert hexapod_env.__file__.startswith(sys.argv[1])\n"
    )
    _run([python, "-c", "import sys\n" + probe, str(src)], env, src)
    for module in ("hexapod_env.eval.evaluate", "eval.evaluate"):
        help_text = _run([python, "-m", module, "--help"], env, src).stdout
        assert "--policy" in help_text, module
