"""The validation report: one self-contained HTML page and results.json.

The page needs no server, no JavaScript and no network: CSS is inline and every
figure is embedded as a base64 ``data:`` URI. It opens with a summary that fits one
screen (1280 × 800): the PASS/FAIL verdict with the counts, one row per area (cases,
checks, failures, regression notes, figures) and the headline numbers the README
quotes, each against its independent reference. Then one section per area, where
each check appears once (value, reference and its source, tolerance and why), a
sweep of one property over one parameter is one row plus a figure (its points in a
collapsible table), regression notes are shown apart from the checks and never
counted as passes, and bulky detail (data tables, warnings, tracebacks, the run
record) is collapsible. Then the environment (versions, git revision, FFT backend,
CPU, mode, per-case times) and the run record (seeds, plans and parameters each case
put in ``CaseResult.meta``). A print stylesheet lays it out for A4 or Letter. All
text is HTML-escaped. results.json holds the same data machine-readably; a run can
be read back with :func:`read_results`.
"""

import base64
import html
import io
import json
import math
import mimetypes
import numbers
import os
import re
import struct
from pathlib import Path

from validation.framework import CaseResult, Check, Figure
from lightsail.output import atomic_write_json, atomic_write_text
from validation.runner import CaseRun, Run

__all__ = ["render_html", "results_dict", "write_report", "read_results", "jsonable", "png_info",
           "REPORT_NAME", "RESULTS_NAME", "FIGURE_DPI"]

REPORT_NAME = "report.html"
RESULTS_NAME = "results.json"
_MAX_LIST = 200  # longer arrays in meta are summarised, not dumped
_MAX_FAILED_LISTED = 6  # failures named in the summary (all are in their sections)
FIGURE_DPI = 150  # figures the report draws; case figures below this are marked

_CSS = """
*{box-sizing:border-box}
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;font-size:14px;
 margin:0 auto;max-width:1240px;padding:.6em 1.2em;color:#1b1b1b;line-height:1.35}
h1{font-size:1.5em;margin:.2em 0} h2{font-size:1.3em;border-bottom:2px solid #ccc;padding-bottom:.15em;margin-top:1.6em}
h3{font-size:1.08em;margin:1.3em 0 .2em 0} .sub{color:#555;margin:.1em 0 .4em 0;font-size:.92em}
a{color:#0b57a4}
.banner{padding:.45em .9em;border-radius:6px;font-size:1.15em;font-weight:bold;margin:.5em 0}
.banner.pass{background:#dff3e0;border:2px solid #2e7d32;color:#1b5e20}
.banner.fail{background:#fde2e1;border:2px solid #c62828;color:#8e0000}
.banner ul{font-size:.72em;font-weight:normal;margin:.3em 0 0 0;padding-left:1.4em}
.summary-grid{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:0 1.2em}
table{border-collapse:collapse;margin:.4em 0 .9em 0;font-size:.9em;width:100%}
th,td{border:1px solid #ccc;padding:.2em .4em;text-align:left;vertical-align:top;overflow-wrap:anywhere}
th{background:#f0f0f0} td.num{text-align:right;font-variant-numeric:tabular-nums}
caption{caption-side:top;text-align:left;font-weight:bold;padding:.2em 0}
.ok{color:#1b5e20;font-weight:bold} .bad{color:#b71c1c;font-weight:bold} .nb{color:#5d4037;font-weight:bold}
tr.fail td{background:#fff1f0} tr.note td{background:#fbf8ef}
table.checks td.name{width:52%} #headline-table td.num{white-space:nowrap} .why{color:#555;font-size:.9em;margin-top:.1em}
details{margin:.3em 0} summary{cursor:pointer;color:#0b57a4}
.figs{display:grid;grid-template-columns:repeat(auto-fill,minmax(370px,1fr));gap:.6em 1em;margin:.6em 0}
figure{margin:0} figure img{width:100%;height:auto;border:1px solid #ddd}
figcaption{color:#333;font-size:.88em;margin-top:.2em}
pre{background:#f6f6f6;padding:.4em;font-size:.82em;white-space:pre-wrap;overflow-wrap:anywhere;margin:.2em 0}
.note{margin:.35em 0} .missing{color:#b71c1c;border:1px dashed #b71c1c;padding:1em}
.lowdpi{color:#b71c1c}
@page{margin:12mm}
@media print{
 body{max-width:none;padding:0;font-size:8.5pt}
 a{color:inherit;text-decoration:none}
 .figs{grid-template-columns:1fr 1fr 1fr}
 figure,tr,.banner{break-inside:avoid}
 h2,h3,caption{break-after:avoid}
 h2{margin-top:1em}
 summary{color:inherit}
}
"""


