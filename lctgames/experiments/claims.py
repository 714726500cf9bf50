"""Claims as code: each reproduced or refuted claim is an executable check.

A claim file (TOML; the built-in ones are ``lctgames/data/claims/*.toml``) holds a section
``title`` and ``intro`` and an array of ``[[claim]]`` tables::

    [[claim]]
    id = "fig4.4-alive"                       # unique over all files
    source = "thesis §4.2, Figure 4.4"        # document and figure or section
    sentence = "Figure 4.4: only the EI methods leave all robots active ..."
    prose = "What the check shows, with {numbers} from the recorded results."
    pending = "..."                           # optional: the claim cannot run yet (why)

    [claim.experiment]                        # one sweep of a registered task
    task = "forage"
    seed = 0
    replicates = 1
    unnest = "cells"                          # optional: one row per element of a list
    fixed = {minutes = 20, trials = 10}
    grid = {agents = [5, 15, 45], selector = ["ei", "rnd"]}
    pending_params = {leaks = "the task has no such parameter yet"}   # optional

    [claim.quick]                             # what --quick changes (fixed, grid, replicates)
    fixed = {trials = 3}

    [claim.predicate]                         # lctgames.experiments.predicates
    op = "compare"
    ...

    [[claim.unstated]]                        # a parameter the source leaves open
    param = "fuel_limit"
    values = [25.0, 50.0, 500.0]              # or range = [lo, hi], points = n, scale = "log"
    default = 50.0                            # the model's current choice
    why = "500 'units' of fuel: the unit (a tick of 0.1 s? 1 s?) is not stated"
    pending = "..."                           # optional: the task cannot vary it yet (why)

    [claim.region]                            # optional: what the region's runs change
    fixed = {trials = 4}

    [claim.numbers]                           # named numbers for the prose (recorded)
    ei_45 = {where = {selector = "ei", agents = 45}, value = "delivered", stat = "mean"}

Everything is checked when the file loads (:func:`load_claims`): the task must exist, every
parameter must be one of the task's (or declared pending), every fixed value, grid value and
region value must pass the parameter's rule, and the predicate must parse; a mistake is one
:class:`~lctgames.errors.LctInputError` line naming the file, the claim and the key.

:func:`check_claim` runs a claim's experiment through the one resumable sweep path
(:func:`lctgames.sweep.run_sweep`) and evaluates its predicate; :func:`region_claim` crosses
the experiment's grid with the unstated parameters' values in one sweep, evaluates the
predicate at every point of that region and reports the share where the claim holds and the
parameter that decides it (the largest share of the verdict's variance explained by one
parameter's main effect).  Results are recorded in a results file (the built-in one is
``lctgames/data/claims/results.json``), from which :mod:`lctgames.experiments.claims_report`
writes docs/findings.md.
"""

from __future__ import annotations

import itertools
import json
import math
import os
import re
import resource
import string
import tempfile
import time
import tomllib
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np

from lctgames.core.io import atomic_write_text
from lctgames.core.progress import ProgressCallback
from lctgames.errors import LctInputError
from lctgames.experiments.claim_data import (
    Expression,
    Filter,
    group_samples,
    mean_interval,
    rows_of,
)
from lctgames.experiments.predicates import Outcome, Predicate, parse_predicate
from lctgames.sweep import Task, fingerprint, get_task, parse_config, read_records, run_sweep

__all__ = [
    "CLAIMS_DIR",
    "PROSE_REGION_FIELDS",
    "RESULTS_FILE",
    "MODES",
    "Axis",
    "Claim",
    "ClaimFile",
    "CheckResult",
    "RegionResult",
    "load_claim_file",
    "load_claims",
    "claim_by_id",
    "RunOptions",
    "check_claim",
    "region_claim",
    "evaluate_records",
    "deciding_parameter",
    "load_results",
    "record_results",
]

#: The built-in claim files and their recorded results.
CLAIMS_DIR = resources.files("lctgames").joinpath("data", "claims")
RESULTS_FILE = CLAIMS_DIR.joinpath("results.json")
#: What a check runs: the experiment as written, or its quick version.
MODES = ("default", "quick")

