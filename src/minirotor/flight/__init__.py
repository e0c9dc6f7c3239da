"""Flight records, readers and writers, manoeuvres and simulated flight tests."""

from .io import Column, ColumnMapping, read_csv, read_parquet, read_record, write_csv, write_parquet, write_record
from .record import CANONICAL_UNITS, INPUT_NAMES, FlightRecord, concatenate
from .simulate import SweepPlan, Turbulence, simulate_flight_test, simulate_manoeuvre

__all__ = [
    "CANONICAL_UNITS",
    "INPUT_NAMES",
    "Column",
    "ColumnMapping",
    "FlightRecord",
    "SweepPlan",
    "Turbulence",
    "concatenate",
    "read_csv",
    "read_parquet",
    "read_record",
    "simulate_flight_test",
    "simulate_manoeuvre",
    "write_csv",
    "write_parquet",
    "write_record",
]
