"""Data types shared by every validation case.

A case is a module in :mod:`validation.cases` exposing ``AREA`` (section title),
``TITLE`` and ``run(out_dir: pathlib.Path, quick: bool) -> CaseResult``. The report
(:mod:`validation.report`) collects them; the tests run every case with ``quick=True``.

Three kinds of row: a *check* compares a computed value with an independent reference
within a tolerance and can fail; a *sweep* is a set of checks of one property over one
parameter (:func:`sweep`), shown as one row plus a figure; a *regression note*
(:func:`regression_note`, kind ``"note"``) records a number that cannot fail by
construction (an identity, a bound the method guarantees) so that a change shows up,
and is displayed but never counted as a pass.
"""

from dataclasses import dataclass, field, replace
import math

__all__ = ["Check", "Figure", "CaseResult", "check_close", "check_bound", "regression_note", "sweep",
           "KINDS"]

KINDS = ("abs", "rel", "max", "min", "note")


@dataclass(frozen=True)
class Check:
    """One comparison of a computed value with a reference.

    Attributes
    ----------
    name : what is checked (one line).
    value : the computed value.
    reference : the reference value (or bound).
    source : where the reference comes from (formula and citation, independent
        method, published figure).
    tolerance : allowed difference (absolute or relative, see ``kind``).
    kind : ``"abs"``, ``"rel"``, ``"max"`` (value <= reference), ``"min"``
        (value >= reference) or ``"note"`` (a regression note: shown, never a pass).
    why : why the tolerance is what it is (sampling, standard error, ...); for a
        note, why it is not a check.
    unit : unit of value and reference ("" for dimensionless).
    sweep : name of the sweep this check belongs to ("" for none); the report
        shows a sweep as one row and a figure of value against ``at``.
    at : the swept parameter's value for this point [``axis``].
    axis : the swept parameter with its unit, e.g. "z / z_R" or "L [m]".
    headline : a short label when this check pins a number quoted in the README
        (shown in the report's summary), else "".
    """

    name: str
    value: float
    reference: float
    source: str
    tolerance: float
    kind: str
    why: str
    unit: str = ""
    sweep: str = ""
    at: float = math.nan
    axis: str = ""
    headline: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"Check.kind must be one of {', '.join(KINDS)}, got {self.kind!r}")

    @property
    def is_note(self) -> bool:
        """A regression note: displayed, not counted as a pass (and never a failure)."""
        return self.kind == "note"

    @property
    def error(self) -> float:
        """Absolute or relative difference, as ``kind`` says (NaN for bounds)."""
        if self.kind == "abs":
            return abs(self.value - self.reference)
        if self.kind == "rel":
            return abs(self.value - self.reference) / abs(self.reference)
        return math.nan

    @property
    def used(self) -> float:
        """Fraction of the tolerance used: |error|/tolerance (abs, rel); for a bound,
        how far the value has gone towards it (value/bound for an upper bound, bound/value
        for a lower one, both for positive numbers; else 0 inside, inf outside). NaN for
        a note. Above 1 means failed."""
        if self.is_note:
            return math.nan
        if not math.isfinite(self.value):
            return math.inf
        if self.kind in ("abs", "rel"):
            if self.tolerance > 0:
                return self.error / self.tolerance
            return 0.0 if self.error == 0 else math.inf
        bound = self.reference + self.tolerance if self.kind == "max" else self.reference - self.tolerance
        if self.kind == "max" and bound > 0 and self.value >= 0:
            return self.value / bound
        if self.kind == "min" and bound > 0 and self.value > 0:
            return bound / self.value
        return 0.0 if self.passed else math.inf

    @property
    def passed(self) -> bool:
        """True when the check holds; a note never fails (it is not a check)."""
        if self.is_note:
            return True
        if not math.isfinite(self.value):
            return False
        if self.kind in ("abs", "rel"):
            return self.error <= self.tolerance
        if self.kind == "max":
            return self.value <= self.reference + self.tolerance
        if self.kind == "min":
            return self.value >= self.reference - self.tolerance
        raise ValueError(f"Check.kind must be one of {', '.join(KINDS)}, got {self.kind!r}")

    def as_dict(self) -> dict:
        return {"name": self.name, "value": self.value, "reference": self.reference,
                "source": self.source, "tolerance": self.tolerance, "kind": self.kind,
                "error": self.error, "why": self.why, "unit": self.unit, "passed": self.passed,
                "is_note": self.is_note, "sweep": self.sweep, "at": self.at, "axis": self.axis,
                "headline": self.headline}


def check_close(name, value, reference, tolerance, *, kind="abs", source, why, unit="", headline="") -> Check:
    """A :class:`Check` that ``value`` equals ``reference`` within ``tolerance``."""
    return Check(name, float(value), float(reference), source, float(tolerance), kind, why, unit,
                 headline=headline)


def check_bound(name, value, bound, *, upper=True, source, why, unit="") -> Check:
    """A :class:`Check` that ``value <= bound`` (``upper``) or ``value >= bound``."""
    return Check(name, float(value), float(bound), source, 0.0, "max" if upper else "min", why, unit)


def regression_note(name, value, *, why, source="", reference=math.nan, unit="") -> Check:
    """A regression note: a number recorded so that a change shows, for a property
    that holds by construction (``why`` says which construction). Displayed in the
    report as a note, never counted as a passed check."""
    return Check(name, float(value), float(reference), source, math.nan, "note", why, unit)


def sweep(name: str, axis: str, points) -> list:
    """Checks of one property over one parameter, marked as the sweep ``name``.

    ``points`` is an iterable of ``(at, Check)``; each check keeps its own value,
    reference and tolerance. The report shows the sweep as one row (the point that
    used most of its tolerance, and how many passed) and a figure of value and
    reference against ``at``, with every point in a collapsible table.
    """
    return [replace(c, sweep=name, at=float(at), axis=axis) for at, c in points]


@dataclass(frozen=True)
class Figure:
    """A PNG written by a case, with a caption saying what to look at."""

    path: str
    caption: str


@dataclass
class CaseResult:
    """What one case returns: checks, figures, free-text notes and metadata
    (seeds, plans, parameters) recorded in the report."""

    area: str
    title: str
    checks: list = field(default_factory=list)
    figures: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    tables: list = field(default_factory=list)  # (caption, header list, rows list-of-lists)
    meta: dict = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(c.passed for c in self.checks)

    def counted(self) -> list:
        """The checks proper (regression notes left out)."""
        return [c for c in self.checks if not c.is_note]