_CLAIM_KEYS = (
    "id", "source", "sentence", "prose", "pending", "experiment", "quick", "predicate",
    "unstated", "region", "numbers",
)  # fmt: skip
_EXPERIMENT_KEYS = ("task", "seed", "replicates", "unnest", "fixed", "grid", "pending_params")
_OVERRIDE_KEYS = ("fixed", "grid", "replicates")
_AXIS_KEYS = ("param", "values", "range", "points", "scale", "default", "why", "pending", "quick")
_NUMBER_KEYS = ("where", "value", "stat", "fmt")
_STATS = ("mean", "sd", "se", "ci_low", "ci_high", "n", "median", "min", "max", "share")


@dataclass(frozen=True)
class Axis:
    """One parameter the source leaves unstated: its plausible values and why.

    Attributes
    ----------
    param : str
    values : tuple
        The values the region tries (from ``values`` or ``range``/``points``/``scale``).
    default : object
        The model's current choice.
    why : str
    pending : str or None
        Why the task cannot vary it yet (None: it can); a pending axis is not swept.
    quick : tuple or None
        The values of a ``--quick`` region (default: all of ``values``).
    """

    param: str
    values: tuple
    default: Any
    why: str
    pending: str | None = None
    quick: tuple | None = None


@dataclass(frozen=True)
class Claim:
    """One claim, checked on load (see the module notes for the format)."""

    id: str
    source: str
    sentence: str
    prose: str
    file: str
    index: int
    task: Task
    seed: int
    replicates: int
    unnest: str | None
    fixed: dict
    grid: dict
    predicate: Predicate
    quick: dict = field(default_factory=dict)
    region: dict = field(default_factory=dict)
    unstated: tuple[Axis, ...] = ()
    numbers: dict = field(default_factory=dict)
    pending: str | None = None
    pending_params: dict = field(default_factory=dict)

    @property
    def where(self) -> str:
        return f"{self.file}: claim {self.id!r}"

    def experiment(self, mode: str = "default", region: bool = False) -> dict:
        """The sweep (``fixed``, ``grid``, ``replicates``) of a mode, with the region's
        changes when ``region``."""
        fixed, grid, reps = dict(self.fixed), dict(self.grid), self.replicates
        layers = ([self.region] if region else []) + ([self.quick] if mode == "quick" else [])
        for layer in layers:  # a later layer's value of a parameter replaces the earlier
            for k, v in layer.get("fixed", {}).items():
                grid.pop(k, None)
                fixed[k] = v
            for k, v in layer.get("grid", {}).items():
                fixed.pop(k, None)
                grid[k] = v
            reps = layer.get("replicates", reps)
        return {"fixed": fixed, "grid": grid, "replicates": reps}


@dataclass(frozen=True)
class ClaimFile:
    """A claim file: its section title and intro, and its claims."""

    path: str
    title: str
    intro: str
    claims: tuple[Claim, ...]


# ---------------------------------------------------------------------------
# Loading and checking the format


def _str(data: Mapping, key: str, where: str, required: bool = True) -> str:
    v = data.get(key)
    if v is None and not required:
        return ""
    if not isinstance(v, str) or not v.strip():
        raise LctInputError(f"{where}: key {key!r} must be a non-empty string, got {v!r:.60}")
    return v.strip()


def _keys(data: Any, allowed: Sequence[str], where: str, what: str) -> Mapping:
    if not isinstance(data, Mapping):
        raise LctInputError(f"{where} must be a table, got {data!r:.60}")
    bad = [k for k in data if k not in allowed]
    if bad:
        raise LctInputError(f"{where}.{bad[0]}: unknown key of {what}; it has {', '.join(allowed)}")
    return data


def _check_param(task: Task, name: str, value: Any, where: str, pending: Mapping) -> None:
    if task.defaults is not None and name not in task.defaults:
        if name in pending:
            return
        known = ", ".join(sorted(task.defaults))
        raise LctInputError(
            f"{where}: unknown parameter {name!r} of task {task.name!r}; known: {known}"
        )
    if task.params is not None and name in task.params:
        task.params[name].check(where, value)


