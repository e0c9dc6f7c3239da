"""Flight records, readers and writers, simulated flight tests."""

from typing import TYPE_CHECKING

from .._lazy import lazy_namespace

# also the name of a module: bound now, before that module is imported (minirotor._lazy)
from .resample import resample

# the other names are imported on first use (minirotor._lazy: `minirotor frequency` needs few of them)
_ORIGINS = {
    "DataFlashLog": "dataflash",
    "open_dataflash": "dataflash",
    "read_dataflash": "dataflash",
    "Column": "io",
    "ColumnMapping": "io",
    "read_csv": "io",
    "read_parquet": "io",
    "read_record": "io",
    "write_csv": "io",
    "write_parquet": "io",
    "write_record": "io",
    "InputMapping": "normalise",
    "normalise_inputs": "normalise",
    "servo_mapping": "normalise",
    "LogSummary": "readers",
    "MessageSummary": "readers",
    "describe_log": "readers",
    "read_flight_records": "readers",
    "read_log": "readers",
    "select_records": "readers",
    "CANONICAL_UNITS": "record",
    "INPUT_NAMES": "record",
    "FlightRecord": "record",
    "concatenate": "record",
    "Gap": "resample",
    "RawSignal": "resample",
    "find_gaps": "resample",
    "SweepPlan": "simulate",
    "Turbulence": "simulate",
    "simulate_flight_test": "simulate",
    "simulate_manoeuvre": "simulate",
    "SysIdSegment": "systemid",
    "ardupilot_chirp": "systemid",
    "find_segments": "systemid",
    "read_sysid": "systemid",
    "ULogFile": "ulog",
    "open_ulog": "ulog",
    "read_ulog": "ulog",
}
__getattr__, __dir__ = lazy_namespace(__name__, _ORIGINS)

if TYPE_CHECKING:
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
