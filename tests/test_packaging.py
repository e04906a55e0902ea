"""The project installs non-editable and runs from the installed copy, package data included.

A copy of the checkout (its tracked and untracked-but-not-ignored files, what a user's clone
holds) is installed with ``pip install --no-deps --no-build-isolation`` into a fresh venv that
reuses the installed dependencies, so nothing is downloaded and the checkout gets no build
files. A tiny evaluation then runs from a folder outside the checkout.
"""

from __future__ import annotations

import fnmatch
import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: pip's copy of tomli
    from pip._vendor import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("hexapod_env", "baselines", "train", "eval")
# the data files issue 13 names: rl-zoo3 configs, sweeps, tuned baselines
REQUIRED_PACKAGE_DATA = {
    "train": ["configs/*.yaml", "sweeps/*.yaml"],
    "baselines": ["tuned/*.yaml"],
}
# what .gitignore keeps out of a clone, for a tree that is not a git checkout
IGNORED_DIRS = {".git", ".venv", "runs", "build", "dist", "__pycache__"}


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _checkout_files() -> list[str]:
    """Repo-relative paths a clone holds: tracked plus untracked files git does not ignore."""
    try:
        out = subprocess.run(
            ["git", "ls-files", "--cached", "--others", "--exclude-standard", "-z"],
            cwd=ROOT,
            capture_output=True,
            check=True,
            timeout=60,
        ).stdout
    except (OSError, subprocess.CalledProcessError):  # not a git checkout: walk the tree
        files = []
        for folder, subfolders, names in os.walk(ROOT):
            subfolders[:] = [
                d
                for d in subfolders
                if d not in IGNORED_DIRS and not d.endswith((".egg-info", "_cache"))
            ]
            for name in names:
                if not name.endswith(".pyc"):
                    files.append(str((Path(folder) / name).relative_to(ROOT)))
        return sorted(files)
    return sorted(f for f in out.decode().split("\0") if f and (ROOT / f).is_file())


def _matches(relative: str, pattern: str) -> bool:
    # setuptools' package-data globs: "**" spans folders
    return fnmatch.fnmatch(relative, pattern) or fnmatch.fnmatch(
        relative, pattern.replace("**/", "")
    )


def _package_data_files(files: list[str]) -> dict[str, list[str]]:
    """package -> checkout files (relative to the package) its package-data patterns select."""
    data = _pyproject()["tool"]["setuptools"]["package-data"]
    selected = {}
    for package, patterns in data.items():
        inside = [f[len(package) + 1 :] for f in files if f.startswith(package + "/")]
        selected[package] = [f for f in inside if any(_matches(f, p) for p in patterns)]
    return selected


def test_license_and_package_data_are_declared():
    project = _pyproject()["project"]
    assert project["license"] == "MIT"
    assert project["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License") and "2026 hexapod_env contributors" in text
    data = _pyproject()["tool"]["setuptools"]["package-data"]
    for package, patterns in REQUIRED_PACKAGE_DATA.items():
        assert set(patterns) <= set(data[package]), (package, data.get(package))


def test_every_data_file_of_the_packages_is_package_data():
    # a non-Python file inside a package that no pattern selects would be missing once installed
    files = _checkout_files()
    selected = _package_data_files(files)
    missing = [
        f
        for f in files
        if f.split("/")[0] in PACKAGES
        and not f.endswith(".py")
        and f[len(f.split("/")[0]) + 1 :] not in selected.get(f.split("/")[0], [])
    ]
    assert not missing, f"add these to [tool.setuptools.package-data] in pyproject.toml: {missing}"
    assert selected["train"], "train/configs/*.yaml should exist"


