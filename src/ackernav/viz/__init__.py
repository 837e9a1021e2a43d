"""viz layer of ackernav (docs/architecture.md)."""
