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
    new = importlib.import_module(f"eval.studies.{name}")
    sys.modules.pop(f"eval.{name}", None)
    with pytest.warns(DeprecationWarning, match=f"eval.{name} moved to eval.studies.{name}"):
        old = importlib.import_module(f"eval.{name}")
    assert old is new
    assert getattr(importlib.import_module("eval"), name) is new


def test_old_study_command_runs_the_moved_script():
    result = subprocess.run(
        [sys.executable, "-m", "eval.extenics", "--help"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert "Extenics from data" in result.stdout
    assert "moved to 'python -m eval.studies.extenics'" in result.stderr


def test_the_library_imports_no_old_path():
    """Importing the library and the studies by their new paths warns about nothing."""
    code = (
        "import warnings; warnings.simplefilter('error', DeprecationWarning);"
        "import eval.evaluate, eval.aggregate, eval.scoring, eval.metrics, eval.plots;"
        + "".join(f"import eval.studies.{n};" for n in STUDIES)
    )
    subprocess.run([sys.executable, "-c", code], check=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error", DeprecationWarning)
        importlib.import_module("eval.studies.law_study")