# ----------------------------------------------------------------------------- JSON
def jsonable(obj, _depth: int = 0):
    """``obj`` made JSON-safe for the record: containers recursively, numbers kept,
    dataclasses/objects as their ``str`` (a Plan prints as its table), long arrays
    summarised."""
    import numpy as np

    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    if isinstance(obj, (np.generic,)):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, np.ndarray):
        if obj.size > _MAX_LIST:
            return f"array shape {obj.shape} dtype {obj.dtype}"
        obj = obj.tolist()
    if isinstance(obj, dict) and _depth < 8:
        return {str(k): jsonable(v, _depth + 1) for k, v in obj.items()}
    if isinstance(obj, (list, tuple, set, frozenset)) and _depth < 8:
        items = list(obj)
        if len(items) > _MAX_LIST:
            return f"{type(obj).__name__} of {len(items)} items"
        return [jsonable(v, _depth + 1) for v in items]
    return str(obj)


def _case_dict(run: CaseRun, root: Path) -> dict:
    r = run.result
    return {"name": run.name, "area": r.area, "title": r.title, "passed": run.passed,
            "seconds": run.seconds, "cpu_seconds": run.cpu_seconds, "error": run.error, "out_dir": _rel(run.out_dir, root),
            "checks": [c.as_dict() for c in r.checks],
            "figures": [{"path": _rel(Path(f.path), root), "caption": f.caption} for f in r.figures],
            "notes": [str(n) for n in r.notes],
            "tables": [_table_dict(t) for t in r.tables], "meta": jsonable(r.meta)}


def _table_dict(table) -> dict:
    caption, header, rows = table
    return {"caption": str(caption), "header": [str(h) for h in header], "rows": jsonable(rows)}


def _rel(path: Path, root: Path) -> str:
    try:
        return str(Path(path).resolve().relative_to(Path(root).resolve()))
    except ValueError:
        return str(path)


def results_dict(run: Run) -> dict:
    """The whole run as plain data (what results.json holds)."""
    failed = run.failed()
    return {"passed": run.passed, "quick": run.quick, "seconds": run.seconds,
            "n_cases": len(run.cases), "n_checks": len(run.counted()), "n_failed": len(failed),
            "n_notes": len(run.notes()),
            "failed": [{"case": c.name, "check": k.name} for c, k in failed],
            "environment": jsonable(run.environment),
            "cases": [_case_dict(c, run.out_dir) for c in run.cases]}


def _float(x) -> float:
    return math.nan if x is None else float(x)


def _check_from(d: dict) -> Check:
    return Check(d["name"], _float(d["value"]), _float(d["reference"]), d["source"],
                 _float(d["tolerance"]), d["kind"], d["why"], d.get("unit", ""), d.get("sweep", ""),
                 _float(d.get("at")), d.get("axis", ""), d.get("headline", ""))


def _case_from(d: dict, root: Path) -> CaseRun:
    figures = [Figure(str(root / f["path"]), f["caption"]) for f in d["figures"]]
    tables = [(t["caption"], t["header"], t["rows"]) for t in d["tables"]]
    result = CaseResult(d["area"], d["title"], [_check_from(c) for c in d["checks"]],
                        figures, list(d["notes"]), tables, dict(d["meta"]))
    return CaseRun(d["name"], result, float(d["seconds"]), root / d["out_dir"], d.get("error"),
                   _float(d.get("cpu_seconds")))


