import json
import os
import signal

import pytest
from hypothesis import settings

settings.register_profile("ci", max_examples=60, deadline=None)
settings.register_profile("dev", max_examples=30, deadline=None)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


@pytest.fixture
def sigint_default():
    """Programs this test starts get SIGINT's default action, as from a terminal. A test
    run started in the background (bash's ``cmd &`` without job control, or ``nohup``)
    ignores SIGINT; its children inherit that, and Python keeps an inherited ignored
    SIGINT ignored, so a Ctrl-C test would see the program run on (CI saw exit 0 after a
    full run, and an enumeration that went on past its 10 s wait)."""
    old = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, old)


@pytest.fixture
def cli(capsys):
    """Run the CLI in-process; returns (exit status, stdout, stderr)."""
    from lctgames.cli import main

    def run(*argv):
        try:
            code = main([str(a) for a in argv])
        except SystemExit as exc:  # argparse errors and --help
            code = exc.code
        out, err = capsys.readouterr()
        return code, out, err

    return run


@pytest.fixture
def files(tmp_path):
    """Inputs of the CLI's commands in ``tmp_path``: an event log, a game file, a cycle
    model, a sweep config, Q tables and a density table."""
    from lctgames.events import write_events
    from lctgames.events.synth import synthesize
    from lctgames.games import save_game
    from lctgames.games.examples import hawk_dove

    log = tmp_path / "log.csv"
    write_events(synthesize(robots=6, trials=3, horizon=600, seed=4), log)
    game = tmp_path / "hd.json"
    save_game(hawk_dove(), game)
    model = tmp_path / "model.json"
    model.write_text(
        json.dumps(
            {
                "methods": ["a", "b"],
                "active": [[1, 1], [0.5, 0.5]],
                "passive": [[3, 3], [3.5, 2]],
                "cost": [[0, 0], [0, 0]],
                "horizon": 8,
            }
        )
    )
    cfg = tmp_path / "sweep.toml"
    cfg.write_text('task = "synth-game"\nout = "s.jsonl"\n[fixed]\ntrials = 1\n')
    q = tmp_path / "q.json"
    q.write_text(json.dumps({"methods": ["noise", "repel"], "q": [[0.0, 0.0]] * 3}))
    dens = tmp_path / "dens.csv"
    dens.write_text(
        "size,value\n" + "".join(f"{n},{2 * n + r}\n" for n in range(1, 7) for r in (0.1, 0.3))
    )
    return {"log": log, "game": game, "model": model, "cfg": cfg, "q": q, "dens": dens}


@pytest.fixture
def fresh_cli():
    """Run the CLI in a fresh interpreter (for crashes, signals and the locale): returns
    (exit status, stdout, stderr); ``env`` entries are added to the environment."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent

    def run(*argv, env=None, timeout=120):
        full = {**os.environ, "PYTHONPATH": str(root), **(env or {})}
        p = subprocess.run(
            [sys.executable, "-m", "lctgames", *map(str, argv)],
            capture_output=True,
            text=True,
            env=full,
            timeout=timeout,
        )
        return p.returncode, p.stdout, p.stderr

    return run
