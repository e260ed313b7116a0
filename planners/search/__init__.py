"""Graph search on the planning grid: A*, Dijkstra, ISAA, their heuristics, the cost-to-go table and the kernel."""
