"""Fuzz of the command line (issue 15): every subcommand, discovered from
:func:`lightsail.cli.build_parser`, with generated bad values for every option that takes
one. Each invocation must end with exit 2, one line on stderr, no traceback, and no file
written outside the temporary folder.

The default run draws a seeded sample of (option, value) pairs bounded in count and
time (< 60 s); ``-m slow`` runs every pair.
"""

from __future__ import annotations

import argparse
import os
import random
import time
from pathlib import Path

import pytest

BAD_VALUES = ("", "abc", "nan", "-nan", "inf", "-inf", "1e999", "1e-320 m", "1e300", "1e-320", "0x", "½")
"""Values no typed option accepts: empty, not a number, not finite, or outside [1e-150, 1e150]."""
TEXT_BAD_VALUES = ("",)
"""For free-text options (file names, source names): only the empty value is bad for all."""
VALID = {("--memory-budget", "1e300"), ("--outer-scale", "inf")}
"""Pairs that are not bad: 1e300 bytes is no limit; an infinite outer scale is Kolmogorov."""
OUTPUT_SUFFIXES = {".npz", ".fits", ".png", ".csv", ".ecsv", ".json", ".nc", ".html", ".toml"}
SEED = 20260615
DEFAULT_CASES = 160
TIME_LIMIT_S = 45.0


def _base(tmp: Path) -> dict:
    """A valid, cheap command line per (command, action); options are then replaced."""
    return {
        ("plan", None): ["--source-diameter", "4km", "--dx", "40m", "--distance", "1e8m", "--wavelength", "1um"],
        ("propagate", None): ["--w0", "1mm", "--wavelength", "1um", "--distance", "1m", "--n", "32", "--dx",
                              "0.2mm", "--out", str(tmp / "f.npz")],
        ("efficiency", None): ["--aperture-diameter", "4km", "--sail-diameter", "2m", "--wavelength", "1060nm",
                               "--distance", "4e9m"],
        ("launch", None): ["--eta", "closed-form", "--t-end", "20s", "--out", str(tmp / "l")],
        ("atmosphere", "profile"): [],
        ("atmosphere", "screens"): ["--n", "16", "--dx", "1cm", "--r0", "10cm", "--seed", "1",
                                    "--out", str(tmp / "s.fits")],
        ("return-light", None): [str(tmp / "no-launch")],
        ("sail", "forces"): ["--beam-radius", "1m", "--power", "1GW", "--n", "32"],
        ("sail", "stability"): ["--beam-radius", "1m", "--power", "1GW", "--n", "32", "--duration", "1ms"],
        ("validate", None): ["no-such-case", "--out", str(tmp / "v")],
    }


def _commands():
    """(command, action or None, parser) for every subcommand and sub-action."""
    from lightsail.cli import build_parser

    out = []
    for action in build_parser()._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                nested = [a for a in sub._actions if isinstance(a, argparse._SubParsersAction)]
                if nested:
                    out += [(name, act, p) for act, p in nested[0].choices.items()]
                else:
                    out.append((name, None, sub))
    return out


def _cases():
    """(command, action, option, value) for every option that takes a value."""
    from lightsail.commands import nonempty_text

    cases = []
    for name, act, parser in _commands():
        for a in parser._actions:
            if a.nargs == 0 or isinstance(a, (argparse._HelpAction, argparse._SubParsersAction)):
                continue
            option = a.option_strings[0] if a.option_strings else None
            text = a.type in (None, nonempty_text) and a.choices is None
            cases += [(name, act, option, v) for v in (TEXT_BAD_VALUES if text else BAD_VALUES)
                      if (option, v) not in VALID]
    return cases


def _argv(tmp, name, act, option, value):
    base = list(_base(tmp).get((name, act), []))
    head = [name] + ([act] if act else [])
    if option is None:  # a positional: the bad value in its place
        if base and not base[0].startswith("-"):
            base[0] = value
        else:
            base.insert(0, value)
        return head + base
    if option in base:
        i = base.index(option)
        del base[i:i + 2]
    return head + base + [f"{option}={value}"]


def _snapshot(root: Path) -> dict:
    """mtime and size of every file under ``root`` (the checkout, outside .git/.venv)."""
    skip = {".git", ".venv", "__pycache__", ".pytest_cache"}
    found = {}
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if d not in skip]
        for f in filenames:
            p = os.path.join(dirpath, f)
            try:
                st = os.lstat(p)
            except FileNotFoundError:
                continue
            found[p] = (st.st_mtime_ns, st.st_size)
    return found


def _run_cases(cases, tmp_path, monkeypatch, capsys, time_limit):
    from lightsail.cli import main

    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache"))
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
    repo = Path(__file__).resolve().parents[2]
    before = _snapshot(repo)
    failures, start = [], time.monotonic()
    for name, act, option, value in cases:
        if time.monotonic() - start > time_limit:
            break
        argv = _argv(tmp_path, name, act, option, value)
        try:
            code = main(argv)
        except SystemExit as e:  # argparse's own exit
            code = e.code
        err = capsys.readouterr().err.strip().splitlines()
        if code != 2 or len(err) != 1 or "Traceback" in "\n".join(err):
            failures.append((argv, code, err[-3:]))
    # new output files only (.npz, .fits, .png, ...): sources may change under an editor meanwhile
    new = {p for p in set(_snapshot(repo)) - set(before) if Path(p).suffix in OUTPUT_SUFFIXES
           or Path(p).name == ".lightsail-output.json"}
    assert not new, f"a fuzzed command wrote into the checkout: {sorted(new)[:5]}"
    assert not [p for p in work.iterdir() if p.name.startswith(".")], "temporary files left in the working folder"
    assert not failures, "\n".join(f"{a} -> exit {c}: {e}" for a, c, e in failures[:20]) + \
        f"\n({len(failures)} failing of {len(cases)})"


def test_every_subcommand_is_fuzzed():
    names = {name for name, _, _ in _commands()}
    assert {"plan", "propagate", "efficiency", "launch", "atmosphere", "return-light", "sail", "validate"} <= names
    assert len(_cases()) > 500


def test_fuzz_bad_values_give_exit_2_and_one_line(tmp_path, monkeypatch, capsys):
    """A seeded sample of every (option, bad value) pair, bounded in count and time."""
    cases = _cases()
    random.Random(SEED).shuffle(cases)
    _run_cases(cases[:DEFAULT_CASES], tmp_path, monkeypatch, capsys, TIME_LIMIT_S)


@pytest.mark.slow
def test_fuzz_every_option_with_every_bad_value(tmp_path, monkeypatch, capsys):
    _run_cases(_cases(), tmp_path, monkeypatch, capsys, 3600.0)
