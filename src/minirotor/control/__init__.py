"""Flight-control design from an identified model (issue 20; docs/control.md)."""