def _check_sweep(task, table, where, pending, what="the experiment") -> dict:
    out: dict[str, Any] = {}
    for section in ("fixed", "grid"):
        sec = table.get(section, {})
        if not isinstance(sec, Mapping):
            raise LctInputError(f"{where}.{section} must be a table of parameters")
        for name, value in sec.items():
            key = f"{where}.{section}.{name}"
            if section == "grid":
                if not isinstance(value, list) or not value:
                    raise LctInputError(f"{key} must be a non-empty list of values")
                for i, v in enumerate(value):
                    _check_param(task, name, v, f"{key}[{i}]", pending)
            else:
                _check_param(task, name, value, key, pending)
        out[section] = dict(sec)
    if "replicates" in table:
        r = table["replicates"]
        if isinstance(r, bool) or not isinstance(r, int) or r < 1:
            raise LctInputError(f"{where}.replicates must be an integer >= 1 in {what}")
        out["replicates"] = r
    return out


def _axis_values(data: Mapping, where: str) -> tuple:
    if ("values" in data) == ("range" in data):
        raise LctInputError(f"{where}: give 'values' or 'range' (with 'points'), one of them")
    if "values" in data:
        vals = data["values"]
        if not isinstance(vals, list) or len(vals) < 2:
            raise LctInputError(f"{where}.values must list two or more values")
        return tuple(vals)
    rng, n = data["range"], data.get("points", 3)
    ok = isinstance(rng, list) and len(rng) == 2
    ok = ok and all(isinstance(v, int | float) and not isinstance(v, bool) for v in rng)
    if not ok or rng[0] >= rng[1]:
        raise LctInputError(f"{where}.range must be [low, high] with low < high, got {rng!r}")
    if isinstance(n, bool) or not isinstance(n, int) or n < 2:
        raise LctInputError(f"{where}.points must be an integer >= 2, got {n!r}")
    scale = data.get("scale", "linear")
    if scale not in ("linear", "log"):
        raise LctInputError(f"{where}.scale must be 'linear' or 'log', got {scale!r}")
    if scale == "log" and rng[0] <= 0:
        raise LctInputError(f"{where}.range must be positive on a log scale")
    lo, hi = float(rng[0]), float(rng[1])
    pts = np.geomspace(lo, hi, n) if scale == "log" else np.linspace(lo, hi, n)
    if all(isinstance(v, int) for v in rng):
        ints = tuple(dict.fromkeys(int(round(p)) for p in pts))
        return ints
    return tuple(float(f"{p:.6g}") for p in pts)


def _null(task: Task, param: str, v: Any) -> Any:
    """TOML has no null: the string "null" stands for it where the parameter takes null."""
    par = (task.params or {}).get(param)
    if v == "null" and par is not None and par.nullable:
        return None
    if isinstance(v, list | tuple):
        return type(v)(_null(task, param, e) for e in v) if param not in (task.params or {}) else v
    return v


def _parse_axis(task, data, where, pending_params) -> Axis:
    _keys(data, _AXIS_KEYS, where, "an unstated parameter")
    param = _str(data, "param", where)
    data = {
        **data,
        **{k: _null(task, param, data[k]) for k in ("default",) if k in data},
        **{k: [_null(task, param, v) for v in data[k]] for k in ("values", "quick")
           if isinstance(data.get(k), list)},
    }  # fmt: skip
    values = _axis_values(data, where)
    why = _str(data, "why", where)
    if "default" not in data:
        raise LctInputError(f"{where}.default (the model's current choice) is missing")
    pending = data.get("pending")
    if pending is not None and (not isinstance(pending, str) or not pending.strip()):
        raise LctInputError(f"{where}.pending must say why (a non-empty string)")
    known = task.defaults is None or param in task.defaults
    if not known and pending is None:
        _check_param(task, param, values[0], f"{where}.param", pending_params)
    quick = data.get("quick")
    if quick is not None and (not isinstance(quick, list) or not quick):
        raise LctInputError(f"{where}.quick must be a non-empty list of values")
    if known:
        pending = None  # wired since: the axis is swept
        for k, v in enumerate(values):
            _check_param(task, param, v, f"{where}.values[{k}]", {})
        _check_param(task, param, data["default"], f"{where}.default", {})
        for k, v in enumerate(quick or ()):
            _check_param(task, param, v, f"{where}.quick[{k}]", {})
    return Axis(
        param, values, data["default"], why, pending, None if quick is None else tuple(quick)
    )


