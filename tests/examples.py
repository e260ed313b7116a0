"""The examples of the project's ``--help`` texts and docs, and a runner that runs one as a user would.

Where they come from:

- the console commands of ``pyproject.toml [project.scripts]``: each ````uav-... ...```` in its module docstring
  (its ``--help`` description);
- the scripts in ``scripts/``: each indented ``python scripts/...`` / ``uav-...`` line of the module docstring (the
  ``--help`` text of ``RawDescriptionHelpFormatter``), with its ``\\`` continuations;
- ``README.md`` and ``docs/**/*.md``: every fenced ``bash`` block (its commands) and ``python`` block (run as a
  script). A block right after ``<!-- example: no-run (WHY) -->`` is not run (a fragment, a synopsis), nor is a
  ``pymdownx.snippets`` include (``--8<-- "file"``: the included file has its own tests). A block right after
  ``<!-- example: setup (COMMANDS) -->`` runs COMMANDS first (the earlier runs a recorded command starts from,
  e.g. the previous agent a selection compares against), as Sphinx's ``testsetup``.

Not run: install commands (``pip install ...``) and the test suite itself (``pytest ...``).

How: in a subprocess, in a fresh folder ``tmp/work`` whose ``../shared`` is the shared data folder (so the
examples' ``../shared/data/...`` paths resolve) and whose ``scripts`` is the repository's; the console commands
are small wrappers on ``PATH`` that call this checkout's entry points (``PYTHONPATH`` = the repository), so an
example's output files land in the temporary folder. Long examples run with the documented shrink of
:data:`SHRINK`: arguments appended to the command (the last occurrence of an option wins in argparse), e.g.
``uav-train ... --timesteps 256``, ``uav-compare ... --n 1``; outputs that a script writes into the repository by
default (``docs/results/*.md``, the shipped G-FCNN weights) are sent to the temporary folder instead.
"""

from __future__ import annotations

import ast
import glob
import importlib.util
import itertools
import os
import re
import shlex
import shutil
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
NO_RUN = re.compile(r"<!-- example: no-run \(([^)]+)\) -->\s*$")
SETUP = re.compile(r"<!-- example: setup \((.+)\) -->\s*$")
_FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)


@dataclass(frozen=True)
class Example:
    """One example: where it is (``source``), ``"shell"`` commands or ``"python"`` code, and its text."""

    source: str
    kind: str
    text: str
    setup: str = ""
    line: int = 0  # of a docs block's fence

    def __str__(self) -> str:
        return f"{self.source} (line {self.line})" if self.line else self.source


def console_commands() -> dict[str, str]:
    """``{name: "module:function"}`` of ``pyproject.toml [project.scripts]``."""
    table = (REPO / "pyproject.toml").read_text().split("[project.scripts]", 1)[1].split("\n[", 1)[0]
    return dict(re.findall(r'^([\w-]+)\s*=\s*"([\w.]+:\w+)"', table, re.M))


def _docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text()), clean=True) or ""


def help_examples() -> list[Example]:
    """The examples of every console command's and script's ``--help``."""
    out = []
    for name, target in console_commands().items():
        module = REPO / (target.split(":")[0].replace(".", "/") + ".py")
        doc = " ".join(_docstring(module).split())
        for k, text in enumerate(re.findall(rf"``({re.escape(name)} [^`]+)``", doc)):
            out.append(Example(f"{name} --help #{k + 1}", "shell", text))
    for script in sorted((REPO / "scripts").glob("*.py")):
        blocks: list[list[str]] = []
        previous = ""
        for line in _docstring(script).splitlines():
            if re.match(r"\s+(python scripts/|uav-)", line) or (previous.rstrip().endswith("\\") and line.strip()):
                if not previous.strip() or not blocks:
                    blocks.append([])
                blocks[-1].append(line.strip())
            elif line.strip():
                line = ""
            previous = line
        for k, block in enumerate(blocks):
            out.append(Example(f"scripts/{script.name} --help #{k + 1}", "shell", "\n".join(block)))
    return out


