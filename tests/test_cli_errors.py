"""The one error wrapper: one line and exit 2, GESTURELAB_DEBUG=1 shows the traceback (#12)."""

from __future__ import annotations

import argparse

import pytest

from gesturelab.model.exceptions import ProfileError
from gesturelab.simulate.cli import guarded, run_guarded


def _raises(exc: BaseException):
    def command(_args: argparse.Namespace) -> int:
        raise exc
    return command


@pytest.mark.parametrize("exc, line", [
    (ProfileError("p.toml:3: [blend] grid_points: expected 2-11, found 1"),
     "gesturelab: p.toml:3: [blend] grid_points: expected 2-11, found 1"),
    (FileNotFoundError(2, "No such file or directory", "x.gst"),
     "gesturelab: x.gst: No such file or directory"),
    (RuntimeError("boom"), "gesturelab: internal error: RuntimeError: boom (set "
                           "GESTURELAB_DEBUG=1 for the traceback, and please report it)"),
    (KeyboardInterrupt(), "gesturelab: interrupted"),
])
def test_every_failure_is_one_line_and_exit_2(exc, line, capsys, monkeypatch):
    monkeypatch.delenv("GESTURELAB_DEBUG", raising=False)
    assert run_guarded(_raises(exc), argparse.Namespace()) == 2
    assert capsys.readouterr().err == line + "\n"


def test_debug_shows_the_traceback_of_an_internal_error(monkeypatch):
    monkeypatch.setenv("GESTURELAB_DEBUG", "1")
    with pytest.raises(RuntimeError, match="boom"):
        run_guarded(_raises(RuntimeError("boom")), argparse.Namespace())


def test_a_guarded_command_names_itself_and_is_not_wrapped_twice(capsys):
    run = guarded("gesturelab blend")(_raises(ProfileError("bad")))
    assert run(argparse.Namespace()) == 2
    assert run_guarded(run, argparse.Namespace()) == 2
    assert capsys.readouterr().err == "gesturelab blend: bad\n" * 2
