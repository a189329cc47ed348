"""The README's Python example runs as written (on a smaller lattice)."""

import re
from pathlib import Path


def test_readme_python_example(tmp_path, monkeypatch):
    text = (Path(__file__).parents[1] / "README.md").read_text()
    code = re.search(r"```python\n(.*?)```", text, re.DOTALL).group(1)
    code = code.replace("cells=7", "cells=2")
    monkeypatch.chdir(tmp_path)
    exec(compile(code, "README.md", "exec"), {})  # noqa: S102 - the README's own Python example, run as written
    assert (tmp_path / "deformed.vtu").exists()