def doc_examples() -> list[Example]:
    """The fenced bash and python blocks of README.md and docs/**/*.md (but the no-run ones and includes)."""
    out = []
    for page in [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]:
        text, k = page.read_text(), 0
        for m in _FENCE.finditer(text):
            lang, body = m.group(1), m.group(2)
            before = text[: m.start()].rstrip("\n").rsplit("\n", 1)[-1]
            if lang not in ("bash", "python") or NO_RUN.search(before) or body.lstrip().startswith("--8<--"):
                continue
            setup = SETUP.search(before)
            kind = "shell" if lang == "bash" else "python"
            if kind == "shell" and not commands(body):
                continue  # install commands and the test suite only
            k += 1
            line = text[: m.start()].count("\n") + 1
            where = f"{page.relative_to(REPO)} #{k}"  # (the k-th example of the page: prose edits keep it)
            out.append(Example(where, kind, body, setup.group(1) if setup else "", line))
    return out


def commands(text: str) -> list[list[str]]:
    """The commands of shell ``text`` as argument lists: continuations joined, comments dropped, split at
    newlines, ``&&`` and ``;``; install commands and the test suite left out."""
    out: list[list[str]] = []
    for line in text.replace("\\\n", " ").splitlines():
        words = shlex.split(line, comments=True)
        cmd: list[str] = []
        for w in [*words, "&&"]:
            if w in ("&&", ";"):
                if cmd and cmd[0] not in ("pip", "pytest"):
                    out.append(cmd)
                cmd = []
            else:
                cmd.append(w)
    return out


def _program(argv: list[str]) -> str:
    return argv[1] if argv[0] == "python" and len(argv) > 1 and argv[1].endswith(".py") else argv[0]


# The documented shrink of each long example: arguments appended to the command (argparse keeps the last
# occurrence of an option), and outputs that would land in the repository sent to the temporary folder.
_TRAIN = ["--timesteps", "256", "--eval-freq", "128", "--eval-scenarios", "1", "--checkpoint-freq", "128"]
_TRAIN += ["--hyper", "n_steps=32", "--hyper", "batch_size=32", "--hyper", "n_epochs=1", "--hyper", "n_envs=4"]
_TRAIN += ["--hyper", "pool_size=8", "--hyper", "pool_refresh=1"]
SHRINK: dict[str, list[str]] = {
    "uav-train": _TRAIN,
    "uav-compare": ["--n", "1"],
    "scripts/bench_aco.py": ["--seeds", "1", "--sweep-seeds", "1", "--repeat", "1", "--scenarios", "eaco-simple"],
    "scripts/bench_ctg.py": ["--n", "1", "--repeat", "1"],
    "scripts/bench_env.py": ["--duration", "0.05", "--rounds", "1", "--resets", "2", "--pool-size", "8"],
    "scripts/bench_fluid.py": ["--repeat", "1", "--windows", "1", "--no-write"],
    "scripts/bench_ompl.py": ["--seeds", "1", "--time-budget", "0.2"],
    "scripts/bench_planners.py": ["--repeat", "1"],
    "scripts/bench_policy.py": ["--steps", "20"],
    "scripts/bench_resolution.py": ["--seeds", "1", "--groups", "30m", "--out", "resolution.md"],
    "scripts/bench_train.py": ["--steps", "512", "--warmup", "256", "--dummy-steps", "256", "--out", "training.md"],
    "scripts/bench_weather.py": ["--repeat", "1"],
    "scripts/bench_wind_planners.py": ["--n", "1"],
    "scripts/bench_world.py": ["--repeat", "1"],
    "scripts/select_agent.py": ["--n", "1"],
    "scripts/shaping_study.py": ["--timesteps", "256", "--seeds", "0", "--conditions", "ppo"],
    "scripts/train_gfcnn.py": ["--bundles", "4", "--iterations", "5", "--out", "gfcnn.pt"],
}
_BC = {"--bc-episodes": "2", "--dagger-rounds": "1", "--seeds": "0-1", "--n": "1"}


def shrunk(argv: list[str]) -> list[str]:
    """``argv`` with its program's shrink appended (and ``--bc-episodes`` / ``--dagger-rounds`` / ``--seeds`` of
    a training capped, where the example gives them)."""
    prog = _program(argv)
    extra = list(SHRINK.get(prog, []))
    if prog in ("uav-train",):
        extra += [w for opt, v in _BC.items() if opt in argv and opt != "--n" for w in (opt, v)]
    return argv + extra


