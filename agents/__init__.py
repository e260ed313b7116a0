"""agents: planners as reference policies (``reference``) and reward shapers (``shaping``), demonstrations and
behaviour cloning (``demos``, ``bc``), SB3 training from YAML configs (``train``, ``uav-train``), seeded scenario
suites (``suites``), the evaluation harness and report (``evaluate``, ``report``, ``plots``) and the benchmark
``uav-compare`` (``compare``). Shipped models live in ``agents/models/``; ``load_agent(name)`` gives one with the
env it was trained in (SB3 zips are pickles: load only files you trust)."""

import agents.shaping  # noqa: F401  (registers the planner fields that the env's field_sensor reads)
from agents.loader import Agent, load_agent

__all__ = ["Agent", "load_agent"]
