"""MkDocs hooks: the table of pcslab's flat API (``pcslab._EXPORTS``) on the API index page,
generated at build time so that it cannot fall behind the package."""

from __future__ import annotations

import ast
from pathlib import Path

MARKER = "<!-- pcslab-exports -->"


def _exports() -> dict[str, list[str]]:
    """``_EXPORTS`` read from the source (not imported: the build needs no pcslab install)."""
    source = Path(__file__).parents[2] / "src" / "pcslab" / "__init__.py"
    for node in ast.parse(source.read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "_EXPORTS" for t in node.targets):
            return ast.literal_eval(node.value)
    raise RuntimeError(f"no _EXPORTS in {source}")


def on_page_markdown(markdown: str, page, config, files) -> str:
    if MARKER not in markdown:
        return markdown
    rows = ["| `pl.` name | defined in |", "|---|---|"]
    for module, names in _exports().items():
        for name in names:
            rows.append(f"| [`{name}`][{module}.{name}] | `{module}` |")
    return markdown.replace(MARKER, "\n".join(rows))
