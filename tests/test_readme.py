"""The README holds exactly two set-up-and-run commands and CI runs the same test command."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    return [
        block.strip()
        for block in re.findall(r"```bash\n(.*?)```", text, flags=re.S)
        if "pip install" in block
    ]


def test_readme_has_two_setup_and_run_commands():
    commands = _readme_commands()
    assert len(commands) == 2, commands
    assert all(c.count("\n") == 0 for c in commands)  # each is one line a newcomer copies
    assert all("pip install -q torch==2.13.0" in c for c in commands)
    assert commands[1].endswith("python -m pytest -q")


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert _readme_commands()[1] in ci.splitlines()