def read_results(path) -> Run:
    """Read a results.json written by :func:`write_report` back into a :class:`Run`.

    Non-finite numbers were written as ``null`` and come back as NaN.
    """
    path = Path(path)
    d = json.loads(path.read_text(encoding="utf-8"))
    root = path.parent
    return Run(tuple(_case_from(c, root) for c in d["cases"]), bool(d["quick"]), root,
               float(d["seconds"]), d["environment"])


def write_report(run: Run) -> tuple[Path, Path]:
    """Write ``report.html`` and ``results.json`` into ``run.out_dir`` atomically.

    Both files are rendered in memory first, so an exception leaves no partial
    (or stale-and-new mixed) file. Returns (html path, json path).
    """
    out = Path(run.out_dir)
    data, page = results_dict(run), render_html(run)
    json_path = atomic_write_json(out / RESULTS_NAME, data)
    html_path = atomic_write_text(out / REPORT_NAME, page)
    for path in (json_path, html_path):
        _readable(path)
    return html_path, json_path


def _readable(path: Path) -> None:
    """Give the file the usual umask permissions (mkstemp's temporary files are 0600,
    which would keep a shared report from colleagues and web servers)."""
    umask = os.umask(0o022)
    os.umask(umask)
    os.chmod(path, 0o666 & ~umask)


# ----------------------------------------------------------------------------- HTML
def _e(text) -> str:
    return html.escape(str(text), quote=True)


def _slug(text: str) -> str:
    return re.sub(r"[^a-z0-9]+", "-", str(text).lower()).strip("-") or "x"


def _fmt(x, digits: int = 6) -> str:
    if hasattr(x, "dtype") and hasattr(x, "item") and getattr(x, "ndim", 1) == 0:
        x = x.item()  # numpy scalar
    if x is None:
        return "—"
    if isinstance(x, float):
        return "—" if math.isnan(x) else f"{x:.{digits}g}"
    return str(x)


def _with_unit(x, unit: str) -> str:
    text = _fmt(x)
    return f"{text} {unit}" if unit and text != "—" else text


def _reference_text(c: Check) -> str:
    sign = {"max": "≤ ", "min": "≥ "}.get(c.kind, "")
    return sign + _with_unit(c.reference, c.unit)


def _tolerance_text(c: Check) -> str:
    if c.is_note:
        return "none (not a check)"
    if c.kind == "abs":
        return "± " + _with_unit(c.tolerance, c.unit)
    if c.kind == "rel":
        return f"± {_fmt(c.tolerance, 3)} (relative)"
    word = "upper" if c.kind == "max" else "lower"
    slack = f", slack {_with_unit(c.tolerance, c.unit)}" if c.tolerance else ""
    return f"{word} bound{slack}"


def _error_text(c: Check) -> str:
    if c.kind == "abs":
        return _with_unit(c.error, c.unit)
    if c.kind == "rel":
        return _fmt(c.error, 3)
    return "—"


def _verdict(passed: bool) -> str:
    return '<span class="ok">PASS</span>' if passed else '<span class="bad">FAIL</span>'


def _row_class(c: Check) -> str:
    return "note" if c.is_note else ("pass" if c.passed else "fail")


def _result_cell(c: Check) -> str:
    return '<span class="nb">NOTE</span>' if c.is_note else _verdict(c.passed)


def _why_html(source: str, why: str, note: bool = False) -> str:
    label = "Why it is a note, not a check:" if note else "Why this tolerance:"
    ref = f"<b>Reference:</b> {_e(source)} · " if source else ""
    return f'<div class="why">{ref}<b>{label}</b> {_e(why)}</div>'


def _check_anchor(run: CaseRun, index: int) -> str:
    return f"check-{_slug(run.name)}-{index}"


