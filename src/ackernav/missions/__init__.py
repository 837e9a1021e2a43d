"""missions layer of ackernav (docs/architecture.md)."""
