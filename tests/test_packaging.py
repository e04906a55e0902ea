"""The project installs non-editable and runs from the installed copy, package data included,
under its own namespace only (the repo's ``eval/``, ``train/``, ``baselines/`` as
``hexapod_env.eval``, ``.train``, ``.baselines``; in a checkout their short names are the same
modules).

tests/test_wheel.py builds the wheel from a copy of the checkout (what a user's clone holds),
installs it without extras into a fresh venv and runs it from a folder outside the checkout;
these tests check the declarations it builds from.
"""

from __future__ import annotations

import fnmatch
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: pip's copy of tomli
    from pip._vendor import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
# the repo's package folders; all but hexapod_env install under it (pyproject's package-dir)
PACKAGES = ("hexapod_env", "baselines", "train", "eval")
# the data files the tools read: rl-zoo3 configs, sweeps, tuned baselines, kept models
REQUIRED_PACKAGE_DATA = {
    "hexapod_env.train": ["configs/*.yaml", "sweeps/*.yaml"],
    "hexapod_env.baselines": ["tuned/*.yaml", "trained/*/*.json", "trained/*/*.zip"],
}
# what .gitignore keeps out of a clone, for a tree that is not a git checkout
IGNORED_DIRS = {".git", ".venv", "runs", "build", "dist", "__pycache__"}


def _pyproject() -> dict:
    return tomllib.loads((ROOT / "pyproject.toml").read_text())


def _folder(package: str) -> str:
    """The repo folder of a dotted package (pyproject's package-dir, else its dotted path)."""
    mapping = _pyproject()["tool"]["setuptools"].get("package-dir", {})
    parts = package.split(".")
    for n in range(len(parts), 0, -1):
        head = ".".join(parts[:n])
        if head in mapping:
            return "/".join([mapping[head], *parts[n:]])
    return "/".join(parts)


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
        folder = _folder(package)
        inside = [f[len(folder) + 1 :] for f in files if f.startswith(folder + "/")]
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
    chosen = {f"{_folder(package)}/{f}" for package, fs in selected.items() for f in fs}
    missing = [
        f
        for f in files
        if f.split("/")[0] in PACKAGES and not f.endswith(".py") and f not in chosen
    ]
    assert not missing, f"add these to [tool.setuptools.package-data] in pyproject.toml: {missing}"
    assert selected["hexapod_env.train"], "train/configs/*.yaml should exist"


def test_every_package_folder_is_installed_under_the_namespace():
    """pyproject's explicit package list names every folder with an ``__init__.py`` (a new
    subpackage cannot be forgotten), each under ``hexapod_env``; the tool folders map there."""
    setuptools = _pyproject()["tool"]["setuptools"]
    listed = setuptools["packages"]
    assert all(p == "hexapod_env" or p.startswith("hexapod_env.") for p in listed), listed
    assert setuptools["package-dir"] == {
        f"hexapod_env.{name}": name for name in PACKAGES if name != "hexapod_env"
    }
    folders = sorted(
        str(init.parent.relative_to(ROOT))
        for name in PACKAGES
        for init in (ROOT / name).rglob("__init__.py")
        if "__pycache__" not in init.parts
    )
    assert sorted(_folder(p) for p in listed) == folders
    assert len(set(listed)) == len(listed)


def test_one_version_and_the_python_ci_runs():
    project = _pyproject()["project"]
    assert "version" not in project and project["dynamic"] == ["version"]
    attr = _pyproject()["tool"]["setuptools"]["dynamic"]["version"]["attr"]
    assert attr == "hexapod_env.__version__"
    import hexapod_env

    assert re.fullmatch(r"\d+\.\d+\.\d+", hexapod_env.__version__)
    # CI (.ci/run) runs the interpreter that runs these tests: requires-python is its version
    ci = f"{sys.version_info.major}.{sys.version_info.minor}"
    assert project["requires-python"] == f">={ci}"
    assert f"Programming Language :: Python :: {ci}" in project["classifiers"]
    assert _pyproject()["tool"]["ruff"]["target-version"] == f"py{ci.replace('.', '')}"
    assert project["urls"]["Paper"] == "https://doi.org/10.3390/s22103663"
    changelog = (ROOT / "CHANGELOG.md").read_text()
    assert "## [Unreleased]" in changelog
    import yaml

    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    assert {"cff-version", "message", "title", "authors"} <= set(citation)  # CFF's required keys
    assert citation["type"] == "software" and citation["license"] == project["license"]
    paper = citation["preferred-citation"]
    assert paper["doi"] == "10.3390/s22103663" and citation["references"] == [paper]
    assert [a["family-names"] for a in paper["authors"]] == ["Gal", "Ciocîrlan", "Vlădăreanu"]
    assert "version" not in citation  # one source: hexapod_env.__version__


_CHECKOUT_NAMES = """
import importlib, json, sys
import eval.metrics, train.callbacks, baselines.tuned, eval.studies.bench
import hexapod_env.eval.metrics, hexapod_env.train.callbacks, hexapod_env.baselines.tuned
pairs = [("eval.metrics", "hexapod_env.eval.metrics"), ("train.callbacks",
         "hexapod_env.train.callbacks"), ("baselines.tuned", "hexapod_env.baselines.tuned"),
         ("eval", "hexapod_env.eval"), ("eval.studies.bench", "hexapod_env.eval.studies.bench")]
same = [sys.modules[a] is sys.modules[b] for a, b in pairs]
from eval.metrics import METRICS
from hexapod_env.eval.metrics import METRICS as M2
print(json.dumps({"same": same, "registry": METRICS is M2}))
"""


def _python(argv: list, cwd: Path, env: dict | None = None, timeout: int = 300):
    """``argv`` run (its output captured as text) with MUJOCO_GL=egl."""
    env = {**(os.environ if env is None else env), "MUJOCO_GL": "egl"}
    return subprocess.run(
        [str(a) for a in argv], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


def test_short_names_in_a_checkout_are_the_namespaced_modules():
    out = _python([sys.executable, "-c", _CHECKOUT_NAMES], ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    result = json.loads(out.stdout.strip().splitlines()[-1])
    assert result == {"same": [True] * 5, "registry": True}


@pytest.mark.parametrize("module", ["eval.evaluate", "hexapod_env.eval.evaluate"])
def test_python_m_runs_by_either_name_in_a_checkout(module):
    result = _python([sys.executable, "-m", module, "--help"], ROOT)
    assert result.returncode == 0, result.stderr[-2000:]
    text = " ".join(result.stdout.split())  # argparse wraps the help
    assert text.startswith("usage: ") and "model:<kept model>" in text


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
