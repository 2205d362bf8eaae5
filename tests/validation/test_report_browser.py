"""The report opened in a real browser (headless Chromium), as a reviewer would: the
summary fits the first screen (1280 × 800 window), no element is wider than the
window, every check row is there once, every figure has loaded, and the page printed
to PDF on A4 and on Letter stays within a stated number of pages.

The page itself has no JavaScript. The test renders a *copy* of it with a small
probe script appended that, after the load event, measures every <img> (decoded
natural width, rendered size, CSS visibility), the summary, the check rows and every
element's box against the window (every <details> opened), and writes the result into the DOM, which
Chromium's ``--dump-dom`` prints; ``--print-to-pdf`` gives the page count.

Which report is checked:
- always: a synthetic report with real matplotlib figures and a failing check;
- when ``LIGHTSAIL_REPORT`` names a report.html (CI sets it after
  ``lightsail validate --quick``): that report, counted against its results.json;
- ``-m slow``: a fresh ``python -m validation --quick`` run of every case.

Without Chromium the tests skip, saying how to install it.
"""

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from validation import report, runner
from validation.framework import CaseResult, Figure, check_close, sweep

_PROBE = """<script>
window.addEventListener("load", function () {
  // every collapsible detail opened, so that what a reader can expand is measured too
  document.querySelectorAll("details").forEach(function (d) { d.open = true; });
  var root = document.documentElement, vw = root.clientWidth;
  var out = {imgs: [], summary: null, overflow: [], viewport: [vw, window.innerHeight],
             scroll_width: root.scrollWidth, height: root.scrollHeight,
             checks: document.querySelectorAll("tr[id^=check-]").length};
  document.querySelectorAll("img").forEach(function (im) {
    var r = im.getBoundingClientRect(), cs = getComputedStyle(im);
    out.imgs.push({natural: im.naturalWidth, width: r.width, height: r.height,
                   complete: im.complete, visibility: cs.visibility, display: cs.display});
  });
  document.querySelectorAll("body *").forEach(function (el) {
    var r = el.getBoundingClientRect();
    if (r.width > 0 && (r.right > vw + 0.5 || r.left < -0.5))
      out.overflow.push(el.tagName + "." + el.className + " right=" + Math.round(r.right));
  });
  var s = document.getElementById("summary");
  if (s) {
    var r = s.getBoundingClientRect();
    out.summary = {top: r.top + window.scrollY, bottom: r.bottom + window.scrollY, width: r.width,
                   visibility: getComputedStyle(s).visibility,
                   areas: document.querySelectorAll("#areas-table tbody tr").length};
  }
  var p = document.createElement("pre");
  p.id = "lightsail-probe";
  p.textContent = JSON.stringify(out);
  document.body.appendChild(p);
});
</script>"""

#: The first screen: a 1280 × 800 browser window (what Chromium gives the page inside it).
WINDOW = (1280, 800)
#: Printed pages of the synthetic report (2 cases, 4 figures) and of the quick report of
#: every case, on A4 and on US Letter. The quick report of 10 cases (208 checks, 27 sweeps)
#: measured 20 pages on both when this bound was set (45 A4 / 49 Letter before the
#: layout of issue 12); the margin leaves room for one or two more cases.
SYNTHETIC_PAGES, QUICK_PAGES = 3, 24

_INSTALL = ("headless Chromium not found: install it with `apt-get install chromium` "
            "(Debian/Ubuntu; .ci/run does this) to check the report in a real browser")


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome", "chrome"):
        path = shutil.which(name)
        if path:
            return path
    pytest.skip(_INSTALL)


def _flags(profile: Path) -> list:
    return ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--disable-dev-shm-usage", f"--user-data-dir={profile}", "--virtual-time-budget=10000",
            f"--window-size={WINDOW[0]},{WINDOW[1]}"]


def _probe(html_path: Path, tmp_path: Path) -> dict:
    """Render a probe-carrying copy of ``html_path`` and return the probe's measurements."""
    page = html_path.read_text(encoding="utf-8")
    assert "<script" not in page.lower(), "the report itself must not need JavaScript"
    copy = tmp_path / "probe_copy.html"
    copy.write_text(page.replace("</body>", _PROBE + "</body>"), encoding="utf-8")
    cmd = [_chromium(), *_flags(tmp_path / "profile"), "--dump-dom", copy.as_uri()]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    start = out.stdout.find('id="lightsail-probe">')
    assert start >= 0, "probe did not run; DOM tail: " + out.stdout[-500:]
    text = out.stdout[start + len('id="lightsail-probe">'):]
    import html as _html
    return json.loads(_html.unescape(text[: text.index("</pre>")]))


def _assert_visible(probe: dict, n_checks: int, n_figures: int) -> None:
    """Summary on the first screen, nothing wider than the window, every check row
    present once, every figure decoded and laid out."""
    summary = probe["summary"]
    assert summary is not None, "summary (#summary) missing"
    assert summary["visibility"] == "visible" and summary["areas"] >= 1
    assert summary["bottom"] <= probe["viewport"][1], f"summary ends at {summary['bottom']:.0f} px, below the " \
        f"first screen ({probe['viewport'][1]} px)"
    assert not probe["overflow"], f"elements wider than the {probe['viewport'][0]} px window: {probe['overflow'][:5]}"
    assert probe["scroll_width"] <= probe["viewport"][0]
    assert probe["checks"] == n_checks
    assert len(probe["imgs"]) == n_figures
    for i, img in enumerate(probe["imgs"]):
        assert img["complete"] and img["natural"] > 0, f"figure {i + 1} did not decode"
        assert img["width"] > 50 and img["height"] > 50, f"figure {i + 1} rendered at {img}"
        assert img["display"] != "none" and img["visibility"] == "visible"


