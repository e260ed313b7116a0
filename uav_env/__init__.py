"""uav_env: the world model of uav-terrain-gym (terrain, weather, obstacles, UAV limits, scenarios,
planning grid, cost of a move and path metrics)."""

__version__ = "0.1.0"
