"""``sweep()``: run or resume a sweep, then write its tables, figures and report."""

from __future__ import annotations

from pathlib import Path

from pcslab.io.files import write_json
from pcslab.io.tables import table_paths, write_table
from pcslab.studies.sweep.engine import run_sweep
from pcslab.studies.sweep.plan import SweepConfig, build_cases
from pcslab.studies.sweep.report import plot_boxes, results_table, summary_table, thesis_applies, write_report
from pcslab.studies.sweep.store import ResultStore


def sweep(
    cfg: SweepConfig,
    out: str | Path,
    workers: int | None = None,
    scheduler: str | None = None,
    retry_failed: bool = False,
    progress=None,
    plots: bool = True,
) -> dict:
    """Run (or resume) ``cfg`` into ``out``: results.parquet/csv, summary.csv, figures, report.md.

    Returns the tables, the run's statistics and the ``files`` in ``out`` (the store, sweep.json
    and rows/, first)."""
    out = Path(out)
    stats = run_sweep(cfg, out, workers=workers, scheduler=scheduler, retry_failed=retry_failed, progress=progress)
    cases = build_cases(cfg.base, cfg.sweep)
    order = {c.case_id: c.index for c in cases}
    wanted = {(c.case_id, r) for c in cases for r in range(cfg.sweep.replicates)}
    rows = [r for r in ResultStore(out, cfg).rows() if (r["case_id"], int(r["replicate"])) in wanted]
    results = results_table(rows, order)
    write_table(results, out / "results.csv")
    summary = summary_table(results)
    write_table(summary, out / "summary.csv", parquet=False)
    failed = int((results["status"] != "ok").sum())
    invalid = int(((results["status"] == "ok") & (results["valid"] == False)).sum()) if "valid" in results else 0
    errors = results.loc[results["status"] != "ok", "error"] if "error" in results else []
    meta = {
        **stats,
        "failed": failed,
        "invalid": invalid,
        "first_error": str(errors.iloc[0]) if len(errors) else "",
        "replicates": cfg.sweep.replicates,
        "seed": cfg.sweep.seed,
        "cases": len(cases),
        "config": cfg.model_dump(),
    }
    files = [out / "sweep.json", out / "rows", *table_paths(out / "results.csv"), out / "summary.csv"]
    if plots:
        figures = plot_boxes(out, results, thesis=thesis_applies(meta["config"]))
        meta["figures"] = [p.name for p in figures]
        files += figures
    files.append(write_report(out, summary, results, meta))
    files.append(write_json(out / "summary.json", meta))
    return {"results": results, "summary": summary, **meta, "files": files}
