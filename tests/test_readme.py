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
    # the main job runs on the base install; the tests on the dev extra, on both cores
    assert "pip install -q . &&" in commands[0] and "hexapod-evaluate" in commands[0]
    assert commands[1].endswith("python -m pytest -q -n 2")


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert _readme_commands()[1] in ci.splitlines()


def test_the_first_60_lines_hold_the_paper_the_pictures_and_both_commands():
    head = "\n".join((ROOT / "README.md").read_text().splitlines()[:60])
    assert "https://doi.org/10.3390/s22103663" in head
    for picture in ("docs/results/hexapod/walk_rough.png", "docs/images/control_loop.svg"):
        assert f"]({picture})" in head and (ROOT / picture).is_file(), picture
    assert all(command in head for command in _readme_commands())


def test_no_sentence_needs_the_projects_history():
    """The README and docs say what is, not how it came to be (no issue numbers, no rounds)."""
    history = re.compile(r"\bissue \d|\bissue's\b|previous round|v0's README", re.I)
    files = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    found = [
        f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
        for path in files
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if history.search(line)
    ]
    assert not found, found
