"""``report.html``: one self-contained page of a results folder, built from the files in it.

Every run writes it as its last file, and ``pcslab report DIR`` rebuilds it, from the same files:
the command and how to reproduce it (the command line, the seed and the software versions of
``environment.json``), the summary (units in its names), the configuration, every figure of the
folder inline (PNG as data URIs; the k_ce distribution of a cell study drawn as SVG from its
table), the tables (their first rows) and the list of files. It fetches nothing: no scripts,
fonts or styles from elsewhere, so it opens offline and can be mailed. One inline script reports a
figure that does not decode as a console error, so a browser check sees a broken page.
"""

from __future__ import annotations

import base64
import html
import json
import platform
import sys
import time
from pathlib import Path

from pcslab.io.files import atomic_write_bytes, write_json

REPORT_NAME = "report.html"
ENVIRONMENT_NAME = "environment.json"
#: the summary files a command writes, the first found is "the summary"
SUMMARY_NAMES = ("summary.json", "best.json")
#: rows of each table shown in the page (the file has them all)
TABLE_ROWS = 20
#: the packages whose versions decide the numbers
PACKAGES = (
    "pcslab",
    "numpy",
    "scipy",
    "pandas",
    "pydantic",
    "pyamg",
    "pypardiso",
    "cholespy",
    "optuna",
    "meshio",
    "matplotlib",
)

_STYLE = """
body{font-family:system-ui,-apple-system,Segoe UI,Roboto,sans-serif;margin:2em auto;max-width:70em;
color:#222;line-height:1.4;padding:0 1em}
h1{font-size:1.6em;margin-bottom:.2em}h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}
table{border-collapse:collapse;margin:.5em 0;font-size:.9em}td,th{border:1px solid #ddd;padding:.2em .5em;
text-align:left;vertical-align:top}th{background:#f3f3f3}td.num{text-align:right;font-variant-numeric:tabular-nums}
figure{margin:1em 0}figure img,figure svg{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}code,pre{background:#f6f6f6;padding:.1em .3em;border-radius:3px}
pre{padding:.6em;overflow-x:auto}.note{color:#555;font-size:.9em}.bad{color:#b00;font-weight:bold}
"""
_CHECK_FIGURES = """
window.addEventListener("load", function () {
  document.querySelectorAll("img").forEach(function (img) {
    if (!img.complete || img.naturalWidth === 0) { console.error("figure did not load: " + img.alt); }
  });
});
"""


def record_environment(out: Path, argv: list[str] | None = None) -> Path:
    """Write ``environment.json``: the command line, the interpreter, the machine and the versions of
    the packages that decide the numbers (with the seed in the config, what reproduces a run)."""
    from importlib.metadata import PackageNotFoundError, version

    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = version(name)
        except PackageNotFoundError:
            continue
    return write_json(
        Path(out) / ENVIRONMENT_NAME,
        {
            "command_line": ["pcslab", *(sys.argv[1:] if argv is None else argv)],
            "python": platform.python_version(),
            "platform": platform.platform(),
            "machine": platform.machine(),
            "versions": versions,
            "finished": time.strftime("%Y-%m-%d %H:%M:%S %Z"),
        },
    )


def write_report(out: Path) -> Path:
    """Build ``out/report.html`` from the files in ``out`` (atomically); returns its path."""
    out = Path(out)
    page = _page(out)
    return atomic_write_bytes(out / REPORT_NAME, page.encode("utf-8"))


