"""The tutorial notebooks (docs/tutorials) run from top to bottom, each within its time budget.

They are executed by a Jupyter kernel of the interpreter running the tests (a kernel spec written
for ``sys.executable``, so a ``python3`` kernel installed elsewhere on the machine is never
picked up), in a temporary directory, with the environment of the tests (``PYTHONPATH`` too).
nbformat, nbclient and ipykernel are in the test extra.
"""

import sys
import time
from pathlib import Path

import nbclient  # the test extra: not skipped when missing, so that CI cannot pass without running them
import nbformat
import pytest

TUTORIALS = Path(__file__).parents[1] / "docs" / "tutorials"
NOTEBOOKS = sorted(TUTORIALS.glob("*.ipynb"))
#: seconds a notebook may take, kernel start included (each is meant to run in under a minute)
BUDGET_S = 90


@pytest.fixture(scope="module")
def kernel_dir(tmp_path_factory):
    """A kernel spec directory whose one kernel runs this interpreter."""
    from ipykernel.kernelspec import write_kernel_spec

    root = tmp_path_factory.mktemp("kernels")
    write_kernel_spec(root / "pcslab-tests", overrides={"display_name": "pcslab tests"})
    return root


def test_there_are_five_tutorials():
    assert [p.stem[:2] for p in NOTEBOOKS] == ["01", "02", "03", "04", "05"]


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_stored_without_outputs(path):
    nb = nbformat.read(path, as_version=4)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path.name} has no code"
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and (c.outputs or c.execution_count)]
    assert not dirty, f"{path.name}: cells {dirty} hold outputs; clear them before committing"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_tutorial_runs(path, kernel_dir, tmp_path, monkeypatch):
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import KernelManager

    # the kernel inherits this environment: its own inline figures (ipykernel's default backend,
    # unless MPLBACKEND says otherwise), and the notebooks' temporary folders under tmp_path
    monkeypatch.delenv("MPLBACKEND", raising=False)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    nb = nbformat.read(path, as_version=4)
    km = KernelManager(kernel_name="pcslab-tests", kernel_spec_manager=KernelSpecManager(kernel_dirs=[str(kernel_dir)]))
    assert km.kernel_spec.argv[0] == sys.executable
    client = nbclient.NotebookClient(nb, km=km, timeout=BUDGET_S, resources={"metadata": {"path": str(tmp_path)}})
    deadline = time.monotonic() + BUDGET_S
    with client.setup_kernel():
        for index, cell in enumerate(nb.cells):
            # one budget for the whole notebook: each cell gets what the earlier ones left
            client.timeout = max(1, int(deadline - time.monotonic()))
            client.execute_cell(cell, index)  # raises CellExecutionError with the cell's traceback
    elapsed = BUDGET_S - (deadline - time.monotonic())
    print(f"{path.name}: {elapsed:.1f} s")
    shows = [i for i, c in enumerate(nb.cells) if c.cell_type == "code" and "plt.show()" in c.source]
    blank = [i for i in shows if not any("image/png" in o.get("data", {}) for o in nb.cells[i].outputs)]
    assert not blank, f"{path.name}: cells {blank} call plt.show() but drew no inline figure"
