"""PettingZoo is optional (``pip install 'lctgames[envs]'``): without it the package, every
module but ``lctgames.envs`` and the command line work, and ``lctgames.envs`` says what to
install.  Run in a subprocess in which ``import pettingzoo`` fails, whether or not it is
installed here (so this test runs, and can fail, on every installation)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

ROOT = Path(__file__).parent.parent

SCRIPT = textwrap.dedent(
    """
    import importlib, pkgutil, sys
    sys.modules["pettingzoo"] = None  # import pettingzoo now raises ImportError
    sys.modules["gymnasium"] = None

    import lctgames
    names = [m.name for m in pkgutil.walk_packages(lctgames.__path__, "lctgames.")]
    others = [n for n in names if not n.startswith("lctgames.envs") and n != "lctgames.__main__"]
    for name in others:
        importlib.import_module(name)
    print("imported", len(others))

    from lctgames.cli import main
    out = sys.argv[1]
    code = main(["forage", "--agents", "4", "--arena", "3,3", "--minutes", "0.5", "--trials", "1",
                 "--out", out + "/events.csv", "--trajectory-out", out + "/poses.csv"])
    print("forage", code)
    code = main(["detect", out + "/poses.csv", "--radius", "0.988",
                 "--method-column", "cycle_method", "--out", out + "/detected.csv"])
    print("detect", code)
    try:
        import lctgames.envs
    except ImportError as exc:
        print("envs:", exc)
    """
)


def test_the_package_and_the_cli_do_not_need_pettingzoo(tmp_path):
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run(
        [sys.executable, "-c", SCRIPT, str(tmp_path)],
        capture_output=True,
        text=True,
        env=env,
        cwd=tmp_path,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith("imported ") and int(lines[0].split()[1]) > 100
    assert "forage 0" in lines and "detect 0" in lines
    assert (tmp_path / "poses.csv").stat().st_size > 0
    assert (tmp_path / "detected.csv").stat().st_size > 0
    (envs,) = [line for line in lines if line.startswith("envs:")]
    assert "pip install 'lctgames[envs]'" in envs
