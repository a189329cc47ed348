"""MkDocs hooks: the table of pcslab's flat API (``pcslab._EXPORTS``) on the API index page,
generated at build time so that it cannot fall behind the package; links between pages inside
the tutorial notebooks made to work on the site."""

from __future__ import annotations

import ast
import logging
import posixpath
import re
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


# Links between pages inside a notebook (``[Conventions](../conventions.md)``) are left as written
# by the notebook renderer; they work in Jupyter but not on the site. Point them at the pages'
# URLs, and warn (which fails a strict build) where the target is not a page of the site.
LINK = re.compile(r'href="(?P<target>[^":#?]+\.(?:md|ipynb))(?P<anchor>#[^"]*)?"')
log = logging.getLogger("mkdocs.hooks.notebook_links")


def on_page_content(html: str, page, config, files) -> str:
    if not page.file.src_uri.endswith(".ipynb"):
        return html

    def fix(m: re.Match) -> str:
        source = posixpath.normpath(posixpath.join(posixpath.dirname(page.file.src_uri), m["target"]))
        target = files.get_file_from_path(source)
        if target is None:
            log.warning("%s links to %r, which is not a page of the site", page.file.src_uri, m["target"])
            return m[0]
        return f'href="{target.url_relative_to(page.file)}{m["anchor"] or ""}"'

    return LINK.sub(fix, html)
