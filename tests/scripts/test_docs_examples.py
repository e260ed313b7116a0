"""Every shell and Python example of README.md and docs/**/*.md (fenced ``bash`` / ``python`` blocks) runs on the
shipped or shared data, in a subprocess in a temporary folder, shrunk where it is long (``tests/examples.py``)."""

from __future__ import annotations

from pathlib import Path

import pytest

from tests.examples import Example, doc_examples
from tests.scripts.test_help_examples import params, run_or_skip

EXAMPLES = doc_examples()
# the examples of the default run (a few seconds each); the others are slow (trainings, suites, benchmarks)
FAST = {f"docs/world.md #{k}" for k in (1, 2, 3, 4)}  # (the k-th example of a page, so that prose edits keep it)
FAST |= {"docs/interop.md #2", "docs/planners/search.md #1", "docs/planners/aco.md #1", "docs/planners/fluid.md #1"}
FAST |= {"docs/guide/add-an-effect.md #1"}


def test_the_docs_have_shell_and_python_examples() -> None:
    kinds = [e.kind for e in EXAMPLES]
    assert kinds.count("python") >= 10 and kinds.count("shell") >= 10
    assert {e.source.split(" #")[0] for e in EXAMPLES} >= {"README.md", "docs/envs.md", "docs/agents.md"}
    assert FAST <= {e.source for e in EXAMPLES}, "a fast example moved: name it by its new number"


@pytest.mark.parametrize("example", params(EXAMPLES, FAST))
def test_each_docs_example_runs(example: Example, tmp_path: Path, request: pytest.FixtureRequest) -> None:
    run_or_skip(example, tmp_path, request)
