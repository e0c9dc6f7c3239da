"""Flight records, readers and writers, manoeuvres and simulated flight tests."""

from .record import CANONICAL_UNITS, INPUT_NAMES, FlightRecord, concatenate

__all__ = ["CANONICAL_UNITS", "INPUT_NAMES", "FlightRecord", "concatenate"]
