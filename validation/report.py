"""The validation report: one self-contained HTML page and results.json.

The page needs no server, no JavaScript and no network: CSS is inline and every
figure is embedded as a base64 ``data:`` URI. It opens with an overall PASS/FAIL
banner and a summary table of every check (value, reference and its source,
tolerance and why), then one section per area with its cases' notes, tables and
figures, then the environment (versions, git revision, FFT backend, CPU, mode) and
the run record (seeds, plans and parameters each case put in ``CaseResult.meta``).
All text is HTML-escaped. results.json holds the same data machine-readably; a run
can be read back with :func:`read_results`.
"""

import base64
import html
import json
import math
import mimetypes
import numbers
import os
import re
from pathlib import Path

from validation.framework import CaseResult, Check, Figure
from lightsail.output import atomic_write_json, atomic_write_text
from validation.runner import CaseRun, Run

__all__ = ["render_html", "results_dict", "write_report", "read_results", "jsonable",
           "REPORT_NAME", "RESULTS_NAME"]

REPORT_NAME = "report.html"
RESULTS_NAME = "results.json"
_MAX_LIST = 200  # longer arrays in meta are summarised, not dumped

_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,Helvetica,Arial,sans-serif;
 margin:0 auto;max-width:1200px;padding:1em 2em;color:#1b1b1b;line-height:1.4}
