"""Moved modules keep working from their old paths for one release, with a warning, as one
module object (never two copies)."""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import pytest

STUDIES = ("law_study", "reproduce_paper", "bench", "render_walk", "physics_report", "extenics")


@pytest.mark.parametrize("name", STUDIES)
def test_old_study_path_is_the_moved_module_with_a_warning(name):
    new = importlib.import_module(f"hexapod_env.eval.studies.{name}")
    sys.modules.pop(f"hexapod_env.eval.{name}", None)
    sys.modules.pop(f"eval.{name}", None)
    match = f"hexapod_env.eval.{name} moved to hexapod_env.eval.studies.{name}"
    with pytest.warns(DeprecationWarning, match=match):
        old = importlib.import_module(f"hexapod_env.eval.{name}")
    assert old is new
    assert getattr(importlib.import_module("hexapod_env.eval"), name) is new
    # the checkout's short name too (hexapod_env.checkout_names): the same module object
    assert importlib.import_module(f"eval.{name}") is new


def test_old_study_command_runs_the_moved_script():
    result = subprocess.run(
        [sys.executable, "-m", "hexapod_env.eval.extenics", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "Extenics from data" in result.stdout
    assert "moved to 'python -m hexapod_env.eval.studies.extenics'" in result.stderr


# the old paths themselves, which warn by design
OLD_PATHS = {f"hexapod_env.eval.{name}" for name in STUDIES} | {"hexapod_env.controllers.kernel"}


def test_no_module_of_the_project_imports_an_old_path():
    """Importing every module of the project by its new path warns about nothing moved."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    modules = sorted(
        ".".join(
            ("hexapod_env",) * (package != "hexapod_env")
            + p.relative_to(root).with_suffix("").parts
        ).removesuffix(".__init__")
        for package in ("hexapod_env", "baselines", "eval", "train")
        for p in (root / package).rglob("*.py")
    )
    modules = [m for m in modules if m not in OLD_PATHS and m != "hexapod_env.eval._moved"]
    assert "hexapod_env.eval.studies.law_study" in modules
    assert "hexapod_env.compiled.world_loop" in modules
    code = (
        "import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
        + "".join(f"import {m}\n" for m in modules)
        # a moved name read through hexapod_env.gait's module __getattr__ would warn here
        + "import hexapod_env.gait as g; assert not any(n in vars(g) for n in g._MOVED_TO)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        importlib.import_module("hexapod_env.eval.studies.law_study")
