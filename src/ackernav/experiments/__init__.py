"""experiments layer of ackernav (docs/architecture.md)."""