def _page(out: Path) -> str:
    command = _read_text(out / ".pcslab-command") or "pcslab"
    summary_path = next((out / n for n in SUMMARY_NAMES if (out / n).is_file()), None)
    summary = _read_json(summary_path) if summary_path else {}
    environment = _read_json(out / ENVIRONMENT_NAME)
    config = summary.pop("config", None) if isinstance(summary, dict) else None
    config_source = "summary.json" if config is not None else None
    if config is None and (out / "sweep.json").is_file():
        config, config_source = _read_json(out / "sweep.json"), "sweep.json"
    parts = [
        f"<h1>{_e(command)}</h1>",
        (
            f"<p class='note'>Results in <code>{_e(out.resolve())}</code>; this page was built "
            f"{_e(time.strftime('%Y-%m-%d %H:%M'))} from the files there (<code>pcslab report DIR</code> "
            "rebuilds it).</p>"
        ),
    ]
    if isinstance(summary, dict) and summary.get("valid") is False:
        parts.append(f"<p class='bad'>INVALID RESULT: {_e(summary.get('invalid_reason', ''))}</p>")
    parts += _figures(out)
    if summary:
        parts += [
            (
                f"<h2>Summary</h2><p class='note'>From <code>{_e(summary_path.name)}</code>; units are in "
                "the names (um, uN, MPa, Pa, N/m, s).</p>"
            ),
            _mapping_table(summary),
        ]
    if config:
        parts += [
            f"<h2>Configuration</h2><p class='note'>From <code>{_e(config_source)}</code>.</p>",
            _mapping_table(config),
        ]
    parts += _tables(out)
    parts += _reproduce(environment, summary, config)
    parts += _files(out)
    body = "\n".join(parts)
    return (
        f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
        f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
        f"<title>{_e(command)}: {_e(out.name)}</title><style>{_STYLE}</style>"
        f"<script>{_CHECK_FIGURES}</script></head>\n<body>\n{body}\n</body></html>\n"
    )


def _reproduce(environment: dict, summary, config) -> list[str]:
    seed = None
    for source in (summary if isinstance(summary, dict) else {}, config or {}):
        if isinstance(source, dict) and "seed" in source:
            seed = source["seed"]
            break
    parts = ["<h2>Reproduce</h2>"]
    if environment:
        line = " ".join(_shell_quote(a) for a in environment.get("command_line", []))
        parts.append(f"<pre>{_e(line)}</pre>")
        rows = {
            "seed": seed,
            "python": environment.get("python"),
            "platform": environment.get("platform"),
            **{f"{k} version": v for k, v in environment.get("versions", {}).items()},
            "finished": environment.get("finished"),
        }
        parts.append(_mapping_table({k: v for k, v in rows.items() if v is not None}))
    else:
        parts.append(
            f"<p class='note'>No <code>{ENVIRONMENT_NAME}</code> here (a folder written before pcslab "
            f"recorded it): the seed is {_e(seed)}; the versions are not recorded.</p>"
        )
    return parts


def _figures(out: Path) -> list[str]:
    figures = []
    for path in sorted(out.glob("*.png")) + sorted(out.glob("*/*.png")):
        data = base64.b64encode(path.read_bytes()).decode("ascii")
        name = path.relative_to(out).as_posix()
        figures.append(
            f"<figure><img src='data:image/png;base64,{data}' alt='{_e(name)}'>"
            f"<figcaption>{_e(name)}</figcaption></figure>"
        )
    if (out / "cells.csv").is_file():
        svg = _k_ce_distribution(out / "cells.csv")
        if svg:
            figures.append(
                f"<figure>{svg}<figcaption>distribution of the cell-effective stiffness (from "
                "cells.csv)</figcaption></figure>"
            )
    return ["<h2>Figures</h2>", *figures] if figures else []