def _check_row(run: CaseRun, index: int, chk: Check) -> str:
    cells = (f'<td class="name">{_e(chk.name)}{_why_html(chk.source, chk.why, chk.is_note)}</td>'
             f'<td class="num">{_e(_with_unit(chk.value, chk.unit))}</td>'
             f'<td class="num">{_e(_reference_text(chk))}</td><td class="num">{_e(_tolerance_text(chk))}</td>'
             f'<td class="num">{_e(_error_text(chk))}</td><td>{_result_cell(chk)}</td>')
    return f'<tr class="check {_row_class(chk)}" id="{_check_anchor(run, index)}">{cells}</tr>'


_HEAD = ("Check (reference and why)", "Value", "Reference", "Tolerance", "Error", "Result")


def _thead(head) -> str:
    return "<thead><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr></thead>"


def _groups(checks) -> list:
    """Checks of one case in order, a sweep's points gathered at its first point:
    a list of ``("check", index, Check)`` and ``("sweep", name, [(index, Check), ...])``."""
    out, sweeps = [], {}
    for i, c in enumerate(checks):
        if c.sweep:
            if c.sweep not in sweeps:
                sweeps[c.sweep] = []
                out.append(("sweep", c.sweep, sweeps[c.sweep]))
            sweeps[c.sweep].append((i, c))
        else:
            out.append(("check", i, c))
    return out


def _worst(points) -> Check:
    """The point that used most of its tolerance (a failed one first)."""
    def key(item):
        used = item[1].used
        return (not item[1].passed, -1.0 if math.isnan(used) else used)
    return max(points, key=key)[1]


def _span(points) -> str:
    ats = [c.at for _, c in points if math.isfinite(c.at)]
    if not ats:
        return ""
    return f"{_fmt(min(ats), 3)} to {_fmt(max(ats), 3)}"


def _sweep_rows(run: CaseRun, name: str, points, figure_number: int) -> str:
    w = _worst(points)
    n_pass = sum(c.passed for _, c in points)
    axis = points[0][1].axis
    sources = list(dict.fromkeys(c.source for _, c in points))
    whys = list(dict.fromkeys(c.why for _, c in points))
    label = (f"{name} — sweep of {len(points)} points over {axis} {_span(points)} (Figure {figure_number}); "
             f"shown: the point that used most of its tolerance, at {axis} = {_fmt(w.at, 4)}")
    verdict = (f'{_verdict(n_pass == len(points))} {n_pass}/{len(points)}')
    cells = (f'<td class="name">{_e(label)}{_why_html(" | ".join(sources), " | ".join(whys))}</td>'
             f'<td class="num">{_e(_with_unit(w.value, w.unit))}</td>'
             f'<td class="num">{_e(_reference_text(w))}</td><td class="num">{_e(_tolerance_text(w))}</td>'
             f'<td class="num">{_e(_error_text(w))}</td><td>{verdict}</td>')
    cls = "pass" if n_pass == len(points) else "fail"
    inner = "".join(
        f'<tr class="check {_row_class(c)}" id="{_check_anchor(run, i)}"><td class="num">{_e(_fmt(c.at, 5))}</td>'
        f'<td>{_e(c.name)}</td><td class="num">{_e(_with_unit(c.value, c.unit))}</td>'
        f'<td class="num">{_e(_reference_text(c))}</td><td class="num">{_e(_tolerance_text(c))}</td>'
        f'<td class="num">{_e(_error_text(c))}</td><td>{_result_cell(c)}</td></tr>' for i, c in points)
    table = (f'<table class="points">{_thead((axis, "Point", "Value", "Reference", "Tolerance", "Error", "Result"))}'
             f"<tbody>{inner}</tbody></table>")
    return (f'<tr class="sweep {cls}">{cells}</tr><tr class="sweep-points"><td colspan="6">'
            f"<details><summary>All {len(points)} points of this sweep</summary>{table}</details></td></tr>")


