"""Packaging: one version, and the files a release carries."""

import re
from importlib.metadata import version
from pathlib import Path

import pcslab

ROOT = Path(__file__).resolve().parents[1]


def test_the_installed_version_is_the_package_version():
    # pyproject.toml reads the version from pcslab.__version__ (its one definition)
    assert version("pcslab") == pcslab.__version__
    assert 'dynamic = ["version"]' in (ROOT / "pyproject.toml").read_text()


def test_the_citation_and_changelog_name_the_version():
    citation = (ROOT / "CITATION.cff").read_text()
    assert re.search(rf"^version: {re.escape(pcslab.__version__)}$", citation, re.MULTILINE)
    assert f"## [{pcslab.__version__}]" in (ROOT / "CHANGELOG.md").read_text()
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
