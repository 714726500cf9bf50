"""One spelling per option across every command (docs/cli.md), and the units they state.

The rules are checked on the parsers themselves (every command, the subcommands of
``landscape`` included), so an option added later that breaks one fails here: a file the
command writes is ``--out/-o``, ``--<what>-out`` or ``--plot``; ``--json`` prints; the EI
learner's parameters and the other shared options have one name and one type; renamed
options keep their old spelling for one release, parsed the same way and noted once.
"""

from __future__ import annotations

import argparse
import json
import re
from pathlib import Path

import pytest

from lctgames.cli import COMMANDS, NOTES, build_parser, types
from lctgames.cli.options import DeprecatedAlias, NotedStore

ROOT = Path(__file__).parent.parent


def parsers():
    """(name, parser) of every command and subcommand."""
    subs = build_parser()._defaults["_subparsers"]

    def walk(name, p):
        nested = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)]
        if not nested:
            yield name, p
        for a in nested:
            for sub_name, sp in a.choices.items():
                yield from walk(f"{name} {sub_name}", sp)

    for name in COMMANDS:
        yield from walk(name, subs[name])


PARSERS = dict(parsers())


def options(visible=True):
    """(command, action) of every option; ``visible``: without the deprecated spellings."""
    for cmd, p in PARSERS.items():
        for a in p._actions:
            if not a.option_strings or isinstance(a, argparse._HelpAction):
                continue
            if visible and isinstance(a, DeprecatedAlias):
                continue
            yield cmd, a


def test_every_command_and_subcommand_is_walked():
    assert {"landscape forage", "landscape maze", "landscape patrol", "landscape paths"} <= set(
        PARSERS
    )
    assert set(COMMANDS) - {"landscape"} <= set(PARSERS)


# -- files --------------------------------------------------------------------------------

FILE_METAVAR = re.compile(r"(^|\|)[A-Za-z_]+\.[a-z]+($|\|)|^(DIR|PATH|FILE)$")
#: Options that name a file the command reads, or (claims --records) a folder of sweep
#: records that it reads and appends to (a resumable store, not an output).
INPUTS = {"--q-init", "--results", "--claims", "--records"}


def test_every_output_file_is_out_or_what_out_or_plot():
    outputs = []
    for cmd, a in options():
        if a.dest == "json" or not FILE_METAVAR.search(str(a.metavar or "")):
            continue
        name = a.option_strings[0]
        if name in INPUTS:
            continue
        outputs.append((cmd, name))
        assert name == "--out" or name.endswith("-out") or name == "--plot", (cmd, name)
        if name == "--out":
            assert "-o" in a.option_strings, (cmd, "--out without -o")
    assert len(outputs) > 20  # the rule saw them (and every --out of every command)
    writers = {c for c, n in outputs if n == "--out"}
    assert {"build", "demo", "detect", "export", "tree", "check", "forage", "maze", "paths",
            "patrol", "multiforage", "sweep", "map", "figures",
            "landscape paths"} <= writers  # fmt: skip


def test_json_prints_everywhere():
    flags = [(cmd, a) for cmd, a in options() if "--json" in a.option_strings]
    assert len(flags) > 15
    for cmd, a in flags:
        if cmd == "export":  # --json, or the deprecated --json FILE
            assert a.nargs == "?" and a.default is False
        else:
            assert a.nargs == 0, cmd


# -- one name, one type -------------------------------------------------------------------

SAME_TYPE = {
    "--beta": types.unit_interval,
    "--rho": types.learning_rate,
    "--gamma": types.unit_interval,
    "--weight": types.weight,
    "--seed": types.seed,
    "--payoff-tol": types.relative_tolerance,
    "--tv-tol": types.tv_tolerance,
    "--scheduler": types.scheduler_address,
    "--workers": types.non_negative_int,
    "--move-gamma": types.unit_interval,
    "--move-epsilon": types.unit_interval,
}


def test_shared_options_have_one_type_everywhere():
    seen: dict[str, set[str]] = {}
    for cmd, a in options(visible=False):
        for name in a.option_strings:
            if name in SAME_TYPE:
                assert a.type is SAME_TYPE[name], (cmd, name, a.type)
                seen.setdefault(name, set()).add(cmd)
    learners = {"forage", "maze", "paths", "patrol", "check", "map", "landscape forage",
                "landscape maze", "landscape patrol", "landscape paths"}  # fmt: skip
    assert learners <= seen["--rho"] and learners <= seen["--beta"] <= seen["--gamma"]
    assert {"forage", "maze", "patrol", "landscape maze", "build", "demo", "tree"} <= seen[
        "--weight"
    ]
    assert {"sweep", "map", "landscape forage"} <= seen["--scheduler"] & seen["--workers"]