def _parse_numbers(data: Any, where: str) -> dict:
    if data is None:
        return {}
    if not isinstance(data, Mapping):
        raise LctInputError(f"{where} must be a table of named numbers")
    out = {}
    for name, spec in data.items():
        w = f"{where}.{name}"
        _keys(spec, _NUMBER_KEYS, w, "a number")
        stat = spec.get("stat", "mean")
        if stat not in _STATS:
            raise LctInputError(f"{w}.stat must be one of {', '.join(_STATS)}, got {stat!r}")
        fmt = spec.get("fmt", ".3g")
        try:
            format(1.5, fmt)
        except (TypeError, ValueError):
            raise LctInputError(f"{w}.fmt is not a number format, got {fmt!r}") from None
        out[name] = {
            "where": Filter.parse(spec.get("where"), f"{w}.where"),
            "value": Expression.parse(spec.get("value"), f"{w}.value"),
            "stat": stat,
            "fmt": fmt,
        }
    return out


#: Placeholders a claim's prose may use besides its numbers (filled from its region).
PROSE_REGION_FIELDS = ("region_share", "deciding")


def _check_prose(prose: str, numbers: Mapping, where: str) -> None:
    try:
        names = {f for _, f, _, _ in string.Formatter().parse(prose) if f is not None}
    except ValueError as exc:
        raise LctInputError(f"{where}: {exc} (write a literal brace as {{{{ or }}}})") from None
    unknown = sorted(names - set(numbers) - set(PROSE_REGION_FIELDS))
    if unknown:
        known = ", ".join([*numbers, *PROSE_REGION_FIELDS])
        raise LctInputError(
            f"{where}: {{{unknown[0]}}} is not one of the claim's numbers ({known})"
        )


def _parse_claim(data: Any, path: str, index: int) -> Claim:
    where0 = f"{path}: claim[{index}]"
    _keys(data, _CLAIM_KEYS, where0, "a claim")
    cid = _str(data, "id", where0)
    where = f"{path}: claim {cid!r}, key"
    exp = _keys(data.get("experiment"), _EXPERIMENT_KEYS, f"{where} experiment", "an experiment")
    task = get_task(_str(exp, "task", f"{where} experiment"), f"{where} experiment.task")
    pending_params = exp.get("pending_params", {})
    if not isinstance(pending_params, Mapping) or not all(
        isinstance(v, str) and v.strip() for v in pending_params.values()
    ):
        raise LctInputError(f"{where} experiment.pending_params must map names to reasons")
    # a pending parameter the task has since gained is no longer pending
    pending_params = {
        k: v
        for k, v in pending_params.items()
        if task.defaults is not None and k not in task.defaults
    }
    sweep = _check_sweep(task, exp, f"{where} experiment", pending_params)
    seed = exp.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise LctInputError(f"{where} experiment.seed must be an integer >= 0, got {seed!r}")
    unnest = exp.get("unnest")
    if unnest is not None and not isinstance(unnest, str):
        raise LctInputError(f"{where} experiment.unnest must be a result field name")
    overrides = {}
    for section in ("quick", "region"):
        table = data.get(section, {})
        _keys(table, _OVERRIDE_KEYS, f"{where} {section}", f"the {section} changes")
        overrides[section] = _check_sweep(task, table, f"{where} {section}", pending_params)
    pred = parse_predicate(data.get("predicate"), f"{where} predicate")
    axes = data.get("unstated", [])
    if not isinstance(axes, list):
        raise LctInputError(f"{where} unstated must be an array of tables ([[claim.unstated]])")
    unstated = tuple(
        _parse_axis(task, a, f"{where} unstated[{j}]", pending_params) for j, a in enumerate(axes)
    )
    names = [a.param for a in unstated]
    if len(set(names)) != len(names):
        raise LctInputError(f"{where} unstated: a parameter is listed twice ({names})")
    pending = data.get("pending")
    if pending is not None and (not isinstance(pending, str) or not pending.strip()):
        raise LctInputError(f"{where} pending must say why (a non-empty string)")
    if pending_params and pending is None:
        pending = f"task {task.name!r} lacks " + "; ".join(
            f"parameter {k!r} ({v})" for k, v in pending_params.items()
        )
    numbers = _parse_numbers(data.get("numbers"), f"{where} numbers")
    prose = _str(data, "prose", where0, required=False)
    _check_prose(prose, numbers, f"{where} prose")
    return Claim(
        id=cid,
        source=_str(data, "source", where0),
        sentence=_str(data, "sentence", where0),
        prose=prose,
        file=path,
        index=index,
        task=task,
        seed=seed,
        replicates=sweep.get("replicates", 1),
        unnest=unnest,
        fixed=sweep["fixed"],
        grid=sweep["grid"],
        predicate=pred,
        quick=overrides["quick"],
        region=overrides["region"],
        unstated=unstated,
        numbers=numbers,
        pending=pending,
        pending_params=dict(pending_params),
    )