def _checks_table(run: CaseRun, first_figure: int) -> tuple[str, list]:
    """The case's checks, each once, sweeps as one row; returns (html, sweep figures)."""
    rows, figures, number = [], [], first_figure
    groups = _groups(run.result.checks)
    for kind, key, item in groups:
        if kind == "check" and not item.is_note:
            rows.append(_check_row(run, key, item))
        elif kind == "sweep":
            rows.append(_sweep_rows(run, key, item, number))
            figures.append((key, item))
            number += 1
    notes = [_check_row(run, key, item) for kind, key, item in groups if kind == "check" and item.is_note]
    body = "".join(rows) or f'<tr><td colspan="{len(_HEAD)}">No checks.</td></tr>'
    out = f'<table class="checks">{_thead(_HEAD)}<tbody>{body}</tbody></table>'
    if notes:
        out += (f'<table class="checks notes"><caption>Regression notes: numbers that hold by construction, '
                f"recorded so a change shows; not checks, not counted as passes</caption>{_thead(_HEAD)}"
                f"<tbody>{''.join(notes)}</tbody></table>")
    return out, figures


# --------------------------------------------------------------------------- figures
def png_info(data: bytes) -> tuple:
    """(width px, height px, dpi or None) of PNG bytes (IHDR and the pHYs chunk)."""
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        return None, None, None
    width, height = struct.unpack(">II", data[16:24])
    dpi, pos = None, 8
    while pos + 8 <= len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"pHYs" and length == 9:
            px, _, unit = struct.unpack(">IIB", data[pos + 8:pos + 17])
            dpi = round(px * 0.0254) if unit == 1 else None
            break
        if kind in (b"IDAT", b"IEND"):
            break
        pos += 12 + length
    return width, height, dpi


def _data_uri(data: bytes, mime: str = "image/png") -> str:
    return f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"


def _figure_html(fig: Figure, number: int) -> str:
    path = Path(fig.path)
    try:
        data = path.read_bytes()
    except OSError:
        caption = f"<figcaption><b>Figure {number}.</b> {_e(fig.caption)}</figcaption>"
        return f'<figure><div class="missing">Figure file missing: {_e(path.name)}</div>{caption}</figure>'
    mime = mimetypes.guess_type(path.name)[0] or "image/png"
    _, _, dpi = png_info(data)
    low = (f' <span class="lowdpi">(saved at {dpi} dpi, below the report\'s {FIGURE_DPI})</span>'
           if dpi is not None and dpi < FIGURE_DPI else "")
    caption = f"<figcaption><b>Figure {number}.</b> {_e(fig.caption)}{low}</figcaption>"
    return f'<figure><img src="{_data_uri(data, mime)}" alt="{_e(fig.caption)}">{caption}</figure>'


def _sweep_png(name: str, points) -> bytes:
    """Value (markers: passed filled, failed crosses) and reference (line) against the
    swept parameter, the tolerance dashed; log axes where the numbers span decades."""
    from matplotlib.figure import Figure as MplFigure

    checks = sorted((c for _, c in points), key=lambda c: c.at)
    x = [c.at for c in checks]
    value = [c.value for c in checks]
    ref = [c.reference for c in checks]
    lo, hi = [], []
    for c in checks:
        if c.kind == "abs":
            lo.append(c.reference - c.tolerance), hi.append(c.reference + c.tolerance)
        elif c.kind == "rel":
            lo.append(c.reference - c.tolerance * abs(c.reference)), hi.append(c.reference + c.tolerance * abs(c.reference))
        elif c.kind == "max":
            lo.append(math.nan), hi.append(c.reference + c.tolerance)
        else:
            lo.append(c.reference - c.tolerance), hi.append(math.nan)
    fig = MplFigure(figsize=(5.0, 2.7), layout="constrained")
    ax = fig.add_subplot()
    errors_only = all(c.kind in ("abs", "max") and c.reference == 0 for c in checks)
    if not errors_only:
        ax.plot(x, ref, "k-", lw=1, label="reference")
    ax.plot(x, hi, "--", color="0.45", lw=0.9, label="tolerance" if c.kind in ("abs", "rel") else "bound")
    if any(math.isfinite(v) for v in lo) and not errors_only:
        ax.plot(x, lo, "--", color="0.45", lw=0.9)
    ok = [(a, v) for a, v, c in zip(x, value, checks) if c.passed]
    bad = [(a, v) for a, v, c in zip(x, value, checks) if not c.passed]
    if ok:
        ax.plot(*zip(*ok), "o", color="C0", ms=4, label="computed (passed)")
    if bad:
        ax.plot(*zip(*bad), "x", color="C3", ms=7, mew=2, label="computed (failed)")
    finite_x = [a for a in x if math.isfinite(a)]
    if finite_x and min(finite_x) > 0 and max(finite_x) / min(finite_x) >= 20:
        ax.set_xscale("log")
    ys = [v for v in value + ref + hi + lo if math.isfinite(v)]
    if ys and min(ys) > 0 and max(ys) / min(ys) >= 50:
        ax.set_yscale("log")
    unit = checks[0].unit
    ax.set_xlabel(checks[0].axis or "parameter")
    ax.set_ylabel(f"value [{unit}]" if unit else "value")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=FIGURE_DPI)
    return buf.getvalue()