def test_every_workers_has_j():
    for cmd, a in options():
        if "--workers" in a.option_strings:
            assert "-j" in a.option_strings, cmd


#: Spellings that mean one thing: no visible option has them any more.
RETIRED = {"--robots", "--tol", "--nfg", "--efg", "--ei-gamma", "--epsilon", "--learner-beta",
           "--learner-rho", "--learner-gamma", "--shift-tol"}  # fmt: skip


def test_old_spellings_are_hidden_and_one_name_means_one_thing():
    for cmd, a in options():
        assert not RETIRED & set(a.option_strings), (cmd, a.option_strings)
        if "--method" in a.option_strings:  # the robots' method where one is given
            assert cmd == "detect"
        if "--agents" in a.option_strings:
            assert "--robots" not in a.option_strings
    hidden = [(c, a) for c, a in options(visible=False) if isinstance(a, DeprecatedAlias)]
    assert all(a.help == argparse.SUPPRESS for _, a in hidden)
    assert len(hidden) >= 15


def test_the_weight_states_its_unit_and_simulators_their_units():
    for cmd, a in options():
        if "--weight" in a.option_strings:
            assert "of active time per" in a.help, (cmd, a.help)
    assert "seconds of active time per second of billed motion" in _help("forage", "--weight")
    assert "steps of active time per cell moved" in _help("maze", "--weight")
    assert "steps" in PARSERS["patrol"].description and "steps" in PARSERS["maze"].description
    assert "in the log's time unit" in _help("build", "--horizon")


def _help(cmd, option):
    return next(a.help for c, a in options() if c == cmd and option in a.option_strings)


# -- deprecated spellings: parsed as the new one, noted once ------------------------------

#: A valid value per destination, and each command's other required arguments.
VALUES = {"agents": "5", "tol": "0.01", "shift_tol": "0.01", "efg": "x.efg", "out": "x.nfg",
          "method": "hawk", "gamma": "0.5", "move_epsilon": "0.1", "beta": "0.1",
          "rho": "0.5"}  # fmt: skip
REQUIRED = {"export": ["g.json"], "tree": ["m.json"], "equilibria": ["g.json"],
            "check": ["g.json"], "map": ["g.json", "--vary", "rho=0.1,0.2"]}  # fmt: skip


def aliases():
    for cmd, a in options(visible=False):
        if isinstance(a, DeprecatedAlias):
            yield cmd, a.option_strings[0], a.target.option_strings[0], a.dest


@pytest.mark.parametrize("cmd,old,new,dest", list(aliases()))
def test_a_deprecated_spelling_parses_as_the_new_one(cmd, old, new, dest):
    value = "1e-8" if cmd == "equilibria" else VALUES[dest]
    base = [*cmd.split(), *REQUIRED.get(cmd, [])]
    parser = build_parser(cmd.split()[0])
    NOTES.clear()
    got_new = vars(parser.parse_args([*base, new, value]))
    # a new spelling says nothing (but patrol's --gamma: see below)
    assert NOTES == [] or (new == "--gamma" and "patrol" in cmd)
    NOTES.clear()
    got_old = vars(parser.parse_args([*base, old, value]))
    assert NOTES == [f"{old} is deprecated and goes in the next release: write {new}"] or (
        old == "--nfg" and len(NOTES) == 1
    )
    got_old.pop("_spelled")
    got_old.pop("_subparsers"), got_new.pop("_subparsers")
    assert got_old == got_new
    NOTES.clear()


def test_patrol_gamma_says_that_it_changed_meaning(cli, tmp_path):
    gamma = [a for c, a in options() if c == "patrol" and "--gamma" in a.option_strings]
    assert isinstance(gamma[0], NotedStore)
    code, out, err = cli("patrol", "--agents", "2", "--episodes", "1", "--trials", "1",
                         "--gamma", "0.9", "--json")  # fmt: skip
    assert code == 0, err
    assert err.count("\n") == 1 and "--move-gamma" in err and "warning: --gamma" in err
    assert json.loads(out)["simulator"] == "patrol"


