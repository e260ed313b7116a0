"""OMPL's planners as peers on the same feasibility and cost (optional extra ``ompl``)."""
