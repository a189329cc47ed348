"""optuna-dashboard beside a running optimisation: the study's storage served on this machine.

``pcslab optimize --dashboard`` starts it (a child process, ``optuna-dashboard STORAGE --host
127.0.0.1``) before the first trial and stops it when the optimisation ends; it only listens on
the loopback address. To look at a study that runs elsewhere or has finished, run
``optuna-dashboard sqlite:///OUT/study.db --host 127.0.0.1`` yourself.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from contextlib import contextmanager

from pcslab.errors import InputError

HOST = "127.0.0.1"
DEFAULT_PORT = 8080
#: seconds to wait for the dashboard to answer before giving up
START_TIMEOUT_S = 30.0


def free_port(preferred: int = DEFAULT_PORT) -> int:
    """``preferred`` if nothing listens on it here, else a port the system picks."""
    for port in (preferred, 0):
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            try:
                s.bind((HOST, port))
            except OSError:
                continue
            return s.getsockname()[1]
    raise InputError(f"no free port on {HOST} for the dashboard")


@contextmanager
def dashboard(storage_url: str, port: int = DEFAULT_PORT):
    """Serve ``storage_url`` with optuna-dashboard on ``127.0.0.1``; yields its address."""
    port = free_port(port)
    # its log (one line per request: wsgiref ignores --quiet) goes to a file, never to a pipe that
    # nobody reads once it has started, and whose filling would block the server's threads
    command = [sys.executable, "-c", "from optuna_dashboard._cli import main; main()", storage_url]
    with tempfile.TemporaryFile(mode="w+") as log:
        process = subprocess.Popen(
            [*command, "--host", HOST, "--port", str(port), "--quiet"], stdout=subprocess.DEVNULL, stderr=log, text=True
        )
        address = f"http://{HOST}:{port}/dashboard/"
        try:
            _wait_until_serving(process, f"http://{HOST}:{port}/", log)
            yield address
        finally:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


def _wait_until_serving(process: subprocess.Popen, url: str, log) -> None:
    deadline = time.monotonic() + START_TIMEOUT_S
    while time.monotonic() < deadline:
        if process.poll() is not None:
            log.seek(0)
            reason = log.read().strip().splitlines()
            raise InputError(f"optuna-dashboard stopped at start: {reason[-1] if reason else 'no message'}")
        try:
            with urllib.request.urlopen(url, timeout=1.0):
                return
        except OSError:
            time.sleep(0.2)
    raise InputError(f"optuna-dashboard did not answer on {url} within {START_TIMEOUT_S:.0f} s")
