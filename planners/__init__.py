"""planners: search algorithms over the world model (see ARCHITECTURE.md). ``plan(name, scenario, **params)``."""

from planners.base import PlanResult, available, parameters, plan

__all__ = ["PlanResult", "available", "parameters", "plan"]
