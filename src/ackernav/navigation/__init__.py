"""navigation layer of ackernav (docs/architecture.md)."""
