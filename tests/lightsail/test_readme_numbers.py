"""The README's command examples write distinct folders, and the numbers it quotes for
them are what the library equivalents compute (issue 12 item 6): the closed-form launch
of `lightsail launch --eta closed-form --t-end 600s --out launch-closed` gives
β(600 s) = 0.140, the knee at ~193 s, and `lightsail return-light launch-closed` the
1 nm separation at 0.58 s (a function of β(t) only: no wave optics needed for it)."""

import re
import shlex
from pathlib import Path

import numpy as np
import pytest

import lightsail
from lightsail.return_light import separation_summary

README = Path(__file__).resolve().parents[2] / "README.md"


def _commands() -> list:
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"```\n(.*?)```", text, re.S)
    return [shlex.split(line.split("#")[0]) for block in blocks for line in block.splitlines()
            if line.startswith("lightsail ")]


def _out(words):
    return words[words.index("--out") + 1] if "--out" in words else "launch-out"


def test_readme_launch_examples_write_distinct_folders_and_return_light_reads_one_of_them():
    cmds = _commands()
    launches = [_out(w) for w in cmds if w[1] == "launch"]
    assert len(launches) == len(set(launches)), launches
    for words in (w for w in cmds if w[1] == "return-light"):
        assert words[2] in launches, words


@pytest.fixture(scope="module")
def closed_form_600s():
    return lightsail.launch(eta="closed-form", compare=(), t_end="600 s")


def _quoted(pattern: str) -> float:
    return float(re.search(pattern, README.read_text(encoding="utf-8")).group(1))


def test_readme_closed_form_beta_and_knee(closed_form_600s):
    s = closed_form_600s.summary
    assert s["beta_end"] == pytest.approx(_quoted(r"β\(600 s\) = ([0-9.]+) with the printed closed form"), abs=5e-4)
    assert s["t_alpha_switch_s"] == pytest.approx(_quoted(r"falls at ~([0-9.]+) s"), abs=1.0)


def test_readme_separation_time_of_the_return_light_example(closed_form_600s):
    t = closed_form_600s.trajectory
    sep = separation_summary(*(np.asarray(t[c], dtype=float) for c in ("t", "r", "beta")),
                             closed_form_600s.scenario.wavelength, 1e-9)
    assert sep["t_separation_s"] == pytest.approx(_quoted(r"drive line ([0-9.]+) s after the start"), abs=0.005)
    assert sep["t_separation_observed_s"] == pytest.approx(_quoted(r"at the projector at ([0-9.]+) s"), abs=0.05)
