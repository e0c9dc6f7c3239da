"""docs/guide.md is executed: a wrong example, or a printed number the program no longer gives, fails CI.

The guide is read as a sequence of fenced blocks, run in order in one namespace, in a temporary working
directory:

* ```` ```python ````: executed (one shared namespace, like a notebook); stdout is captured.
* ```` ```console ````: every ``$ minirotor ...`` line is run through :func:`minirotor.cli.main` (shell
  globs expanded, as a shell would) and must exit with code 0; stdout is captured.
* ```` ```toml file=NAME ```` (any language with ``file=NAME``): written to ``NAME`` before the next block
  runs, so the files the reader is told to write are the ones the examples use.
* ```` ```text ```` right after a python or console block: its expected output.  Each non-blank line
  (whitespace collapsed) must appear in the captured stdout, in order; a line ``...`` stands for lines
  left out.  This is what keeps every number the guide prints equal to the program's real output.
* ``logs/`` of the working directory links to the real flight logs (``<project>/../shared/data/real`` or
  ``$MINIROTOR_REAL_DATA``, see ``tests/conftest.py``); the simulated SystemID log is written by the
  guide itself (``minirotor simulate --format bin``), so every other block runs from an install.  A
  block whose info string contains ``realdata`` reads a real log: without them it is skipped (with its
  output block), and the test says so.

Run ``python tests/test_guide.py`` to print every block's output (to update the guide after a change).
"""

from __future__ import annotations

import contextlib
import glob
import io
import os
import re
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
GUIDE = ROOT / "docs" / "guide.md"
REAL_LOGS = (
    "px4_s250_quad_flight.ulg",
    "arduplane_bench_49s.bin",
    "tradheli_x8_roll_mixer_chirp.csv",
)
CPU_BUDGET = 60.0
"""CPU seconds the whole guide may take (measured 18-24 s; wall time on a loaded machine is longer, so
the budget is on CPU time, which other jobs do not inflate)."""

_SKIPPED = "<the block before was skipped: no real logs>"
_FENCE = re.compile(r"^```([^\n`]*)\n(.*?)^```[ \t]*$", re.S | re.M)


@dataclass(frozen=True)
class Block:
    """One fenced block of the guide."""

    line: int  # 1-based line of the opening fence
    language: str
    tags: frozenset[str]
    file: str | None
    text: str

    @property
    def realdata(self) -> bool:
        return "realdata" in self.tags


def parse(markdown: str) -> list[Block]:
    """The fenced blocks of ``markdown``, in order."""
    blocks = []
    for m in _FENCE.finditer(markdown):
        words = m.group(1).split()
        language = words[0] if words else ""
        file = next((w[5:] for w in words[1:] if w.startswith("file=")), None)
        tags = frozenset(w for w in words[1:] if not w.startswith("file="))
        blocks.append(Block(markdown.count("\n", 0, m.start()) + 1, language, tags, file, m.group(2)))
    return blocks


def console_commands(block: Block) -> list[list[str]]:
    """The argv of every ``$ minirotor ...`` line of a console block (continuation lines joined)."""
    text = block.text.replace("\\\n", " ")
    commands = []
    for line in text.splitlines():
        if not line.startswith("$ "):
            continue
        words = shlex.split(line[2:], comments=True)
        assert words and words[0] == "minirotor", f"guide line {block.line}: only minirotor commands run: {line}"
        commands.append(words[1:])
    return commands


def expand_globs(argv: list[str]) -> list[str]:
    """Expand shell wildcards as a shell would (a pattern that matches nothing is kept)."""
    out: list[str] = []
    for w in argv:
        out.extend((sorted(glob.glob(w)) or [w]) if any(c in w for c in "*?[") else [w])
    return out


def _normalise(line: str) -> str:
    return " ".join(line.split())


def check_output(expected: str, actual: str, where: str) -> None:
    """Every non-blank line of ``expected`` occurs, in order, in ``actual`` (whitespace collapsed)."""
    lines = [_normalise(x) for x in actual.splitlines()]
    k = 0
    for want in (_normalise(x) for x in expected.splitlines()):
        if not want or want == "...":
            continue
        while k < len(lines) and want not in lines[k]:
            k += 1
        if k == len(lines):
            raise AssertionError(f"{where}: expected output line not found (in order):\n  {want!r}\n"
                                 f"actual output:\n{actual}")
        k += 1


def prepare_logs(workdir: Path, real: Path | None) -> None:
    """``logs/``: the real flight logs (linked), when there are any."""
    logs = workdir / "logs"
    logs.mkdir()
    for name in REAL_LOGS:
        if real is not None and (real / name).exists():
            (logs / name).symlink_to(real / name)


