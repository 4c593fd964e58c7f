"""The README stays true: its test command is the one CI runs, its models table is current."""

import re
from pathlib import Path

import biomech

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text()


def _quickstart():
    block = README.split("## Quickstart", 1)[1].split("```bash", 1)[1].split("```", 1)[0]
    return [line for line in block.strip().splitlines() if not line.startswith("#")]


def test_quickstart_has_two_commands_and_ci_runs_the_test_one():
    commands = _quickstart()
    assert len(commands) == 2
    ci = (ROOT / ".ci" / "run").read_text()
    assert commands[1] in ci.splitlines()


def test_models_table_is_current():
    rows = re.findall(r"^\| `(\w+)` \| (\d+) \| ([\d.]+) \|", README, flags=re.M)
    assert sorted(r[0] for r in rows) == biomech.models.names()
    for name, dof, mass in rows:
        m = biomech.load(name)
        assert (int(dof), float(mass)) == (m.nv, round(m.total_mass, 2))