def _sweep_figure_html(name: str, points, number: int) -> str:
    n_pass = sum(c.passed for _, c in points)
    caption = (f"<figcaption><b>Figure {number}.</b> Sweep: {_e(name)}. Computed value (points) against "
               f"{_e(points[0][1].axis)}, the reference (line) and the tolerance (dashed); "
               f"{n_pass} of {len(points)} points within tolerance.</figcaption>")
    try:
        uri = _data_uri(_sweep_png(name, points))
    except Exception as exc:  # noqa: BLE001 - a plotting failure must not lose the report
        return f'<figure><div class="missing">Sweep figure failed: {_e(exc)}</div>{caption}</figure>'
    return f'<figure><img src="{uri}" alt="Sweep: {_e(name)}">{caption}</figure>'


# ---------------------------------------------------------------------------- tables
def _table_html(table) -> str:
    caption, header, rows = table
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    return (f"<details><summary>Data: {_e(caption)} ({len(rows)} rows)</summary><table><caption>{_e(caption)}"
            f"</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></details>")


def _cell(value) -> str:
    text = _fmt(value, 5)
    numeric = isinstance(value, numbers.Number) and not isinstance(value, bool)
    return f'<td class="num">{_e(text)}</td>' if numeric else f"<td>{_e(text)}</td>"


def _note_html(note) -> str:
    text = str(note)
    if "\n" in text.strip():
        first = text.strip().splitlines()[-1][:120]
        return f"<details><summary>Record: {_e(first)}</summary><pre>{_e(text)}</pre></details>"
    if text.startswith("Warnings raised while running"):
        return f"<details><summary>Warnings raised while running</summary><p class=\"note\">{_e(text)}</p></details>"
    return f'<p class="note">{_e(text)}</p>'


def _case_html(run: CaseRun, first_figure: int) -> tuple[str, int]:
    r = run.result
    counted, notes = r.counted(), len(r.checks) - len(r.counted())
    failed = sum(not c.passed for c in counted)
    parts = [f'<section id="case-{_e(run.name)}"><h3>{_e(r.title)} — {_verdict(run.passed)}</h3>',
             f'<p class="sub">case <code>{_e(run.name)}</code>: {len(counted)} checks, {failed} failed'
             + (f", {notes} regression notes" if notes else "")
             + f", {len(r.figures)} figures, {run.seconds:.1f} s wall ({run.cpu_seconds:.1f} s CPU)</p>"]
    number = first_figure + len(r.figures)
    table, sweeps = _checks_table(run, number)
    parts.append(table)
    figs = [_figure_html(fig, first_figure + i) for i, fig in enumerate(r.figures)]
    figs += [_sweep_figure_html(name, points, number + i) for i, (name, points) in enumerate(sweeps)]
    if figs:
        parts.append(f'<div class="figs">{"".join(figs)}</div>')
    parts += [_note_html(n) for n in r.notes]
    parts += [_table_html(t) for t in r.tables]
    parts.append("</section>")
    return "".join(parts), number + len(sweeps)


