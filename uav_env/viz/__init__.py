"""Pictures: contour and 3D views of scenarios and paths, the env's renderer, the offline HTML page."""
