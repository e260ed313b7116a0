"""The 3D fluid-flow streamline planner: flow world, obstacles, streamline bundle, G-FCNN evaluator, its labels
and kernel."""
