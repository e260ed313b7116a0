"""The ant colony family (TACO, IHACO, IHVCACO, EACO, EACO-CSI): colony, heuristic, pheromone, layer graph,
study and kernel."""