h1{margin-bottom:.2em} h2{border-bottom:2px solid #ccc;padding-bottom:.2em;margin-top:2em}
h3{margin-top:1.6em} .sub{color:#555;margin-top:0}
.banner{padding:.8em 1.2em;border-radius:6px;font-size:1.3em;font-weight:bold;margin:1em 0}
.banner.pass{background:#dff3e0;border:2px solid #2e7d32;color:#1b5e20}
.banner.fail{background:#fde2e1;border:2px solid #c62828;color:#8e0000}
.banner ul{font-size:.75em;font-weight:normal;margin:.4em 0 0 0}
table{border-collapse:collapse;margin:.6em 0 1.2em 0;font-size:.9em;width:100%}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:left;vertical-align:top}
th{background:#f0f0f0} td.num{text-align:right;font-variant-numeric:tabular-nums;white-space:nowrap}
tr.detail td{color:#444;font-size:.92em;border-top:none;background:#fafafa}
tr.main td{border-bottom:none}
.ok{color:#1b5e20;font-weight:bold} .bad{color:#b71c1c;font-weight:bold}
tr.failrow td{background:#fff1f0}
caption{caption-side:top;text-align:left;font-weight:bold;padding:.3em 0}
figure{margin:1em 0 2em 0} figure img{max-width:100%;height:auto;border:1px solid #ddd}
figcaption{color:#333;font-size:.92em;margin-top:.3em}
pre{background:#f6f6f6;padding:.5em;overflow-x:auto;font-size:.85em}
.note{margin:.5em 0} .missing{color:#b71c1c;border:1px dashed #b71c1c;padding:1em}
nav ul{columns:2}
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
            "n_cases": len(run.cases), "n_checks": len(run.checks()), "n_failed": len(failed),
            "failed": [{"case": c.name, "check": k.name} for c, k in failed],
            "environment": jsonable(run.environment),
            "cases": [_case_dict(c, run.out_dir) for c in run.cases]}


def _float(x) -> float:
    return math.nan if x is None else float(x)


def _check_from(d: dict) -> Check:
    return Check(d["name"], _float(d["value"]), _float(d["reference"]), d["source"],
                 _float(d["tolerance"]), d["kind"], d["why"], d.get("unit", ""))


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


def _check_rows(run: CaseRun, chk: Check, with_case: bool) -> str:
    cls = "main" if chk.passed else "main failrow"
    lead = (f"<td>{_e(run.result.area)}</td><td><a href=\"#case-{_e(run.name)}\">{_e(run.name)}</a></td>"
            if with_case else "")
    cells = (f"{lead}<td>{_e(chk.name)}</td><td class=\"num\">{_e(_with_unit(chk.value, chk.unit))}</td>"
             f"<td class=\"num\">{_e(_reference_text(chk))}</td><td class=\"num\">{_e(_tolerance_text(chk))}</td>"
             f"<td class=\"num\">{_e(_error_text(chk))}</td><td>{_verdict(chk.passed)}</td>")
    span = 8 if with_case else 6
    detail = (f"<tr class=\"detail\"><td colspan=\"{span}\"><b>Reference:</b> {_e(chk.source)}"
              f" &nbsp; <b>Why this tolerance:</b> {_e(chk.why)}</td></tr>")
    return f"<tr class=\"{cls}\">{cells}</tr>{detail}"


def _checks_table(pairs, with_case: bool, caption: str, table_id: str = "") -> str:
    head = ["Area", "Case"] if with_case else []
    head += ["Check", "Value", "Reference", "Tolerance", "Error", "Result"]
    ident = f' id="{_e(table_id)}"' if table_id else ""
    rows = "".join(_check_rows(r, c, with_case) for r, c in pairs)
    if not rows:
        rows = f'<tr><td colspan="{len(head)}">No checks.</td></tr>'
    header = "".join(f"<th>{_e(h)}</th>" for h in head)
    return f"<table{ident}><caption>{_e(caption)}</caption><thead><tr>{header}</tr></thead><tbody>{rows}</tbody></table>"


def _banner(run: Run) -> str:
    n, failed = len(run.checks()), run.failed()
    if not failed:
        return (f'<div class="banner pass" id="verdict">PASS — all {n} checks in '
                f'{len(run.cases)} cases passed</div>')
    items = "".join(f'<li><a href="#case-{_e(c.name)}">{_e(c.name)}</a>: {_e(k.name)}</li>'
                    for c, k in failed)
    return (f'<div class="banner fail" id="verdict">FAIL — {len(failed)} of {n} checks failed'
            f'<ul>{items}</ul></div>')


def _figure_html(fig: Figure, number: int) -> str:
    path = Path(fig.path)
    caption = f"<figcaption><b>Figure {number}.</b> {_e(fig.caption)}</figcaption>"
    try:
        data = path.read_bytes()
    except OSError:
        return f'<figure><div class="missing">Figure file missing: {_e(path.name)}</div>{caption}</figure>'
    mime = mimetypes.guess_type(path.name)[0] or "image/png"
    uri = f"data:{mime};base64,{base64.b64encode(data).decode('ascii')}"
    return f'<figure><img src="{uri}" alt="{_e(fig.caption)}">{caption}</figure>'


def _table_html(table) -> str:
    caption, header, rows = table
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(_cell(v) for v in row) + "</tr>" for row in rows)
    return f"<table><caption>{_e(caption)}</caption><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _cell(value) -> str:
    text = _fmt(value, 5)
    numeric = isinstance(value, numbers.Number) and not isinstance(value, bool)
    return f'<td class="num">{_e(text)}</td>' if numeric else f"<td>{_e(text)}</td>"


def _note_html(note) -> str:
    text = str(note)
    return f"<pre>{_e(text)}</pre>" if "\n" in text.strip() else f'<p class="note">{_e(text)}</p>'


def _case_html(run: CaseRun, first_figure: int) -> tuple[str, int]:
    r = run.result
    parts = [f'<section id="case-{_e(run.name)}"><h3>{_e(r.title)} — {_verdict(run.passed)}</h3>',
             f'<p class="sub">case <code>{_e(run.name)}</code>, {len(r.checks)} checks, '
             f'{len(r.figures)} figures, {run.seconds:.1f} s wall ({run.cpu_seconds:.1f} s CPU)</p>']
    parts += [_note_html(n) for n in r.notes]
    parts.append(_checks_table([(run, c) for c in r.checks], False, f"Checks of {r.title}"))
    parts += [_table_html(t) for t in r.tables]
    for i, fig in enumerate(r.figures):
        parts.append(_figure_html(fig, first_figure + i))
    parts.append("</section>")
    return "".join(parts), first_figure + len(r.figures)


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


def _environment_html(run: Run) -> str:
    env = [((k,), v) for k, v in run.environment.items()]
    env.append((("total run time [s]",), f"{run.seconds:.1f}"))
    meta = [((c.name, k), v) for c in run.cases for k, v in jsonable(c.result.meta).items()]
    return ('<h2 id="environment">Environment and run record</h2>'
            + _kv_table(env, "Environment of this run", "environment-table")
            + _kv_table(meta, "Seeds, plans and parameters recorded by each case (CaseResult.meta)",
                        "run-record", head=("Case", "Item", "Value")))


def _cases_table(run: Run) -> str:
    head = ["Area", "Case", "Title", "Checks", "Failed", "Figures", "Wall time [s]", "CPU time [s]", "Result"]
    rows = "".join(
        f'<tr class="{"" if c.passed else "failrow"}"><td>{_e(c.result.area)}</td>'
        f'<td><a href="#case-{_e(c.name)}">{_e(c.name)}</a></td><td>{_e(c.result.title)}</td>'
        f'<td class="num">{len(c.result.checks)}</td>'
        f'<td class="num">{sum(not k.passed for k in c.result.checks)}</td>'
        f'<td class="num">{len(c.result.figures)}</td><td class="num">{c.seconds:.1f}</td>'
        f'<td class="num">{_fmt(c.cpu_seconds, 3)}</td><td>{_verdict(c.passed)}</td></tr>' for c in run.cases)
    header = "".join(f"<th>{_e(h)}</th>" for h in head)
    return (f'<table id="cases-table"><caption>Cases run ({"quick" if run.quick else "full"} mode)</caption>'
            f"<thead><tr>{header}</tr></thead><tbody>{rows}</tbody></table>")


def _contents(run: Run) -> str:
    items = ['<li><a href="#summary">Summary of all checks</a></li>']
    items += [f'<li><a href="#area-{_slug(a)}">{_e(a)}</a></li>' for a in _areas(run)]
    items.append('<li><a href="#environment">Environment and run record</a></li>')
    return f"<nav><ul>{''.join(items)}</ul></nav>"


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
    body = (_header(run) + _banner(run) + _contents(run) + _cases_table(run)
            + '<h2 id="summary">Summary of all checks</h2>'
            + _checks_table(run.checks(), True, f"All {len(run.checks())} checks; the second line "
                            "of each row gives the reference's source and why the tolerance is what it is",
                            "summary-table")
            + _area_sections(run) + _environment_html(run))
    return (f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
            f'<meta name="viewport" content="width=device-width, initial-scale=1">'
            f"<title>{_e(title)}</title><style>{_CSS}</style></head><body>{body}</body></html>\n")