def load_claim_file(path: str | os.PathLike | Any, name: str | None = None) -> ClaimFile:
    """Read and check one claim file (a path or a package resource).

    Raises
    ------
    LctInputError
        One line naming the file, the claim and the key: a TOML syntax error, an unknown
        key, task or parameter, a value outside its parameter's rule, a bad predicate.
    """
    label = name or str(path)
    try:
        text = (
            path.read_text(encoding="utf-8")
            if hasattr(path, "read_text")
            else Path(path).read_text(encoding="utf-8")
        )
    except OSError as exc:
        raise LctInputError(f"{label}: cannot read ({exc.strerror})") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise LctInputError(f"{label}: not a TOML file ({exc})") from None
    _keys(data, ("title", "intro", "claim"), label, "a claim file")
    claims = data.get("claim", [])
    if not isinstance(claims, list) or not claims:
        raise LctInputError(f"{label}: no [[claim]] tables")
    parsed = tuple(_parse_claim(c, label, i) for i, c in enumerate(claims))
    ids = [c.id for c in parsed]
    dup = next((i for i in ids if ids.count(i) > 1), None)
    if dup is not None:
        raise LctInputError(f"{label}: claim id {dup!r} appears twice")
    return ClaimFile(label, _str(data, "title", label), _str(data, "intro", label, False), parsed)


def load_claims(paths: Sequence[str | os.PathLike] | None = None) -> list[ClaimFile]:
    """The claim files ``paths`` (default: the built-in ones, in file-name order), checked;
    claim ids must be unique over all of them."""
    if paths is None:
        files = sorted((p for p in CLAIMS_DIR.iterdir() if p.name.endswith(".toml")),
                       key=lambda p: p.name)  # fmt: skip
        out = [load_claim_file(p, f"claims/{p.name}") for p in files]
    else:
        out = [load_claim_file(p) for p in paths]
    seen: dict[str, str] = {}
    for f in out:
        for c in f.claims:
            if c.id in seen:
                raise LctInputError(f"{f.path}: claim id {c.id!r} is also in {seen[c.id]}")
            seen[c.id] = f.path
    return out


def claim_by_id(files: Sequence[ClaimFile], ids: Sequence[str]) -> list[Claim]:
    """The claims named (``"all"``: every claim), in the order given."""
    every = {c.id: c for f in files for c in f.claims}
    if list(ids) == ["all"]:
        return list(every.values())
    out = []
    for i in ids:
        if i not in every:
            close = [k for k in every if i in k] or list(every)[:8]
            raise LctInputError(f"unknown claim {i!r}; e.g. {', '.join(close)}")
        out.append(every[i])
    return out


# ---------------------------------------------------------------------------
# Running and evaluating