def missing(text: str) -> list[str]:
    """The optional modules a command or code needs and this environment lacks (such a command is skipped)."""
    want = {"ompl": r"bench_ompl", "ray": r"--ray\b", "plotly": r"--html", "xarray": r"GFS|gfs|weather|\.nc\b"}
    return [m for m, pat in want.items() if re.search(pat, text) and importlib.util.find_spec(m) is None]


def workspace(tmp: Path) -> tuple[Path, dict[str, str]]:
    """The folder an example runs in (``tmp/work``, with ``../shared`` and ``scripts``) and its environment."""
    work, bin_dir = tmp / "work", tmp / "bin"
    (work / "docs" / "results").mkdir(parents=True)  # where some examples write their tables
    bin_dir.mkdir()
    (tmp / "shared").symlink_to(SHARED, target_is_directory=True)
    (work / "scripts").symlink_to(REPO / "scripts", target_is_directory=True)
    for name, target in console_commands().items():
        module, func = target.split(":")
        wrapper = bin_dir / name
        main = f"import sys\nfrom {module} import {func}\n\nif __name__ == '__main__':\n    sys.exit({func}())\n"
        wrapper.write_text(f"#!{sys.executable}\n{main}")  # as pip writes it (guarded: worker processes import it)
        wrapper.chmod(0o755)
    (bin_dir / "python").symlink_to(sys.executable)
    env = {
        **os.environ,
        "PATH": f"{bin_dir}{os.pathsep}{os.environ.get('PATH', '')}",
        "PYTHONPATH": str(REPO),
        "MPLBACKEND": "Agg",
        "UAV_POOL_CACHE": str(tmp / "pool-cache"),
    }
    return work, env


def run(example: Example, tmp: Path, timeout: float = 900.0) -> tuple[int, list[str]]:
    """Run ``example`` (shrunk, after its setup) in a fresh workspace under ``tmp``; AssertionError with its
    output on failure. Returns how many commands ran and those skipped for a missing optional module."""
    work, env = workspace(tmp)
    if example.kind == "python":
        (work / "example.py").write_text(example.text)
        runs = [[sys.executable, "example.py"]]
        lacking = missing(example.text)
        if lacking:
            return 0, [f"the python example ({', '.join(lacking)} missing)"]
        skipped: list[str] = []
    else:
        runs, skipped = [], []
        for argv in commands(example.setup.replace(";", "\n") + "\n" + example.text):
            lacking = missing(shlex.join(argv))
            if lacking:
                skipped.append(f"{shlex.join(argv)} ({', '.join(lacking)} missing)")
            else:
                runs.append(shrunk(argv))
    for argv in runs:
        expanded = [sorted(glob.glob(w, root_dir=work)) or [w] if "*" in w else [w] for w in argv]
        argv = [w for ws in expanded for w in ws]
        exe = shutil.which(argv[0], path=env["PATH"]) or argv[0]
        done = subprocess.run(
            [exe, *argv[1:]], cwd=work, env=env, capture_output=True, text=True, timeout=timeout, check=False
        )
        tail = (done.stdout + done.stderr)[-4000:]
        assert done.returncode == 0, f"{example}: {shlex.join(argv)} exited {done.returncode}:\n{tail}"
        unwritten = [
            p for p in outputs(argv) if not glob.glob(f"{glob.escape(p.stem)}*{p.suffix}", root_dir=work / p.parent)
        ]
        assert not unwritten, f"{example}: {shlex.join(argv)} exited 0 but wrote no {unwritten}:\n{tail}"
    return len(runs), skipped


def outputs(argv: list[str]) -> list[Path]:
    """The files and folders a command is told to write (``--out``: its last one; every ``--export``, ``--html``,
    ``--json``); with several planners ``uav-plan`` inserts each one's name before the suffix."""
    named = [(a, b) for a, b in itertools.pairwise(argv) if a in ("--out", "--export", "--html", "--json")]
    outs = [b for a, b in named if a == "--out"][-1:]
    return [Path(b) for b in outs + [b for a, b in named if a != "--out"]]