def _areas(run: Run) -> dict:
    areas: dict = {}
    for case in run.cases:
        areas.setdefault(case.result.area, []).append(case)
    return areas


def _area_sections(run: Run) -> str:
    parts, number = [], 1
    for area, runs in _areas(run).items():
        parts.append(f'<h2 id="area-{_slug(area)}">{_e(area)}</h2>')
        for case in runs:
            text, number = _case_html(case, number)
            parts.append(text)
    return "".join(parts)


# ---------------------------------------------------------------------- environment
def _compact(value, indent: str = "") -> str:
    """Readable text for a recorded value: {value, unit} pairs as "v unit", dicts as
    "key: value" lines, short lists on one line."""
    if isinstance(value, dict) and set(value) == {"value", "unit"}:
        return f"{_fmt(value['value'])} {value['unit']}".strip()
    if isinstance(value, dict):
        return "\n".join(_compact_item(k, v, indent) for k, v in value.items())
    if isinstance(value, list):
        return "[" + ", ".join(_compact(v) for v in value) + "]"
    return _fmt(value)


def _compact_item(key, value, indent: str) -> str:
    nested = isinstance(value, dict) and value and set(value) != {"value", "unit"}
    if nested:
        return f"{indent}{key}:\n" + _compact(value, indent + "  ")
    return f"{indent}{key}: {_compact(value, indent + '  ')}"


def _value_html(value) -> str:
    text = _compact(jsonable(value))
    return f"<pre>{_e(text)}</pre>" if "\n" in text else _e(text)


def _kv_table(items, caption: str, table_id: str, head=("Item", "Value")) -> str:
    rows = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in key) + f"<td>{_value_html(v)}</td></tr>"
                   for key, v in items)
    if not rows:
        rows = f'<tr><td colspan="{len(head)}">Nothing recorded.</td></tr>'
    header = "".join(f"<th>{_e(h)}</th>" for h in head)
    return (f'<table id="{_e(table_id)}"><caption>{_e(caption)}</caption><thead><tr>{header}</tr>'
            f"</thead><tbody>{rows}</tbody></table>")


def _cases_table(run: Run) -> str:
    head = ["Area", "Case", "Checks", "Failed", "Notes", "Figures", "Wall time [s]", "CPU time [s]", "Result"]
    rows = "".join(
        f'<tr class="{"pass" if c.passed else "fail"}"><td>{_e(c.result.area)}</td>'
        f'<td><a href="#case-{_e(c.name)}">{_e(c.name)}</a></td>'
        f'<td class="num">{len(c.result.counted())}</td>'
        f'<td class="num">{sum(not k.passed for k in c.result.checks)}</td>'
        f'<td class="num">{len(c.result.checks) - len(c.result.counted())}</td>'
        f'<td class="num">{len(c.result.figures)}</td><td class="num">{c.seconds:.1f}</td>'
        f'<td class="num">{_fmt(c.cpu_seconds, 3)}</td><td>{_verdict(c.passed)}</td></tr>' for c in run.cases)
    return (f'<table id="cases-table"><caption>Cases run ({"quick" if run.quick else "full"} mode)</caption>'
            f"{_thead(head)}<tbody>{rows}</tbody></table>")


def _environment_html(run: Run) -> str:
    env = [((k,), v) for k, v in run.environment.items()]
    env.append((("total run time [s]",), f"{run.seconds:.1f}"))
    meta = [((c.name, k), v) for c in run.cases for k, v in jsonable(c.result.meta).items()]
    return ('<h2 id="environment">Environment and run record</h2>' + _cases_table(run)
            + _kv_table(env, "Environment of this run", "environment-table")
            + f"<details><summary>Seeds, plans and parameters recorded by each case ({len(meta)} items)</summary>"
            + _kv_table(meta, "Seeds, plans and parameters recorded by each case (CaseResult.meta)",
                        "run-record", head=("Case", "Item", "Value")) + "</details>")