@dataclass(frozen=True)
class CheckResult:
    """A claim checked at one mode: its outcome, its named numbers and what it cost
    (``cpu_seconds``: this session, with its worker processes; ``run_seconds``: the wall
    time of the experiment's runs as recorded, whenever they ran)."""

    id: str
    mode: str
    outcome: Outcome
    numbers: dict
    runs: int
    cpu_seconds: float
    pending: str | None = None
    run_seconds: float = 0.0

    def to_dict(self) -> dict:
        return {
            "verdict": self.outcome.verdict,
            "outcome": self.outcome.to_dict(),
            "numbers": self.numbers,
            "runs": self.runs,
            "run_seconds": round(self.run_seconds, 1),
            "pending": self.pending,
        }


def _cpu() -> float:
    """CPU seconds of this process and its finished children (local sweep workers)."""
    me, kids = (
        resource.getrusage(resource.RUSAGE_SELF),
        resource.getrusage(resource.RUSAGE_CHILDREN),
    )
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def _records_path(records: str | os.PathLike | None, claim: Claim, sweep: dict, tmp: str) -> Path:
    """The sweep output of an experiment: named by the experiment itself (task, seed,
    fixed, grid, replicates), so claims that share an experiment share its records."""
    folder = Path(records) if records is not None else Path(tmp)
    if not folder.is_dir():
        raise LctInputError(f"--records: folder {folder} does not exist")
    slug = re.sub(r"[^A-Za-z0-9]+", "-", claim.task.name.rsplit(":", 1)[-1]).strip("-")
    digest = fingerprint({"task": claim.task.name, "seed": claim.seed, **sweep})
    return folder / f"{slug}-{digest}.jsonl"


def _run(claim: Claim, sweep: dict, opt: RunOptions) -> tuple[list[dict], float]:
    """The records of one experiment (run as needed) and the CPU seconds it took here."""
    config = parse_config(
        {"task": claim.task.name, "seed": claim.seed, **sweep}, f"{claim.where}: experiment"
    )
    cpu0 = _cpu()
    with tempfile.TemporaryDirectory(prefix="lctgames-claims-") as tmp:
        out = _records_path(opt.records, claim, sweep, tmp)
        res = run_sweep(config, out=out, workers=opt.workers, scheduler=opt.scheduler,
                        progress=opt.progress, log=opt.log or (lambda msg: None))  # fmt: skip
        if res.failed:
            run0, err = res.failed[0]
            raise LctInputError(f"{claim.where}: {len(res.failed)} run(s) failed (first: {err})")
        return read_records(out), _cpu() - cpu0


def evaluate_records(claim: Claim, records: Sequence[Mapping]) -> tuple[Outcome, dict]:
    """The claim's predicate and named numbers on sweep records."""
    rows = rows_of(records, claim.unnest)
    outcome = claim.predicate.evaluate(rows, f"{claim.where}: predicate: ")
    return outcome, _numbers(claim, rows)


def _numbers(claim: Claim, rows: Sequence[Mapping]) -> dict:
    out = {}
    for name, spec in claim.numbers.items():
        s = group_samples(spec["where"](rows), spec["value"], f"{claim.where}: numbers.{name}")
        m, (lo, hi) = mean_interval(s)
        stat = spec["stat"]
        n = s.size
        value = {
            "mean": m,
            "sd": float(s.std(ddof=1)) if n > 1 else math.nan,
            "se": float(s.std(ddof=1) / math.sqrt(n)) if n > 1 else math.nan,
            "ci_low": lo,
            "ci_high": hi,
            "n": float(n),
            "median": float(np.median(s)) if n else math.nan,
            "min": float(s.min()) if n else math.nan,
            "max": float(s.max()) if n else math.nan,
            "share": float(np.mean(s != 0)) if n else math.nan,
        }[stat]
        out[name] = {
            "value": None if not math.isfinite(value) else value,
            "text": format(value, spec["fmt"]) if math.isfinite(value) else "n/a",
        }
    return out


