"""The world model: terrain, geodesy, void filling, weather, obstacles, UAV limits, scenarios (presets and a seeded
generator), the shared planning grid, the cost of a move and the path metrics."""
