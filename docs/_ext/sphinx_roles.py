"""Griffe extension: the two Sphinx habits of pcslab's docstrings that mkdocstrings does not read.

- Roles (``:class:`~pcslab.fem.linear.LinearSystem```, ``:mod:`.beams```): each becomes an
  optional cross-reference, a link where the target is on the site and the name in code where it
  is not (no warning either way).
- ``#:`` comments above a module constant (``#: nominal strain of the first step``): they become
  the constant's docstring, as Sphinx's autodoc reads them.
"""

from __future__ import annotations

import re

from griffe import AliasResolutionError, BuiltinModuleError, CyclicAliasError, Docstring, Extension

ROLE = re.compile(r":(?:py:)?(?:class|func|mod|meth|attr|data|obj|exc):`(?P<body>[^`]+)`")


def _target(body: str) -> tuple[str, str]:
    """(target, text shown) of a role's body: ``~a.b.C`` shows ``C``, ``Title <a.b>`` shows ``Title``."""
    m = re.fullmatch(r"(?P<title>.+?)\s*<(?P<target>[^>]+)>", body)
    if m:
        return m["target"].strip(), m["title"].strip()
    if body.startswith("~"):
        target = body[1:]
        return target, target.lstrip(".").split(".")[-1]
    return body, body.lstrip(".")


def _absolute(target: str, obj) -> str:
    """A dotted path for ``target`` as seen from ``obj``: relative (``.beams``) and bare names
    (``compression``, ``solve``) are looked up in the object's class, module and package."""
    if target.startswith("pcslab."):
        return target
    name = target.lstrip(".")
    module = obj if obj.is_module else obj.module
    scopes = []
    if obj.is_class:
        scopes.append(obj.path)
    elif obj.parent is not None and obj.parent.is_class:
        scopes.append(obj.parent.path)
    scopes += [module.path, *([module.parent.path] if module.parent is not None else [])]
    for scope in scopes:
        path = f"{scope}.{name}"
        try:
            found = obj.modules_collection[path]
        except (KeyError, AliasResolutionError, CyclicAliasError):  # not there (or an unresolvable import)
            found = None
        if found is not None:
            return found.target_path if found.is_alias else path  # an import: where it is defined
    return f"{scopes[0]}.{name}"


def _objects(obj):
    """``obj`` and every object defined under it (aliases, i.e. imports, skipped)."""
    yield obj
    for member in obj.members.values():
        if not member.is_alias:
            yield from _objects(member)


def _comment_docstring(attribute) -> None:
    """The ``#:`` lines right above ``attribute``'s assignment, as its docstring."""
    try:
        lines = attribute.lines_collection[attribute.filepath]  # the whole file
    except (KeyError, ValueError, BuiltinModuleError):  # no source (built-in or compiled)
        return
    if not attribute.lineno:
        return
    comment, i = [], attribute.lineno - 2
    while i >= 0 and lines[i].strip().startswith("#:"):
        comment.insert(0, lines[i].strip()[2:].strip())
        i -= 1
    if comment:
        attribute.docstring = Docstring(" ".join(comment), lineno=i + 2, parent=attribute)


class SphinxRoles(Extension):
    def on_package(self, *, pkg, **kwargs) -> None:
        """Once the whole package is loaded (so that targets can be looked up), rewrite the roles."""
        for obj in _objects(pkg):
            if obj.is_attribute and obj.docstring is None:
                _comment_docstring(obj)
            if obj.docstring is None or ":`" not in obj.docstring.value:
                continue

            def link(m: re.Match, obj=obj) -> str:
                target, text = _target(m["body"])
                return f'<autoref identifier="{_absolute(target, obj)}" optional><code>{text}</code></autoref>'

            obj.docstring.value = ROLE.sub(link, obj.docstring.value)