@dataclass(frozen=True)
class RunOptions:
    """Where and how a check's runs execute (see :func:`lctgames.sweep.run_sweep`).

    Attributes
    ----------
    workers : int or None
        Local worker processes (0: in this process; None: one per CPU).
    scheduler : str or distributed.Client, optional
        A Dask cluster instead.
    records : path, optional
        A folder for the sweep records, each file named by its experiment (claims that
        share an experiment share its runs; a rerun resumes); None: a temporary file.
    progress : callable, optional
        ``progress(done, total)`` in runs.
    log : callable, optional
        One-line notes of the sweep (default: dropped).
    """

    workers: int | None = 0
    scheduler: Any = None
    records: str | os.PathLike | None = None
    progress: ProgressCallback | None = None
    log: Callable[[str], None] | None = None


def check_claim(
    claim: Claim, mode: str = "default", options: RunOptions | None = None
) -> CheckResult:
    """Run a claim's experiment (``mode`` ``"default"`` or ``"quick"``) and judge it.

    The runs go through :func:`lctgames.sweep.run_sweep` (``options``: :class:`RunOptions`).
    A pending claim runs nothing and says why.
    """
    if mode not in MODES:
        raise LctInputError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    if claim.pending is not None:
        return CheckResult(claim.id, mode, Outcome("pending", label=claim.pending), {}, 0, 0.0,
                           claim.pending)  # fmt: skip
    recs, cpu = _run(claim, claim.experiment(mode), options or RunOptions())
    outcome, numbers = evaluate_records(claim, recs)
    wall = float(sum(r.get("wall_time") or 0.0 for r in recs))
    return CheckResult(claim.id, mode, outcome, numbers, len(recs), cpu, None, wall)


# ---------------------------------------------------------------------------
# Regions


_SCORE = {"holds": 1.0, "inconclusive": 0.5, "fails": 0.0}


@dataclass(frozen=True)
class RegionResult:
    """Where in the plausible region of its unstated parameters a claim holds.

    Attributes
    ----------
    axes : dict of str to list
        The swept parameters and their values.
    pending : dict of str to str
        Unstated parameters the task cannot vary yet, with the reason.
    points : list of dict
        Per point: ``values`` (parameter -> value), ``verdict``, ``statistic``, ``ci``.
    shares : dict
        Share of the points per verdict.
    deciding : str or None
        The parameter whose main effect explains most of the verdict's variance (None
        when the verdict is the same at every point or nothing was swept).
    effects : dict of str to float
        That share of variance per parameter.
    by_value : dict
        Per parameter and value (as JSON text), the shares of its points that hold and
        that fail.
    default : dict
        The defaults of the swept parameters; ``default_verdict`` is the verdict there when
        the default is a point of the region (else None).
    """

    id: str
    mode: str
    axes: dict
    pending: dict
    points: list
    shares: dict
    deciding: str | None
    effects: dict
    by_value: dict
    default: dict
    default_verdict: str | None
    runs: int
    cpu_seconds: float
    run_seconds: float = 0.0

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in (
            "axes", "pending", "points", "shares", "deciding", "effects", "by_value",
            "default", "default_verdict", "runs",
        )} | {"run_seconds": round(self.run_seconds, 1), "mode": self.mode}  # fmt: skip


def deciding_parameter(
    points: Sequence[Mapping], axes: Mapping[str, Sequence]
) -> tuple[str | None, dict, dict]:
    """The parameter that decides a region's verdicts: the largest main-effect share of the
    variance of the verdict score (holds 1, inconclusive 0.5, fails 0).

    >>> pts = [{"values": {"a": a, "b": b}, "verdict": "holds" if a > 1 else "fails"}
    ...        for a in (1, 2) for b in (0, 1)]
    >>> deciding_parameter(pts, {"a": [1, 2], "b": [0, 1]})[0]
    'a'
    """
    score = np.array([_SCORE.get(p["verdict"], 0.5) for p in points])
    holds = np.array([p["verdict"] == "holds" for p in points])
    fails = np.array([p["verdict"] == "fails" for p in points])
    total = float(((score - score.mean()) ** 2).sum())
    effects: dict[str, float] = {}
    by_value: dict[str, dict] = {}
    for name, vals in axes.items():
        between = 0.0
        share = {}
        for v in vals:
            m = np.array([p["values"][name] == v for p in points])
            if m.any():
                between += m.sum() * (score[m].mean() - score.mean()) ** 2
                share[json.dumps(v)] = {
                    "holds": float(holds[m].mean()),
                    "fails": float(fails[m].mean()),
                }
        effects[name] = between / total if total > 0 else 0.0
        by_value[name] = share
    best = max(effects, key=effects.__getitem__) if effects and total > 0 else None
    return best, effects, by_value


