"""Flight records, readers and writers, simulated flight tests."""

from .dataflash import DataFlashLog, open_dataflash, read_dataflash
from .io import Column, ColumnMapping, read_csv, read_parquet, read_record, write_csv, write_parquet, write_record
from .normalise import InputMapping, normalise_inputs, servo_mapping
from .readers import LogSummary, MessageSummary, describe_log, read_flight_records, read_log, select_records
from .record import CANONICAL_UNITS, INPUT_NAMES, FlightRecord, concatenate
from .resample import Gap, RawSignal, find_gaps, resample
from .simulate import SweepPlan, Turbulence, simulate_flight_test, simulate_manoeuvre
from .systemid import SysIdSegment, ardupilot_chirp, find_segments, read_sysid
from .ulog import ULogFile, open_ulog, read_ulog

__all__ = [
    "CANONICAL_UNITS",
    "INPUT_NAMES",
    "FlightRecord",
    "concatenate",
    # canonical CSV / Parquet
    "Column",
    "ColumnMapping",
    "read_csv",
    "read_parquet",
    "read_record",
    "write_csv",
    "write_parquet",
    "write_record",
    # simulated flight tests
    "SweepPlan",
    "Turbulence",
    "simulate_flight_test",
    "simulate_manoeuvre",
    # log readers (pyulog and pymavlink are imported only when a log is opened)
    "read_log",
    "read_flight_records",
    "select_records",
    "describe_log",
    "LogSummary",
    "MessageSummary",
    "open_ulog",
    "read_ulog",
    "ULogFile",
    "open_dataflash",
    "read_dataflash",
    "DataFlashLog",
    "find_segments",
    "read_sysid",
    "SysIdSegment",
    "ardupilot_chirp",
    "resample",
    "RawSignal",
    "Gap",
    "find_gaps",
    "InputMapping",
    "normalise_inputs",
    "servo_mapping",
]
