"""What every benchmark ends with: its figures as aligned lines, then one JSON line."""

from __future__ import annotations

import json
import platform
import resource


def machine() -> str:
    return f"{platform.machine()}, {platform.processor() or 'cpu'}, python {platform.python_version()}"


def peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def report(figures: dict) -> dict:
    """Print ``figures`` (with the machine and peak memory added) and, last, as one JSON object."""
    out = {**figures, "peak_rss_MB": peak_rss_mb(), "machine": machine()}
    width = max(len(k) for k in out)
    for k, v in out.items():
        print(f"{k:>{width}}: {v:.5g}" if isinstance(v, float) else f"{k:>{width}}: {v}")
    print(json.dumps(out, default=str))
    return out
