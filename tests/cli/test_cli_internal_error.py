"""An exception that is not a MinirotorError (nor a bad path) is a bug: exit 3, one line asking to report it."""

import json

import pytest

import minirotor.cli.model as model_verb
from minirotor.cli import EXIT_INTERNAL, EXIT_USAGE, main
from minirotor.errors import ModelError


@pytest.mark.parametrize("exc", [ValueError("index 3 out of range"), KeyError("Lb"), ZeroDivisionError("division")])
def test_internal_error_exits_3_with_a_request_to_report(monkeypatch, capsys, exc):
    def broken(args):
        raise exc

    monkeypatch.setattr(model_verb, "run", broken)
    assert main(["model", "r50-hover"]) == EXIT_INTERNAL == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("minirotor model: error: internal error: ")
    assert type(exc).__name__ in err and "please report it with the command line" in err


def test_internal_error_in_json_mode_is_a_json_object(monkeypatch, capsys):
    def broken(args):
        raise RuntimeError("unexpected state")

    monkeypatch.setattr(model_verb, "run", broken)
    assert main(["model", "r50-hover", "--json"]) == 3
    data = json.loads(capsys.readouterr().out)
    assert data["error"] == "RuntimeError" and "internal error" in data["message"]


def test_a_minirotor_error_stays_a_usage_error(monkeypatch, capsys):
    def bad_input(args):
        raise ModelError("parameter 'Lb' = nan; expected a finite number")

    monkeypatch.setattr(model_verb, "run", bad_input)
    assert main(["model", "r50-hover"]) == EXIT_USAGE == 2
    err = capsys.readouterr().err
    assert err == "minirotor model: error: parameter 'Lb' = nan; expected a finite number\n"
