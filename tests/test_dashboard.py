"""optuna-dashboard for a study's storage, on the loopback address only, stopped with the run."""

import json
import urllib.request

import optuna
import pytest

from pcslab.studies.optimize.dashboard import dashboard, free_port
from pcslab.studies.optimize.engine import storage_url


def test_the_dashboard_serves_the_study_and_stops(tmp_path):
    url = storage_url(tmp_path)
    study = optuna.create_study(study_name="pcslab-test", storage=url)
    study.optimize(lambda trial: trial.suggest_float("x", 0.0, 1.0) ** 2, n_trials=3)
    with dashboard(url, free_port(0)) as address:
        assert address.startswith("http://127.0.0.1:") and address.endswith("/dashboard/")
        with urllib.request.urlopen(address, timeout=10) as page:
            assert page.status == 200
        root = address.removesuffix("dashboard/")
        with urllib.request.urlopen(root + "api/studies", timeout=10) as answer:
            studies = json.loads(answer.read())["study_summaries"]
        assert [s["study_name"] for s in studies] == ["pcslab-test"]
    with pytest.raises(OSError):  # stopped: nothing listens there any more
        urllib.request.urlopen(address, timeout=2)


def test_a_taken_port_gives_another():
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        taken = s.getsockname()[1]
        assert free_port(taken) != taken
