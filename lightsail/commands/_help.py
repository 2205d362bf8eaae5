"""The ``--help`` layout of every ``lightsail`` command: the description wrapped, the
``examples:`` epilog printed as written, and each option's default, with its unit, added
to its help line where the line does not state it already."""

from __future__ import annotations

import argparse
import math

__all__ = ["HelpFormatter", "default_text"]

_PREFIXES = {-15: "f", -12: "p", -9: "n", -6: "µ", -3: "m", 0: "", 3: "k", 6: "M", 9: "G", 12: "T"}
_PREFIXED = ("m", "s", "rad", "W", "K", "J")  # units an SI prefix reads well on (nm, µrad, GW)


def default_text(value, unit: str | None = None) -> str:
    """A default for a help line: a number with its unit and SI prefix ("1 nm", "4 GiB"
    stays text), "inf", a choice or text as given."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return ", ".join(map(str, value)) if isinstance(value, (list, tuple)) else str(value)
    if isinstance(value, int):
        return f"{value}" + (f" {unit}" if unit else "")
    if not math.isfinite(value):
        return "inf" + (f" {unit}" if unit else "")
    if not unit:
        return f"{value:g}"
    if unit not in _PREFIXED or value == 0:
        return f"{value:g} {unit}"
    exp = min(max(3 * math.floor(math.log10(abs(value)) / 3), -15), 12)
    return f"{value / 10**exp:g} {_PREFIXES[exp]}{unit}"


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """The epilog (``examples:``) verbatim, as RawDescriptionHelpFormatter prints it, the
    one-paragraph description wrapped; ``(default: ...)`` appended to an option's help
    when it has a default (not None, not an empty list, not a flag) and its line does not
    say "default" itself. The unit comes from the option's type
    (:func:`lightsail.units.quantity` records it as ``type.unit``)."""

    def _fill_text(self, text, width, indent):
        if "\n" in text:  # laid out by hand (examples, a module's usage lines): keep it
            return super()._fill_text(text, width, indent)
        return argparse.HelpFormatter._fill_text(self, text, width, indent)

    def _get_help_string(self, action):
        text = action.help or ""
        default = action.default
        skip = (not action.option_strings or action.required or default is None or default is argparse.SUPPRESS
                or default == [] or isinstance(default, bool) or action.nargs == 0 or "default" in text.lower())
        if skip:
            return text
        shown = default_text(default, getattr(action.type, "unit", None)).replace("%", "%%")
        return f"{text} (default: {shown})" if text else f"default: {shown}"
