"""Keys that older study files put in ``[sweep]`` or ``[optimize]`` and that now live in ``[base]``.

``formulation`` (and ``material``) describe the analysis of every simulation, so they are keys of
the cell-matrix config (``[base]``), with one meaning everywhere; a file that gives them in the
study table still reads the same.
"""

from __future__ import annotations

ANALYSIS_KEYS = ("formulation", "material")


def move_analysis_keys(data, table: str):
    """``data`` with ``[table].formulation`` / ``.material`` moved into ``[base]``; conflicts refused."""
    if not isinstance(data, dict) or not isinstance(data.get(table), dict):
        return data
    moved = {k: data[table][k] for k in ANALYSIS_KEYS if k in data[table]}
    if not moved:
        return data
    base = dict(data.get("base") or {})
    for key, value in moved.items():
        if key in base and base[key] != value:
            raise ValueError(
                f"{table}.{key} = {value!r} contradicts base.{key} = {base[key]!r}; give it once, in [base]"
            )
        base[key] = value
    rest = {k: v for k, v in data[table].items() if k not in moved}
    return {**data, "base": base, table: rest}
