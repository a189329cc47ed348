"""Reading what a run shows: figure labels, the closing file list of a command."""

import re


def axis_labels(fig) -> list[str]:
    """The non-empty x, y (and z) axis labels of every axes of ``fig``, colour bars included."""
    out = []
    for ax in fig.axes:
        out += [ax.get_xlabel(), ax.get_ylabel()] + ([ax.get_zlabel()] if hasattr(ax, "get_zlabel") else [])
    return [t for t in out if t]


def printed_files(text: str) -> tuple[str, list[str]]:
    """The folder and file names of a command's closing ``results in DIR/ (a, b, c)`` line (rich
    wraps long lines, so the newlines are dropped first)."""
    report = re.search(r"\nreport: .*/(report\.html) \(with (environment\.json):.*\)\s*$", text)
    if report:  # every run's last line: its report.html and environment.json, written after the results
        text = text[: report.start()]
    flat = text.replace("\n", "")
    m = re.search(r"results in (.*?)/ ?\((.*)\)\s*$", flat)
    assert m, f"no 'results in DIR/ (files)' line in {text!r}"
    return m[1], [name.strip() for name in m[2].split(",")] + ([report[1], report[2]] if report else [])


def files_in(folder) -> list[str]:
    """Names in ``folder``, a subfolder as ``name/``; hidden files (the run's lock) are not results."""
    return sorted(p.name + ("/" if p.is_dir() else "") for p in folder.iterdir() if not p.name.startswith("."))