def test_old_spellings_run_and_say_what_to_write(cli, files, tmp_path):
    code, out, err = cli("equilibria", files["game"], "--tol", "1e-8")
    assert code == 0 and "equilibri" in out
    assert err == (
        "lctgames equilibria: warning: --tol is deprecated and goes in the next release: "
        "write --payoff-tol\n"
    )
    nfg, js = tmp_path / "g.nfg", tmp_path / "g.json"
    code, out, err = cli("export", files["game"], "--nfg", nfg, "--json", js)
    assert code == 0 and nfg.read_text().startswith("NFG") and json.loads(js.read_text())["A"]
    assert err.count("\n") == 2 and "--nfg is deprecated" in err and "--json FILE" in err
    # a refusal stays one line: the note waits for a success
    code, out, err = cli("demo", "--robots", "1")
    assert (
        code == 2 and err == "lctgames demo: error: --robots: expected an integer >= 2, got '1'\n"
    )
    code, out, err = cli("demo", "--robots", "5")
    assert code == 2 and err.startswith("lctgames demo: error: --robots only applies")
    # as docs/cli.md says: the old spelling is refused exactly where the new one is
    code, out, err = cli("demo", "--agents", "5")
    assert code == 2 and err.startswith("lctgames demo: error: --agents only applies")
    row = next(
        r for r in (ROOT / "docs" / "cli.md").read_text().splitlines() if r.startswith("| `demo` |")
    )
    assert "--data synthetic" in row


def test_new_spellings_run(cli, files, tmp_path):
    out1, out2 = tmp_path / "a.nfg", tmp_path / "a.json"
    code, out, err = cli("export", files["game"], "-o", out1, "--out", out2)
    assert code == 0 and err == "" and out1.exists() and out2.exists()
    code, out, err = cli("export", files["game"], "--json")
    assert code == 0 and json.loads(out) == json.loads(files["game"].read_text())
    efg = tmp_path / "t.efg"
    assert cli("tree", files["model"], "-o", efg)[0] == 0 and efg.read_text().startswith("EFG")
    traj = tmp_path / "t.csv"
    code, out, err = cli("check", files["game"], "--agents", "20", "--rounds", "40",
                         "--replicates", "1", "--no-predict", "--tv-tol", "0.05",
                         "-o", traj)  # fmt: skip
    assert code == 0 and err == "" and traj.read_text().startswith("round")


def test_forage_takes_the_ei_learner_parameters(cli):
    args = ["forage", "--agents", "3", "--minutes", "0.3", "--trials", "1", "--json"]
    code, out, err = cli(*args, "--beta", "0", "--rho", "0.5", "--gamma", "0.9")
    assert code == 0, err
    doc = json.loads(out)
    assert "ei" in doc["selector"]
    code, out, err = cli(*args, "--selector", "ei:0.3", "--weight", "0.5")
    assert code == 2 and "give the cost weight once" in err and err.count("\n") == 1
    code, out, err = cli(*args, "--selector", "ei:0.3", "--weight", "0.3")
    assert code == 0, err
    code, out, err = cli(*args, "--selector", "bogus")
    assert code == 2 and err.startswith("lctgames forage: error: --selector: unknown selector")


# -- values that look like options, addresses ----------------------------------------------


@pytest.mark.parametrize(
    "argv,line",
    [
        (["paths", "--lengths", "-1,5"],
         "--lengths: expected 2 to 6 comma-separated times, each a number > 0, got '-1,5'"),
        (["paths", "--lengths", "-1"], "--lengths: expected 2 to 6 comma-separated times"),
        (["forage", "--arena", "-1,2"], "--arena: expected 2 comma-separated sizes"),
        (["build", "x.csv", "-o", "g.json", "--weight", "-inf"],
         "--weight: expected a finite number, got '-inf'"),
        (["check", "x.json", "--init-mix", "-0.5,1.5"], "--init-mix: expected comma-separated"),
        (["multiforage", "--agents", "-1"], "--agents: expected team sizes"),
    ],
)  # fmt: skip
def test_negative_looking_values_reach_the_option_check(cli, argv, line):
    code, out, err = cli(*argv)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert line in err, err