def region_claim(
    claim: Claim, mode: str = "default", options: RunOptions | None = None
) -> RegionResult:
    """Sweep a claim's experiment over the grid of its unstated parameters (one resumable
    sweep, run as ``options`` say) and judge it at every point.

    Pending axes are listed with their reasons and not swept; with ``mode="quick"`` the
    quick changes apply and each axis takes its ``quick`` values when it has them.
    """
    if claim.pending is not None:
        raise LctInputError(f"{claim.where}: pending, so no region: {claim.pending}")
    live = [a for a in claim.unstated if a.pending is None]
    pending = {a.param: a.pending for a in claim.unstated if a.pending is not None}
    if not live:
        raise LctInputError(
            f"{claim.where}: no unstated parameter can be swept yet"
            + (f" (pending: {', '.join(pending)})" if pending else "")
        )
    axes = {a.param: list(a.quick if mode == "quick" and a.quick else a.values) for a in live}
    sweep = claim.experiment(mode, region=True)
    for name in axes:
        sweep["fixed"].pop(name, None)
        sweep["grid"].pop(name, None)
    sweep["grid"] = {**axes, **sweep["grid"]}
    recs, cpu = _run(claim, sweep, options or RunOptions())
    groups: dict[tuple, list] = {}
    for r in recs:
        key = tuple(json.dumps(r["params"][k], sort_keys=True) for k in axes)
        groups.setdefault(key, []).append(r)
    points = []
    for combo in itertools.product(*axes.values()):
        key = tuple(json.dumps(v, sort_keys=True) for v in combo)
        outcome, _ = evaluate_records(claim, groups.get(key, []))
        points.append({
            "values": dict(zip(axes, combo, strict=True)),
            "verdict": outcome.verdict,
            "statistic": outcome.to_dict()["statistic"],
            "ci": outcome.to_dict()["ci"],
            "detail": outcome.detail,
        })  # fmt: skip
    n = len(points)
    shares = {v: sum(p["verdict"] == v for p in points) / n for v in _SCORE}
    deciding, effects, by_value = deciding_parameter(points, axes)
    default = {a.param: a.default for a in live}
    at_default = [p for p in points if p["values"] == default]
    return RegionResult(
        claim.id, mode, axes, pending, points, shares, deciding, effects, by_value, default,
        at_default[0]["verdict"] if at_default else None, len(recs), cpu,
        float(sum(r.get("wall_time") or 0.0 for r in recs)),
    )  # fmt: skip


# ---------------------------------------------------------------------------
# Recorded results


def load_results(path: str | os.PathLike | Any | None = None) -> dict:
    """The recorded results (default: the built-in file): ``{"claims": {id: {"default":
    ..., "quick": ..., "region": ...}}}``; an empty record when the file does not exist."""
    p = RESULTS_FILE if path is None else Path(path)
    if not p.is_file():
        return {"claims": {}}
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError) as exc:
        raise LctInputError(
            f"{path or 'claims/results.json'}: not a claims results file ({exc})"
        ) from None
    if not isinstance(data, dict) or not isinstance(data.get("claims"), dict):
        raise LctInputError(f"{path or 'claims/results.json'}: not a claims results file")
    return data


def record_results(path: str | os.PathLike, entries: Mapping[str, Mapping[str, Any]]) -> dict:
    """Merge ``{id: {mode: result dict}}`` into the results file at ``path`` (written
    atomically) and return the merged record."""
    from lctgames import __version__

    data = load_results(path)
    stamp = time.strftime("%Y-%m-%d", time.gmtime())
    for cid, modes in entries.items():
        slot = data["claims"].setdefault(cid, {})
        for mode, result in modes.items():
            slot[mode] = {**result, "checked": stamp, "lctgames": __version__}
    data["claims"] = dict(sorted(data["claims"].items()))
    atomic_write_text(Path(path), json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    return data