def run_guide(workdir: Path, *, real: Path | None, echo: bool = False,
              outputs: dict[str, str] | None = None) -> list[str]:
    """Run every block of the guide in ``workdir``; return the notes of skipped blocks.

    ``outputs``, when given, receives each python and console block's captured stdout by its place.
    """
    from minirotor.cli import main

    blocks = parse(GUIDE.read_text(encoding="utf-8"))
    namespace: dict[str, object] = {"__name__": "__guide__"}
    skipped: list[str] = []
    last_output: str | None = None
    old = Path.cwd()
    os.chdir(workdir)
    try:
        prepare_logs(workdir, real)
        for block in blocks:
            t_block = time.perf_counter()
            where = f"docs/guide.md line {block.line} ({block.language})"
            if block.realdata and real is None:
                skipped.append(where)
                last_output = _SKIPPED
                continue
            if block.file:
                Path(block.file).write_text(block.text, encoding="utf-8")
                last_output = None
            elif block.language == "python":
                out = io.StringIO()
                with contextlib.redirect_stdout(out):
                    exec(compile(block.text, where, "exec"), namespace)  # noqa: S102 - the guide's own code
                last_output = out.getvalue()
            elif block.language == "console":
                out = io.StringIO()
                for words in console_commands(block):
                    argv = expand_globs(words)  # after the previous command has written its files
                    with contextlib.redirect_stdout(out):
                        code = main(argv)
                    assert code == 0, f"{where}: minirotor {' '.join(argv)} exited with {code}\n{out.getvalue()}"
                last_output = out.getvalue()
            elif block.language == "text":
                assert last_output is not None, f"{where}: an output block must follow a python or console block"
                if last_output is not _SKIPPED:
                    check_output(block.text, last_output, where)
                last_output = None
                continue
            else:
                last_output = None
                continue
            if outputs is not None and last_output is not None:
                outputs[where] = last_output
            if echo and last_output is not None:
                print(f"===== {where} ({time.perf_counter() - t_block:.2f} s)\n{last_output}")
    finally:
        os.chdir(old)
    return skipped


def test_guide_parses_into_runnable_blocks():
    blocks = parse(GUIDE.read_text(encoding="utf-8"))
    kinds = {b.language for b in blocks}
    assert {"python", "console", "text", "toml"} <= kinds
    # every output block follows code it can be checked against
    for prev, b in zip(blocks, blocks[1:], strict=False):
        if b.language == "text":
            assert prev.language in ("python", "console") and not prev.file, f"guide line {b.line}"
    assert sum(len(console_commands(b)) for b in blocks if b.language == "console") >= 8


def test_output_check_catches_a_changed_number():
    # the checker itself can fail: a number that differs by one digit is not found
    check_output("J_ave = 4.19\n...\nLb 170", "x\nJ_ave = 4.19 (ok)\ny\nLb   170 1/s^2\n", "self-test")
    with pytest.raises(AssertionError, match="not found"):
        check_output("J_ave = 4.18", "J_ave = 4.19 (ok)", "self-test")
    with pytest.raises(AssertionError, match="not found"):  # order matters
        check_output("b\na", "a\nb", "self-test")


def test_readme_links_the_guide():
    assert "docs/guide.md" in (ROOT / "README.md").read_text(encoding="utf-8")


def test_guide_runs_and_prints_what_it_says(tmp_path, real_data_or_none, no_huge_percentages):
    t0 = time.process_time()
    outputs: dict[str, str] = {}
    skipped = run_guide(tmp_path, real=real_data_or_none, outputs=outputs)
    cpu = time.process_time() - t0
    no_huge_percentages("\n".join(outputs.values()), "the guide")  # issue 18: no printed number above 1e6 %
    assert cpu < CPU_BUDGET, f"the guide took {cpu:.1f} CPU s (budget {CPU_BUDGET:g} s): shorten its examples"
    if skipped:
        pytest.skip(f"ran the guide without the real flight logs; skipped {len(skipped)} blocks: {skipped}")


if __name__ == "__main__":  # print every block's output, to write or update the guide
    import tempfile

    sys.path.insert(0, str(ROOT / "tests"))
    from conftest import real_data_dir

    with tempfile.TemporaryDirectory() as tmp:
        t0, c0 = time.perf_counter(), time.process_time()
        print("skipped:", run_guide(Path(tmp), real=real_data_dir(), echo=True))
        print(f"elapsed {time.perf_counter() - t0:.1f} s, CPU {time.process_time() - c0:.1f} s")
