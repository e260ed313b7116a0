"""planners package (see ARCHITECTURE.md)."""