@pytest.mark.parametrize("command", ["sweep", "map", "landscape"])
@pytest.mark.parametrize(
    "address", ["", "1.2.3.4", "inproc://", "ucx://h:1", "http://h:1", "tcp://", "h:port",
                "a b:1", "h:0", "h:70000"],
)  # fmt: skip
def test_scheduler_addresses_are_checked_at_the_option(cli, command, address):
    argv = {"sweep": ["sweep", "c.toml"], "map": ["map", "g.json", "--vary", "rho=0.1,0.2"],
            "landscape": ["landscape", "paths"]}[command]  # fmt: skip
    code, out, err = cli(*argv, "--scheduler", address)
    assert code == 2 and err.count("\n") == 1
    assert "--scheduler: expected a Dask scheduler address [tcp://|tls://]HOST:PORT" in err


def test_scheduler_addresses_that_a_command_can_use():
    assert types.scheduler_address("tcp://10.0.0.5:8786") == "tcp://10.0.0.5:8786"
    assert types.scheduler_address(" host.example.org:8786 ") == "tcp://host.example.org:8786"
    assert types.scheduler_address("TLS://[::1]:8786") == "tls://[::1]:8786"


@pytest.mark.parametrize(
    "argv, option",
    [
        (["export", "{game}", "--nfg", "nowhere/x.nfg"], "--nfg"),
        (["export", "{game}", "--json", "nowhere/x.json"], "--json"),
        (["export", "{game}", "--out", "nowhere/x.nfg"], "--out"),
        (["tree", "{model}", "--efg", "nowhere/x.efg"], "--efg"),
        (["tree", "{model}", "-o", "nowhere/x.efg"], "--out"),
    ],
)
def test_a_refusal_names_the_spelling_the_user_wrote(cli, files, tmp_path, argv, option):
    argv = [a.format(**files) if "{" in a else a for a in argv]
    argv[-1] = str(tmp_path / argv[-1])
    code, out, err = cli(*argv)
    assert code == 2 and out == "" and err.count("\n") == 1
    assert f"error: {option} {argv[-1]}: folder" in err


def test_hand_written_usage_lines_name_every_option():
    """A command whose usage line is written by hand (``sweep``: it has two forms) names
    every option its parser shows in --help."""
    for name, p in parsers():
        if p.usage is None:
            continue
        usage = p.format_usage()
        for a in p._actions:
            if a.help == argparse.SUPPRESS or not a.option_strings:
                continue
            assert any(o in usage for o in a.option_strings), (name, a.option_strings)


@pytest.mark.parametrize(
    "command,low,high", [("forage", 1, 200), ("maze", 1, 20), ("paths", 2, 12)]
)
def test_simulators_word_a_bad_agents_value_the_same_way(cli, command, low, high):
    """One shared --agents type: the same one-line refusal, with the simulator's bounds,
    which are its config's own."""
    from lctgames.sim.foraging.config import MAX_AGENTS as FORAGE_MAX
    from lctgames.sim.maze.world import MAX_AGENTS as MAZE_MAX
    from lctgames.sim.paths.config import PathConfig

    assert (FORAGE_MAX, MAZE_MAX) == (200, 20)
    PathConfig(n_agents=12)
    with pytest.raises(ValueError):
        PathConfig(n_agents=13)
    for bad in (low - 1, high + 1):
        code, out, err = cli(command, "--agents", str(bad))
        assert code == 2
        assert err == (
            f"lctgames {command}: error: --agents: expected an integer in [{low}, {high}], "
            f"got '{bad}'\n"
        )


# -- seeds --------------------------------------------------------------------------------

#: Options that mean a command draws random numbers (trials of a simulator, rounds of
#: learning, resamples, random games).
RANDOMISED_BY = {"--trials", "--rounds", "--replicates", "--bootstrap", "--resamples",
                 "--episodes", "--games", "--data"}  # fmt: skip


def test_every_randomised_command_takes_a_seed_as_the_readme_says():
    readme = " ".join((ROOT / "README.md").read_text(encoding="utf-8").split())
    said = re.search(
        r"every randomised command takes `--seed`, except ((?:`[a-z-]+`(?:,| and| )*)+)", readme
    )
    assert said, "the README's sentence on --seed changed"
    exceptions = set(re.findall(r"`([a-z-]+)`", said.group(1)))
    names: dict[str, set[str]] = {}
    for cmd, a in options(visible=False):
        names.setdefault(cmd, set()).update(a.option_strings)
    randomised = {c for c, opts in names.items() if opts & RANDOMISED_BY}
    assert {"forage", "maze", "check", "demo"} <= randomised  # the rule sees them
    missing = {c for c in randomised - exceptions if "--seed" not in names[c]}
    assert missing == set()
    assert all("--seed" not in names.get(c, set()) for c in exceptions), exceptions
