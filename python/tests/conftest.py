"""Shared fixtures: the `mpao` binary the results are compared with, and a `small` world on disk."""

import json
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def mpao_bin():
    """The CLI built from the same sources (`cargo build --release -p mpao-cli`), or $MPAO_BIN."""
    path = pathlib.Path(os.environ.get("MPAO_BIN", REPO / "target" / "release" / "mpao"))
    if not path.exists():
        pytest.fail(f"{path} not found: build it with `cargo build --release -p mpao-cli` or set MPAO_BIN")
    return path


@pytest.fixture(scope="session")
def cli(mpao_bin):
    """Runs `mpao ARGS` with `stdin` and returns stdout, failing the test on a non-zero status."""

    def run(args, stdin=""):
        out = subprocess.run([str(mpao_bin), *args], input=stdin, capture_output=True, text=True, check=False)
        assert out.returncode == 0, out.stderr
        return out.stdout

    return run


@pytest.fixture(scope="session")
def small_world_dir(cli, tmp_path_factory):
    """The `small` preset, seed 0, written by the CLI (once per session)."""
    path = tmp_path_factory.mktemp("world") / "small"
    cli(["world", "generate", "--preset", "small", "--seed", "0", "--out", str(path)])
    return path


def json_lines(text):
    """Each non-empty line parsed as JSON."""
    return [json.loads(line) for line in text.splitlines() if line.strip()]


@pytest.fixture
def sigint_raises():
    """SIGINT raises KeyboardInterrupt for the test's duration, as in an interactive session, even when the
    test runner inherited SIGINT ignored (a job started in the background by a non-interactive shell)."""
    import signal

    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)