# -------------------------------------------------------------------------- summary
def _banner(run: Run) -> str:
    n, failed, notes = len(run.counted()), run.failed(), len(run.notes())
    extra = f"; {notes} regression notes (not counted)" if notes else ""
    if not failed:
        return (f'<div class="banner pass" id="verdict">PASS — all {n} checks in '
                f'{len(run.cases)} cases passed{extra}</div>')
    items = "".join(f'<li><a href="#case-{_e(c.name)}">{_e(c.name)}</a>: {_e(k.name)}</li>'
                    for c, k in failed[:_MAX_FAILED_LISTED])
    if len(failed) > _MAX_FAILED_LISTED:
        items += f"<li>and {len(failed) - _MAX_FAILED_LISTED} more, marked FAIL in their sections</li>"
    return (f'<div class="banner fail" id="verdict">FAIL — {len(failed)} of {n} checks failed{extra}'
            f'<ul>{items}</ul></div>')


def _areas_table(run: Run) -> str:
    rows = []
    for area, runs in _areas(run).items():
        checks = [k for c in runs for k in c.result.checks]
        counted = [k for k in checks if not k.is_note]
        failed = sum(not k.passed for k in counted)
        ok = all(c.passed for c in runs)
        rows.append(f'<tr class="{"pass" if ok else "fail"}"><td><a href="#area-{_slug(area)}">{_e(area)}</a></td>'
                    f'<td class="num">{len(runs)}</td><td class="num">{len(counted)}</td>'
                    f'<td class="num">{failed}</td><td class="num">{len(checks) - len(counted)}</td>'
                    f'<td class="num">{sum(len(c.result.figures) for c in runs)}</td><td>{_verdict(ok)}</td></tr>')
    return (f'<table id="areas-table"><caption>Areas</caption>'
            f'{_thead(("Area", "Cases", "Checks", "Failed", "Notes", "Figures", "Result"))}'
            f"<tbody>{''.join(rows)}</tbody></table>")


def _headline_table(run: Run) -> str:
    rows = []
    for case in run.cases:
        for i, k in enumerate(case.result.checks):
            if k.headline:
                rows.append(f'<tr class="{_row_class(k)}"><td><a href="#{_check_anchor(case, i)}">{_e(k.headline)}</a>'
                            f'</td><td class="num">{_e(_with_unit(k.value, k.unit))}</td>'
                            f'<td class="num">{_e(_with_unit(k.reference, k.unit))}</td><td>{_result_cell(k)}</td></tr>')
    if not rows:
        rows = ['<tr><td colspan="4">No headline numbers in this run.</td></tr>']
    return (f'<table id="headline-table"><caption>Headline numbers (README) against independent references</caption>'
            f'{_thead(("Quantity", "Computed", "Independent", "Result"))}<tbody>{"".join(rows)}</tbody></table>')


def _summary(run: Run) -> str:
    return (f'<section id="summary">{_banner(run)}<div class="summary-grid">'
            f"<div>{_areas_table(run)}</div><div>{_headline_table(run)}</div></div>"
            f'<p class="sub">Each check appears once, in its area below, with its reference, tolerance and why; '
            f'a sweep is one row and a figure. <a href="#environment">Environment and run record</a>.</p></section>')


def _header(run: Run) -> str:
    env = run.environment
    mode = "quick" if run.quick else "full"
    line = (f"lightsail-optics {env.get('version', '?')} · git {env.get('git_revision') or 'unknown'}"
            f" · {env.get('created_utc', '')} · {mode} mode · {len(run.cases)} cases · "
            f"{run.seconds:.1f} s · CPU {env.get('cpu_model', '?')}")
    return f"<h1>lightsail-optics validation report</h1><p class=\"sub\">{_e(line)}</p>"


def render_html(run: Run) -> str:
    """The report page as one self-contained HTML string (no scripts, no links out)."""
    title = "lightsail-optics validation — " + ("PASS" if run.passed else "FAIL")
    body = _header(run) + _summary(run) + _area_sections(run) + _environment_html(run)
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>{body}</body></html>\n")
