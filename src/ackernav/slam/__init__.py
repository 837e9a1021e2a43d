"""slam layer of ackernav (docs/architecture.md)."""
