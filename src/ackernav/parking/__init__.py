"""parking layer of ackernav (docs/architecture.md)."""