@pytest.mark.slow
def test_non_editable_install_runs_an_evaluation_outside_the_checkout(tmp_path):
    files = _checkout_files()
    src = tmp_path / "src"
    for relative in files:
        (src / relative).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / relative, src / relative)
    venv = tmp_path / "venv"
    subprocess.run(
        [sys.executable, "-m", "venv", "--system-site-packages", "--without-pip", str(venv)],
        check=True,
        timeout=120,
    )
    python = venv / "bin" / "python"
    site = Path(
        subprocess.check_output(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
            text=True,
        ).strip()
    )
    if sys.prefix != sys.base_prefix:
        # this interpreter is itself a venv, whose packages --system-site-packages does not
        # reach: a .pth lists its site-packages (pip, setuptools, the dependencies). The .pth
        # files there, the checkout's editable-install finder among them, are not processed.
        parents = dict.fromkeys([sysconfig.get_path("purelib"), sysconfig.get_path("platlib")])
        (site / "_dependencies.pth").write_text("\n".join(parents) + "\n")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env.update(MUJOCO_GL="egl", PIP_DISABLE_PIP_VERSION_CHECK="1")
    install = [str(python), "-m", "pip", "install", "-q", "--no-deps", "--no-build-isolation"]
    subprocess.run(
        [*install, "--no-index", str(src)], check=True, cwd=tmp_path, env=env, timeout=600
    )

    # the package data is installed
    for package, relatives in _package_data_files(files).items():
        for relative in relatives:
            assert (site / package / relative).is_file(), f"{package}/{relative} not installed"
    dist_info = site / "hexapod_env-0.1.0.dist-info"
    assert (dist_info / "licenses" / "LICENSE").is_file()
    assert "License-Expression: MIT" in (dist_info / "METADATA").read_text()

    # a tiny evaluation, as `python -m hexapod_env.eval.evaluate`, from outside the checkout; then the files
    # of the modules it imported
    work = tmp_path / "work"
    work.mkdir()
    argv = ["hexapod_env.eval.evaluate", "--max-steps", "3", "--no-plots", "--out", str(work / "out")]
    script = (
        "import json, runpy, sys\n"
        f"sys.argv = {argv!r}\n"
        "runpy.run_module('hexapod_env.eval.evaluate', run_name='__main__', alter_sys=True)\n"
        "import train  # the one package the evaluation does not need\n"
        f"names = {[*PACKAGES, 'hexapod_env.envs.leg_v1', 'hexapod_env.assets']!r}\n"
        "print(json.dumps({n: sys.modules[n].__file__ for n in names if n in sys.modules}))\n"
    )
    result = subprocess.run(
        [str(python), "-c", script],
        cwd=work,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert result.returncode == 0, result.stderr[-3000:]
    imported = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(imported) == {*PACKAGES, "hexapod_env.envs.leg_v1", "hexapod_env.assets"}
    for name, file in imported.items():
        assert Path(file).is_relative_to(site), (name, file)
        assert not Path(file).resolve().is_relative_to(ROOT), (name, file)
    metrics = json.loads((work / "out" / "metrics.json").read_text())
    assert list(metrics["policies"]) == ["paper"]


# what a base-install code path runs: both envs (reset, steps, a render) and the main job
_BASE_PATHS = """
import json, sys
import gymnasium as gym
import numpy as np
import hexapod_env
for env_id, kwargs in (("HexapodLeg-v1", {}), ("Hexapod-v0", {"render_mode": "rgb_array"})):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.zeros(env.action_space.shape, np.float32))
    if kwargs:
        env.render()
    env.close()
from hexapod_env.eval.evaluate import main
main(["--episodes", "1", "--max-steps", "5", "--out", sys.argv[1], "--no-plots",
      "--no-progress", "--policy", "builtin", "--policy", "paper"])
print(json.dumps(sorted({name.split(".")[0] for name in sys.modules})))
"""


# modules a dependency tries to import and does without (found present, so imported)
OPTIONAL_IMPORTS = {"charset_normalizer": "numpy.f2py.crackfortran tries it, falls back"}


def _requirement_closure(requirements) -> set[str]:
    """The distributions that ``requirements`` (with their extras) install, with their own
    dependencies."""
    from importlib import metadata

    from packaging.requirements import Requirement

    def key(name: str) -> str:
        return name.lower().replace("_", "-")

    seen: set[tuple[str, str]] = set()
    todo = [(key(r.name), extra) for r in requirements for extra in ("", *r.extras)]
    while todo:
        name, extra = todo.pop()
        if (name, extra) in seen:
            continue
        seen.add((name, extra))
        try:
            requires = metadata.requires(name) or []
        except metadata.PackageNotFoundError:
            continue
        for line in requires:
            req = Requirement(line)
            if req.marker is None or req.marker.evaluate({"extra": extra}):
                todo += [(key(req.name), e) for e in ("", *req.extras)]
    return {name for name, _ in seen}


def test_every_module_a_base_install_path_imports_is_a_base_dependency(tmp_path):
    """A plain ``pip install`` (no extras) brings every third-party module that the envs and
    the main job import, also those imported lazily (numba's linear algebra needs scipy)."""
    from importlib import metadata

    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["dependencies"]
    from packaging.requirements import Requirement

    closure = _requirement_closure(Requirement(d) for d in declared)
    env = {**os.environ, "MUJOCO_GL": "egl"}
    out = subprocess.run(
        [sys.executable, "-c", _BASE_PATHS, str(tmp_path / "eval")],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    modules = json.loads(out.strip().splitlines()[-1])
    owners = metadata.packages_distributions()
    missing = {}
    for module in modules:
        skip = module in sys.stdlib_module_names or module in PACKAGES or module in OPTIONAL_IMPORTS
        if skip or module.startswith("_"):
            continue
        dists = {d.lower().replace("_", "-") for d in owners.get(module, [])}
        if dists and not dists & closure:
            missing[module] = sorted(dists)
    assert not missing, f"imported on a base install path but not a base dependency: {missing}"
