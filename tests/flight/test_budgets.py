"""Third catalogue, budgets (docs/bad-inputs.md rows 98-100): every size bounded with an early, named refusal.

A 10^7-column header took 3.2 GB, one 100 MB line 806 MB, 1,000 files on the command line 5 GB; each is
now refused before the work, by a limit stated in the code and the message.
"""

from __future__ import annotations

import pytest

from minirotor.cli import MAX_FLIGHT_FILES, main
from minirotor.errors import LogFormatError
from minirotor.flight.io import MAX_COLUMNS, read_csv
from minirotor.flight.tail import MAX_LINE_BYTES


def test_row98_a_header_wider_than_the_limit_is_refused_naming_its_width(tmp_path):
    n = MAX_COLUMNS + 1
    path = tmp_path / "wide.csv"
    path.write_text(",".join(f"c{i}" for i in range(n)) + "\n" + ",".join("1" for _ in range(n)) + "\n")
    with pytest.raises(LogFormatError, match=rf"the header has {n:,} columns; expected at most {MAX_COLUMNS:,}"):
        read_csv(path)


@pytest.mark.parametrize("where", ["header", "row"])
def test_row99_a_line_longer_than_the_limit_is_refused_naming_where_it_starts(tmp_path, where):
    path = tmp_path / "long.csv"
    long = "1" * (MAX_LINE_BYTES + 10)
    path.write_text(f"time,{long}\n0,1\n" if where == "header" else f"time,p\n0,1\n1,{long}\n2,3\n")
    start = 0 if where == "header" else len("time,p\n0,1\n")
    with pytest.raises(LogFormatError, match=rf"the line starting at byte {start} is longer than "
                                             rf"{MAX_LINE_BYTES:,} bytes"):
        read_csv(path)


def test_row100_more_flight_files_than_the_limit_are_refused_before_any_is_read(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    names = [f"r{k}.csv" for k in range(MAX_FLIGHT_FILES + 1)]  # none exists: the count is refused first
    assert main(["frequency", *names, "-o", "out.csv"]) == 2
    assert f"{MAX_FLIGHT_FILES + 1:,} FLIGHT files; expected at most {MAX_FLIGHT_FILES}" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []
