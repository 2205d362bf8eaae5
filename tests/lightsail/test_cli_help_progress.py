"""Commands whose output explains itself (issue 12 items 7, 8): every option's help
states its default (or that it is required / has none), every command's --help ends
with examples, every command takes --quiet; `lightsail plan | head` exits quietly; the
plan table prints memory in MiB/GiB and no sentinel values; progress is tqdm, counts
without a total where the total grows, and writes no carriage returns off a terminal."""

import argparse
import io
import subprocess
import sys
import time

import pytest

from lightsail.cli import EXIT_BROKEN_PIPE, build_parser
from lightsail.commands._help import default_text
from lightsail.progress import progress_bar

PLAN = ["plan", "--source-diameter", "4km", "--dx", "4m", "--distance", "1.9e8m", "--wavelength", "1060nm",
        "--window", "2m", "--focus", "1.9e8m"]


def _commands(parser=None, path=("lightsail",)):
    """(path, parser) of every command and action that runs (no further actions)."""
    parser = parser or build_parser()
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield path, parser
    for a in subs:
        for name, p in a.choices.items():
            yield from _commands(p, (*path, name))


COMMANDS = [c for c in _commands() if len(c[0]) > 1]


@pytest.mark.parametrize("path, parser", COMMANDS, ids=[" ".join(p[1:]) for p, _ in COMMANDS])
def test_every_option_has_a_help_line_with_its_default(path, parser):
    formatter = parser._get_formatter()
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction) or not action.option_strings:
            continue
        text = formatter._get_help_string(action) or ""
        assert text, f"{' '.join(path)} {action.option_strings[0]} has no help line"
        if action.nargs == 0 or action.required:
            continue
        assert "default" in text.lower() or "required" in text.lower(), \
            f"{' '.join(path)} {action.option_strings[0]}: {text!r} does not state its default"


@pytest.mark.parametrize("path, parser", COMMANDS, ids=[" ".join(p[1:]) for p, _ in COMMANDS])
def test_every_command_takes_quiet_and_ends_its_help_with_examples(path, parser):
    assert "--quiet" in parser._option_string_actions
    text = parser.format_help().rstrip()
    examples = text[text.rindex("examples:"):].splitlines()[1:]
    assert 1 <= len(examples) <= 2 and all(line.strip().startswith(" ".join(path)) for line in examples), text


def test_defaults_are_shown_with_their_unit():
    assert default_text(1e-9, "m") == "1 nm" and default_text(4000.0, "m") == "4 km"
    assert default_text(0.1, "m") == "100 mm" and default_text(float("inf"), "m") == "inf m"
    parser = dict(COMMANDS)[("lightsail", "return-light")]
    lines = {a.dest: parser._get_formatter()._get_help_string(a) for a in parser._actions}
    assert lines["figure_rms"].endswith("(default: 0 m)") and lines["seed"].endswith("(default: 20260606)")


def test_plan_into_a_closed_pipe_exits_quietly():
    cmd = f"{sys.executable} -m lightsail.cli {' '.join(PLAN)} --json | head -c 10 >/dev/null; " \
          "exit ${PIPESTATUS[0]}"
    # a plan JSON is ~8 kB (one pipe buffer holds it); repeat the write by asking for help too
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert "Broken pipe" not in out.stderr and "Traceback" not in out.stderr, out.stderr
    assert out.returncode in (0, EXIT_BROKEN_PIPE)


def test_main_returns_141_without_a_message_when_stdout_is_closed(monkeypatch, capsys):
    import lightsail.cli as cli

    class Closed(io.StringIO):
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

    monkeypatch.setattr(sys, "stdout", Closed())
    assert cli.main(PLAN) == EXIT_BROKEN_PIPE
    assert "Broken pipe" not in capsys.readouterr().err


def test_plan_table_prints_memory_in_binary_units_and_no_sentinels(capsys):
    from lightsail.cli import main

    assert main(PLAN) == 0
    text = capsys.readouterr().out
    assert "1e+300" not in text and "[bytes]" not in text and "peak memory 0" not in text
    assert "MiB" in text and "budget 4 GiB" in text
    assert "not estimated (the method is refused by a constraint above)" in text


def test_a_growing_total_is_counted_without_percentages_or_time_left():
    stream = io.StringIO()
    with progress_bar("η table", unit="distance", grows=True, show=True, stream=stream) as p:
        for i in range(1, 20):
            p(i, i + 3)  # the total grows with every report, as refine_log_z's does
    text = stream.getvalue()
    assert "19 distances" in text and "%" not in text and "<" not in text and "\r" not in text


def test_a_fixed_total_shows_it_and_off_a_terminal_writes_plain_lines():
    stream = io.StringIO()
    with progress_bar("screens", unit="screen", show=True, stream=stream) as p:
        for i in range(1, 5):
            time.sleep(0.01)
            p(i, 4)
    lines = stream.getvalue().splitlines()
    assert "\r" not in stream.getvalue() and lines[-1].startswith("screens: 100%") and "4/4" in lines[-1]


def test_progress_is_silent_off_a_terminal_unless_asked_and_with_quiet():
    for kwargs in ({}, {"quiet": True, "show": True}):
        stream = io.StringIO()
        with progress_bar("x", stream=stream, **kwargs) as p:
            p(1, 2)
            p(2, 2)
        assert stream.getvalue() == ""
