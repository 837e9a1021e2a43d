"""interop layer of ackernav (docs/architecture.md)."""
