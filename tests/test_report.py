"""report.html: one self-contained page per run, rebuilt by ``pcslab report DIR``, and what a
browser makes of it.

The browser check runs headless Chromium where it is installed and skips otherwise, except under
``PCSLAB_REQUIRE_BROWSER=1`` (CI installs it): then a missing browser fails.
"""

import os
import re
import shutil
import subprocess

import pytest

from pcslab.cli.main import main

REQUIRED = os.environ.get("PCSLAB_REQUIRE_BROWSER") == "1"


@pytest.fixture(scope="module")
def cells_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "cells"
    code = main(
        [
            "cells",
            "--cells",
            "2",
            "--cell-count",
            "12",
            "--cell-space-radius-um",
            "100",
            "--seed",
            "3",
            "--out",
            str(out),
        ]
    )
    assert code == 0
    return out


def _page(out) -> str:
    return (out / "report.html").read_text()


def test_every_run_writes_a_self_contained_report(cells_run):
    page = _page(cells_run)
    # nothing fetched from elsewhere: no remote address, stylesheet link or script source
    assert not re.search(r"""(src|href)\s*=\s*['"]?(https?:|//)""", page)
    assert "<link" not in page and "<script src" not in page
    # the summary (units in its names), the figure of the run, the k_ce distribution drawn from its
    # table, the table itself, and how to reproduce it
    assert "k_ce_median_N_per_m" in page and "percent_area_contraction" in page
    assert re.search(r"<img src='data:image/png;base64,[A-Za-z0-9+/=]{1000,}' alt='deformed.png'>", page)
    assert "<svg" in page and "distribution of the cell-effective stiffness" in page
    assert "cells.csv" in page and "the first 20 of" not in page  # 12 cells: the whole table
    assert "--seed 3" in page and "numpy version" in page
    assert (cells_run / "environment.json").is_file()


def test_report_rebuilds_the_page_from_the_folder(cells_run, capsys):
    before = _page(cells_run)
    (cells_run / "report.html").unlink()
    assert main(["report", str(cells_run)]) == 0
    assert "report.html" in capsys.readouterr().out
    after = _page(cells_run)
    strip = lambda text: re.sub(r"built \d{4}-\d\d-\d\d \d\d:\d\d", "", text)
    assert strip(after) == strip(before)


def test_report_refuses_a_folder_without_results(tmp_path, capsys):
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert main(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "is not a directory" in err and "holds no pcslab results" in err and "Traceback" not in err


def _browser():
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    if found is None:
        if REQUIRED:
            pytest.fail("chromium is missing, and PCSLAB_REQUIRE_BROWSER=1 requires it (.ci/run installs it)")
        pytest.skip("headless Chromium is not installed (Debian package chromium)")
    return found


def _render(browser, page, tmp_path):
    """The DOM after load and the console messages of headless Chromium opening ``page``."""
    done = subprocess.run(
        [
            browser,
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-logging=stderr",
            "--v=0",
            f"--user-data-dir={tmp_path / 'profile'}",
            "--dump-dom",
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout, [line for line in done.stderr.splitlines() if ":CONSOLE" in line]


def test_the_report_renders_in_a_browser_with_its_figures_and_no_console_error(cells_run, tmp_path):
    browser = _browser()
    dom, console = _render(browser, cells_run / "report.html", tmp_path)
    assert console == []
    assert dom.count("<img") >= 1 and "<svg" in dom and "k_ce_median_N_per_m" in dom
    # the check can fail: a figure that does not decode is a console error
    broken = tmp_path / "broken.html"
    broken.write_text(_page(cells_run).replace("base64,", "base64,AAAA", 1))
    _, console = _render(browser, broken, tmp_path)
    assert any("figure did not load" in line for line in console)


def test_a_foreign_cell_table_costs_its_figure_not_the_page(tmp_path, capsys):
    (tmp_path / "summary.json").write_text("{}")
    for text in ("", "k_ce_N_per_m\nabc\n"):
        (tmp_path / "cells.csv").write_text(text)
        assert main(["report", str(tmp_path)]) == 0
        page = (tmp_path / "report.html").read_text()
        assert "k_ce distribution not drawn" in page or "not shown" in page
    assert "Traceback" not in capsys.readouterr().err


def test_the_report_keeps_the_users_matplotlib_backend(cells_run):
    import matplotlib
    import matplotlib.pyplot as plt  # a session that has chosen its backend, as a notebook has

    from pcslab.io.report import write_report

    before = matplotlib.get_backend()
    plt.switch_backend("pdf")
    try:
        write_report(cells_run)
        assert matplotlib.get_backend() == "pdf"
    finally:
        plt.switch_backend(before)
