"""Every example of the console commands' and the scripts' ``--help`` runs on the shipped or shared data, in a
temporary folder, shrunk where it is long (``tests/examples.py``: what is run, how, and each command's shrink).
``uav-plan``'s examples are run in-process by ``tests/planners/test_plan_cli_examples.py``."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from tests.examples import Example, console_commands, help_examples, run

EXAMPLES = [e for e in help_examples() if not e.source.startswith("uav-plan ")]
# the examples of the default run (a few seconds each); the others are slow (trainings, benchmarks, suites)
FAST = {"scripts/bench_weather.py --help #1"}


def params(examples: list[Example], fast: set[str]) -> list:
    """One test per example, its id the source in words that ``-k`` takes (``docs/world.md-1``), slow unless in
    ``fast``."""
    return [
        pytest.param(e, id=re.sub(r"[^\w./:-]+", "-", e.source), marks=() if e.source in fast else pytest.mark.slow)
        for e in examples
    ]


def run_or_skip(example: Example, tmp_path: Path, request: pytest.FixtureRequest) -> None:
    """Run the example (skipped without the shared data it names, or when every command needs a missing extra)."""
    if "../shared" in example.text + example.setup:
        request.getfixturevalue("dem_dir")
    ran, skipped = run(example, tmp_path)
    if not ran:
        pytest.skip(f"needs what is not installed: {skipped}")


def test_every_console_command_and_script_has_help_examples() -> None:
    sources = {e.source.split(" --help")[0] for e in help_examples()}
    assert set(console_commands()) <= sources
    scripts = {p.name for p in (Path(__file__).resolve().parents[2] / "scripts").glob("*.py")}
    assert {f"scripts/{s}" for s in scripts} <= sources
    assert FAST <= {e.source for e in EXAMPLES}


@pytest.mark.parametrize("example", params(EXAMPLES, FAST))
def test_each_help_example_runs(example: Example, tmp_path: Path, request: pytest.FixtureRequest) -> None:
    run_or_skip(example, tmp_path, request)
