"""Run a pcslab command and die like ``kill -9`` right after its N-th write of one kind to the
optuna storage (committed, as a kill a moment later would find it).

    python tests/crash_driver.py METHOD N -- pcslab-arguments...

METHOD is an ``RDBStorage`` method (``create_new_trial``, ``set_trial_param``, ...); optuna's
cache in front of it calls the private ``_create_new_trial`` and ``_set_trial_param``, which are
the ones patched for those two. Exit status 9 means the crash point was reached.
"""

import os
import sys


def main() -> int:
    method, n = sys.argv[1], int(sys.argv[2])
    argv = sys.argv[sys.argv.index("--") + 1 :]
    from optuna.storages import RDBStorage

    if method in ("create_new_trial", "set_trial_param"):
        method = "_" + method
    original = getattr(RDBStorage, method)
    calls = {"n": 0}

    def write_then_die(self, *args, **kwargs):
        result = original(self, *args, **kwargs)
        calls["n"] += 1
        if calls["n"] == n:
            os._exit(9)
        return result

    setattr(RDBStorage, method, write_then_die)
    from pcslab.cli.main import main as pcslab

    return pcslab(argv)


if __name__ == "__main__":
    sys.exit(main())
