"""Option rules every verb gets from the parser (docs/bad-inputs.md, third catalogue).

:func:`enforce_rules` is applied by :func:`minirotor.cli.build_parser` to each verb's sub-parser after
its ``add_arguments``, so a new verb module gets the rules for free:

* an option that takes a value (``-o``, ``--seed``, ``--start``, ``--window``, ``--mapping``, an
  ``nargs="+"`` list such as ``--fix``) given twice is an error naming both values, instead of the last
  one winning silently; options declared repeatable (``action="append"``: ``--signal``, ``--band
  OUT/IN=LO:HI``, ``--unit``) stay repeatable, and a flag given twice is harmless;
* every option the user gave is recorded, so a verb can refuse an option it will not use
  (:func:`refuse_unused`) instead of ignoring it, and tell a default from a value typed on the command
  line (:func:`given`).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from typing import Any

from ..errors import ArgumentError

__all__ = ["enforce_rules", "given", "given_text", "refuse_unused"]

_GIVEN = "_given"
"""Namespace attribute: ``dest -> (option string, value)`` of every option given on the command line."""


def _record(action: argparse.Action, namespace: argparse.Namespace, values: Any, option_string: str | None,
            *, once: bool) -> None:
    seen: dict[str, tuple[str, Any]] = namespace.__dict__.setdefault(_GIVEN, {})
    if option_string is None:  # a positional argument: argparse fills it once
        seen.setdefault(action.dest, (str(action.metavar or action.dest), values))
        return
    if once and action.dest in seen:
        first = seen[action.dest][1]
        raise argparse.ArgumentError(action, f"given twice ({_show(first)} and {_show(values)}); expected it once "
                                             "(an option that takes a value is not repeatable)")
    seen[action.dest] = (option_string, values)


def _show(value: Any) -> str:
    if isinstance(value, list | tuple):
        return repr(" ".join(str(v) for v in value))
    return repr(str(value))


class _StoreOnce(argparse._StoreAction):
    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _record(self, namespace, values, option_string, once=True)
        super().__call__(parser, namespace, values, option_string)


class _StoreConstNoted(argparse._StoreConstAction):
    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _record(self, namespace, self.const, option_string, once=False)
        super().__call__(parser, namespace, values, option_string)


class _StoreTrueNoted(argparse._StoreTrueAction):
    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _record(self, namespace, True, option_string, once=False)
        super().__call__(parser, namespace, values, option_string)


class _StoreFalseNoted(argparse._StoreFalseAction):
    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        _record(self, namespace, False, option_string, once=False)
        super().__call__(parser, namespace, values, option_string)


class _AppendNoted(argparse._AppendAction):
    def __call__(self, parser: argparse.ArgumentParser, namespace: argparse.Namespace, values: Any,
                 option_string: str | None = None) -> None:
        seen: dict[str, tuple[str, Any]] = namespace.__dict__.setdefault(_GIVEN, {})
        previous: list[Any] = seen.get(self.dest, ("", []))[1]
        seen[self.dest] = (option_string or self.dest, [*previous, values])
        super().__call__(parser, namespace, values, option_string)


_RULES: dict[type, type] = {
    argparse._StoreAction: _StoreOnce,
    argparse._StoreConstAction: _StoreConstNoted,
    argparse._StoreTrueAction: _StoreTrueNoted,
    argparse._StoreFalseAction: _StoreFalseNoted,
    argparse._AppendAction: _AppendNoted,
}


def enforce_rules(parser: argparse.ArgumentParser) -> None:
    """Give every action of ``parser`` the rules above (its class becomes the noting subclass)."""
    for action in parser._actions:
        rule = _RULES.get(type(action))
        if rule is not None:
            action.__class__ = rule


def given(args: argparse.Namespace, dest: str) -> bool:
    """Whether the option of ``dest`` was typed on the command line (not its default)."""
    return dest in getattr(args, _GIVEN, {})


def given_text(args: argparse.Namespace, dest: str) -> str:
    """The option as typed, ``--duration 40`` (``--fs`` for a flag), for messages."""
    option, value = getattr(args, _GIVEN, {})[dest]
    if isinstance(value, bool):
        return option
    if isinstance(value, list | tuple):
        return f"{option} {' '.join(str(v) for v in value)}"
    return f"{option} {value}"


def refuse_unused(args: argparse.Namespace, dests: Iterable[str], because: str) -> None:
    """Raise :class:`ArgumentError` naming each of ``dests`` the user gave: the verb would not use them.

    ``because`` completes the sentence "... is not used ...": ``"by --format bin (the SystemID flight
    has its own rate, length and noise)"``.
    """
    used = [given_text(args, d) for d in dests if given(args, d)]
    if used:
        verb = "is" if len(used) == 1 else "are"
        raise ArgumentError(f"{', '.join(used)} {verb} not used {because}; drop {'it' if len(used) == 1 else 'them'}")
