"""The closing lines of a command: where its results are and the files it wrote, as written, and
the warnings beside them."""

from __future__ import annotations

import re
from pathlib import Path

#: a numbered file: prefix, number, extension (``compressed_0012.vtu``)
NUMBERED = re.compile(r"^(?P<prefix>.*?)(?P<number>\d+)(?P<ext>\.[^.]+)$")
#: numbered files with one prefix and extension are listed as a range from this many on
RANGE_FROM = 4


def written_names(out: Path, files) -> list[str]:
    """Names of ``files`` relative to ``out``, each once, in the order written; a folder as
    ``rows/``, a run of numbered files as ``compressed_0000..0012.vtu (13 files)``."""
    out = Path(out)
    names = [_relative(out, Path(f)) + ("/" if Path(f).is_dir() else "") for f in files]
    return _ranges(list(dict.fromkeys(names)))


def results_line(out: Path, files) -> str:
    """``results in OUT/ (a, b, c)``: the files this run wrote (no picture skipped by --no-plot)."""
    return f"results in {out}/ ({', '.join(written_names(out, files))})"


def print_strut_contact_warning(console, summary: dict) -> None:
    """The run's strut contact warning (visible overlap: the penalty too small), if it has one."""
    if summary.get("strut_contact_warning"):
        console.print(f"[bold yellow]strut contact[/]: {summary['strut_contact_warning']}")


def _relative(out: Path, path: Path) -> str:
    try:
        return path.resolve().relative_to(out.resolve()).as_posix()
    except ValueError:  # written elsewhere (an explicit storage path): named in full
        return str(path)


def _ranges(names: list[str]) -> list[str]:
    groups: dict[tuple[str, str], list[str]] = {}
    for name in names:
        m = NUMBERED.match(name)
        if m:
            groups.setdefault((m["prefix"], m["ext"]), []).append(m["number"])
    out, done = [], set()
    for name in names:
        m = NUMBERED.match(name)
        key = (m["prefix"], m["ext"]) if m else None
        if key is None or len(groups[key]) < RANGE_FROM:
            out.append(name)
        elif key not in done:
            done.add(key)
            numbers = groups[key]
            out.append(f"{key[0]}{numbers[0]}..{numbers[-1]}{key[1]} ({len(numbers)} files)")
    return out