def _k_ce_distribution(csv: Path) -> str:
    """The histogram of log10 |k_ce| of a cell study's table, as inline SVG (empty if no column)."""
    import io

    import matplotlib
    import numpy as np
    import pandas as pd

    from pcslab.io.plots import _pyplot

    try:
        table = pd.read_csv(csv)
        k = np.abs(table["k_ce_N_per_m"].to_numpy(float)) if "k_ce_N_per_m" in table else np.zeros(0)
    except (ValueError, OSError) as e:  # an empty or foreign table: no figure, the page still written
        return f"<p class='note'>k_ce distribution not drawn: {_e(e)}</p>"
    plt = _pyplot()  # the user's backend kept (a notebook's), Agg otherwise
    k = k[np.isfinite(k) & (k > 0)]
    if not len(k):
        return ""
    fig, ax = plt.subplots(figsize=(6, 3.2))
    ax.hist(np.log10(k), bins=min(40, max(5, len(k) // 10)), color="#4878a8")
    ax.axvline(np.log10(np.median(k)), color="k", ls="--", lw=1, label=f"median |k_ce| {np.median(k):.3g} N/m")
    ax.set_xlabel("log10 |k_ce| (N/m)")
    ax.set_ylabel("cells")
    ax.legend(fontsize=8)
    fig.tight_layout()
    buffer = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": "pcslab"}):  # the same page from the same files
        fig.savefig(buffer, format="svg", metadata={"Date": None})
    plt.close(fig)
    text = buffer.getvalue()
    return text[text.index("<svg") :]  # the element, without the XML prolog and doctype


def _tables(out: Path) -> list[str]:
    import pandas as pd

    parts = []
    for path in sorted(out.glob("*.csv")):
        try:
            table = pd.read_csv(path)
        except (ValueError, OSError) as e:  # an empty or foreign file: named, not shown
            parts.append(f"<h3>{_e(path.name)}</h3><p class='note'>not shown: {_e(e)}</p>")
            continue
        shown = table.head(TABLE_ROWS)
        count = f"all {len(table)} rows" if len(table) <= TABLE_ROWS else f"the first {TABLE_ROWS} of {len(table)} rows"
        parts.append(
            f"<h3>{_e(path.name)}</h3><p class='note'>{count}; the file (and its Parquet twin, where "
            f"written) has them all.</p>"
        )
        parts.append(shown.to_html(index=False, border=0, float_format=lambda v: f"{v:.6g}", na_rep=""))
    return ["<h2>Tables</h2>", *parts] if parts else []


def _files(out: Path) -> list[str]:
    rows = []
    for path in sorted(p for p in out.rglob("*") if p.is_file() and not p.name.startswith(".")):
        name = path.relative_to(out).as_posix()
        if name == REPORT_NAME:
            continue
        hint = " (open in ParaView)" if path.suffix in (".vtu", ".pvd") else ""
        rows.append(f"<tr><td><code>{_e(name)}</code>{hint}</td><td class='num'>{_size(path.stat().st_size)}</td></tr>")
    if not rows:
        return []
    return ["<h2>Files</h2><table><tr><th>file</th><th>size</th></tr>", *rows, "</table>"]


def _mapping_table(mapping: dict) -> str:
    rows = []
    for key, value in mapping.items():
        if isinstance(value, dict) and value:
            cell = _mapping_table(value)
        else:
            cell = _e(_format(value))
        numeric = isinstance(value, (int, float)) and not isinstance(value, bool)
        rows.append(f"<tr><th>{_e(key)}</th><td{' class=num' if numeric else ''}>{cell}</td></tr>")
    return "<table>" + "".join(rows) + "</table>"


def _format(value) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    if isinstance(value, list):
        shown = ", ".join(_format(v) for v in value[:12])
        return f"[{shown}{', ...' if len(value) > 12 else ''}]" + (f" ({len(value)} values)" if len(value) > 12 else "")
    if value is None:
        return "-"
    return str(value)


def _size(n: int) -> str:
    for unit in ("B", "kB", "MB", "GB"):
        if n < 1000 or unit == "GB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.1f} {unit}"
        n /= 1000
    return f"{n} B"


def _shell_quote(word: str) -> str:
    import shlex

    return shlex.quote(str(word))


def _read_json(path: Path) -> dict:
    """The JSON object in ``path``; {} where there is none (missing, unreadable, or not an object)."""
    try:
        value = json.loads(Path(path).read_text())
    except (OSError, ValueError):
        return {}
    return value if isinstance(value, dict) else {}


def _read_text(path: Path) -> str:
    try:
        return Path(path).read_text().strip()
    except OSError:
        return ""


def _e(value) -> str:
    return html.escape(str(value), quote=True)
