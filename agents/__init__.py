"""agents package (see ARCHITECTURE.md)."""