def _printed_pages(html_path: Path, tmp_path: Path, size: str) -> int:
    """Pages of the report printed to PDF by Chromium on ``size`` paper (A4, letter)."""
    page = html_path.read_text(encoding="utf-8")
    copy = tmp_path / f"print_{size}.html"
    copy.write_text(page.replace("</head>", f"<style>@page{{size:{size}}}</style></head>"), encoding="utf-8")
    pdf = tmp_path / f"print_{size}.pdf"
    cmd = [_chromium(), *_flags(tmp_path / f"profile-{size}"), "--no-pdf-header-footer",
           f"--print-to-pdf={pdf}", copy.as_uri()]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert out.returncode == 0 and pdf.is_file(), out.stderr[-2000:]
    return len(re.findall(rb"/Type\s*/Page[^s]", pdf.read_bytes()))


def _assert_pages(html_path: Path, tmp_path: Path, bound: int) -> None:
    for size in ("A4", "letter"):
        pages = _printed_pages(html_path, tmp_path, size)
        assert 1 <= pages <= bound, f"{pages} printed {size} pages, bound {bound}"


def _synthetic_run(out: Path) -> runner.Run:
    from matplotlib.figure import Figure as MplFigure

    cases = []
    for k, area in enumerate(["Propagation", "Atmosphere"]):
        case_dir = out / f"case{k}"
        case_dir.mkdir(parents=True)
        result = CaseResult(area, f"Synthetic {area}")
        for j in range(2):
            fig = MplFigure(figsize=(5, 3))
            ax = fig.add_subplot()
            ax.loglog([1, 10, 100], [1, 0.1 * (j + 1), 0.01], label="error")
            ax.set_xlabel("N [pixels]")
            ax.set_ylabel("relative error")
            ax.legend()
            fig.savefig(case_dir / f"fig{j}.png", dpi=60)
            result.figures.append(Figure(str(case_dir / f"fig{j}.png"), f"{area} figure {j}"))
        result.checks += [check_close(f"{area} check {i}", 1.0 + 0.3 * (i == 2 and k == 1), 1.0, 0.1,
                                      source="analytic", why="synthetic " + "long reason " * 30) for i in range(3)]
        result.checks += sweep(f"{area} sweep", "N [px]", [(n, check_close(f"{area} at N = {n}", 1e-3 / n, 0, 1e-4,
                                                                           source="s", why="w")) for n in (8, 16, 32)])
        result.tables.append(("a wide table", [f"column {j}" for j in range(30)], [[1.23456789e-10] * 30]))
        result.notes.append("plan:\n" + "x" * 3000)  # one unbreakable long line
        cases.append(runner.CaseRun(f"case{k}", result, 0.1, case_dir))
    return runner.Run(tuple(cases), True, out, 0.2, runner.environment(True))


def test_synthetic_report_summary_and_figures_visible_in_chromium(tmp_path):
    """Chromium decodes and lays out every embedded figure and the summary table."""
    _chromium()
    run = _synthetic_run(tmp_path / "report")
    html_path, _ = report.write_report(run)
    _assert_visible(_probe(html_path, tmp_path), n_checks=12, n_figures=6)  # 4 case figures + 2 sweeps
    _assert_pages(html_path, tmp_path, SYNTHETIC_PAGES)


def test_report_screenshot_is_not_blank(tmp_path):
    """The page renders to pixels (not a white page) without any script."""
    from matplotlib.image import imread

    chromium = _chromium()
    run = _synthetic_run(tmp_path / "report")
    html_path, _ = report.write_report(run)
    shot = tmp_path / "shot.png"
    cmd = [chromium, *_flags(tmp_path / "profile"), f"--screenshot={shot}", html_path.as_uri()]
    out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and shot.is_file(), out.stderr[-2000:]
    pixels = imread(shot)
    assert pixels.shape[:2] == (WINDOW[1], WINDOW[0]) and pixels[..., :3].std() > 0.05


def _check_existing(html_path: Path, tmp_path: Path) -> None:
    data = json.loads((html_path.parent / report.RESULTS_NAME).read_text())
    n_sweeps = sum(len({k["sweep"] for k in c["checks"] if k.get("sweep")}) for c in data["cases"])
    n_figures = sum(len(c["figures"]) for c in data["cases"]) + n_sweeps
    _assert_visible(_probe(html_path, tmp_path), data["n_checks"] + data.get("n_notes", 0), n_figures)
    _assert_pages(html_path, tmp_path, QUICK_PAGES)


@pytest.mark.skipif(not os.environ.get("LIGHTSAIL_REPORT"),
                    reason="set LIGHTSAIL_REPORT=<dir>/report.html to check an existing report")
def test_given_report_summary_and_figures_visible_in_chromium(tmp_path):
    """The report named by LIGHTSAIL_REPORT (CI: the quick run) renders fully."""
    _chromium()
    _check_existing(Path(os.environ["LIGHTSAIL_REPORT"]), tmp_path)


@pytest.mark.slow
def test_quick_report_summary_and_figures_visible_in_chromium(tmp_path):
    """A fresh quick validation run of every case renders fully in Chromium."""
    _chromium()
    out = tmp_path / "quick"
    subprocess.run([sys.executable, "-m", "validation", "--quick", "--out", str(out)],
                   capture_output=True, timeout=600)
    _check_existing(out / report.REPORT_NAME, tmp_path)
