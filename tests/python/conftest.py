"""Fixtures for the peduncle module's tests (run by CTest: see tests/python/CMakeLists.txt).

PEDUNCLE_SOURCE_DIR is the source tree (for datasets/sample), PEDUNCLE_CLI the `peduncle` binary
built beside the module, whose output the module must match.
"""

import json
import os
import subprocess
from pathlib import Path

import pytest

import peduncle

SOURCE_DIR = Path(os.environ.get("PEDUNCLE_SOURCE_DIR", Path(__file__).resolve().parents[2]))
SAMPLE = SOURCE_DIR / "datasets" / "sample"
MANIFEST = SAMPLE / "manifest.json"


def run_cli(*args):
    """Runs the command line, returns (exit code, stdout, stderr)."""
    cli = os.environ.get("PEDUNCLE_CLI")
    if not cli:
        pytest.skip("PEDUNCLE_CLI is not set")
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True, timeout=600)
    return p.returncode, p.stdout, p.stderr


def cli_json(*args):
    code, out, err = run_cli(*args)
    assert code == 0, err
    return json.loads(out)


@pytest.fixture(scope="session")
def sample():
    return peduncle.load_dataset(str(MANIFEST))


@pytest.fixture(scope="session")
def split(sample):
    by_id = {c["id"]: c for c in sample["clouds"]}
    s = sample["splits"]["50-50"]
    return [by_id[i] for i in s["train"]], [by_id[i] for i in s["test"]]


@pytest.fixture(scope="session")
def model_path(tmp_path_factory, split):
    """The paper's detector trained by the module on the sample's 50-50 training clouds."""
    train, _ = split
    cfg = peduncle.config("paper")
    cfg.max_samples = 4000
    model = peduncle.train([c["path"] for c in train], cfg)
    path = tmp_path_factory.mktemp("model") / "sample.model"
    model.save(str(path))
    return path
