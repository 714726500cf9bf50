"""Every robot's pose per tick, as the pose table ``lctgames detect`` reads.

The simulators record it when asked (``simulate(..., record_poses=True)``, the commands'
``--trajectory-out FILE``): one row per robot per tick, in the format of
:mod:`lctgames.events.trajectories`, so that detection run on a simulator's trajectories
can be compared with the simulator's own conflict log (``tests/test_trajectories_ground_truth.py``).

Columns, in this order:

``trial``, ``robot``
    The identifiers of the simulator's own event log (trial and robot indices).
``t``
    Time of the pose (seconds in the foraging world, steps in the grid worlds), ``>= 0``.
``x``, ``y``
    Position at ``t`` (metres; grid worlds: column and row of the cell).
``method``
    The coordination method the robot runs from ``t`` until its next pose: that of the
    conflict it is in, empty while it does its task.
``cycle_method``
    The method of the robot's current EI cycle: the one chosen at its latest conflict,
    kept through the passive interval that follows until its next conflict; before its
    first conflict, the method of that one (empty only for a robot that never
    coordinates).  ``detect --method-column cycle_method`` so gives a method to a robot
    that is met by another while it is not itself in conflict (in the foraging world a
    robot is in conflict only with a robot *ahead* of it, so the robot in front of a
    follower is met without coordinating).
*energy*
    A simulator's cumulative cost meter (foraging: ``fuel``, the fuel spent so far; the
    maze: ``moves``, cells moved while coordinating), for ``--cost energy-column:NAME``.

:class:`PoseRecorder` collects the snapshots in preallocated arrays (one ``add`` per tick:
a few array copies, no per-robot work); :class:`PoseTable` is the table, written by
:meth:`PoseTable.write` as CSV or Parquet by the file's suffix (atomically, through the
active output plan like every other output).
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lctgames.core.budget import Estimate
from lctgames.core.io import atomic_write_bytes
from lctgames.errors import LctInputError
from lctgames.events.trajectories import Trajectories, pose_table

__all__ = ["POSE_SUFFIXES", "PoseRecorder", "PoseTable"]

#: File types :meth:`PoseTable.write` writes.
POSE_SUFFIXES = (".csv", ".parquet")
#: Peak bytes per pose: the recorder's arrays (34), the table (52), the writer's arrow
#: columns and the file's bytes (about 100); rounded up.
_BYTES_PER_POSE = 200
_METHOD_COLUMNS = ("method", "cycle_method")


@dataclass(frozen=True, eq=False)
class PoseTable:
    """One row per robot per recorded step, rows ordered by (trial, robot, t).

    Attributes
    ----------
    columns : dict of ndarray
        ``trial``, ``robot`` (int), ``t``, ``x``, ``y`` (float), ``method`` and
        ``cycle_method`` (int codes into ``methods``, -1 for none) and, when recorded, the
        cost meter under its name ``energy_column`` (float).
    methods : tuple of str
    energy_column : str or None
    """

    columns: dict[str, np.ndarray]
    methods: tuple[str, ...]
    energy_column: str | None

    def __len__(self) -> int:
        return len(self.columns["t"])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def labels(self, name: str) -> np.ndarray:
        """The method column ``name`` as text (``""`` for none)."""
        codes = self.columns[name]
        return np.array((*self.methods, ""), dtype=str)[
            np.where(codes < 0, len(self.methods), codes)
        ]

    def trajectories(self, method_column: str = "method") -> Trajectories:
        """The table as validated :class:`~lctgames.events.trajectories.Trajectories`
        (what :func:`~lctgames.events.trajectories.read_trajectories` reads back from a
        written file), with ``method_column`` (``"method"`` or ``"cycle_method"``) as the
        methods."""
        if method_column not in _METHOD_COLUMNS:
            raise LctInputError(
                f"method column must be 'method' or 'cycle_method', got {method_column!r}"
            )
        c, energy = self.columns, self.energy_column
        return pose_table(
            trial=c["trial"],
            robot=c["robot"],
            t=c["t"],
            x=c["x"],
            y=c["y"],
            method=self.labels(method_column),
            energy=None if energy is None else c[energy],
            energy_column=energy or "energy",
            source="<simulated poses>",
        )

    def write(self, path: str | Path) -> None:
        """Write the table as CSV (``.csv``) or Parquet (``.parquet``), atomically.

        Raises
        ------
        LctInputError
            For another file type (nothing is written).
        """
        import pyarrow as pa  # a dependency, but only the pose writer needs it here

        path = Path(path)
        suffix = path.suffix.lower()
        if suffix not in POSE_SUFFIXES:
            raise LctInputError(
                f"{path}: unknown pose table type {path.suffix!r}: use .csv or .parquet"
            )
        labels = pa.array([*self.methods, ""], pa.string())
        cols: dict[str, pa.Array] = {}
        for name, values in self.columns.items():
            if name in _METHOD_COLUMNS:
                codes = np.where(values < 0, len(self.methods), values).astype(np.int32)
                cols[name] = pa.DictionaryArray.from_arrays(pa.array(codes), labels)
            else:
                cols[name] = pa.array(values)
        table = pa.table(cols)
        sink = io.BytesIO()
        if suffix == ".parquet":
            import pyarrow.parquet as pq

            pq.write_table(table, sink)
        else:
            import pyarrow.csv as pcsv

            text = {
                k: v.dictionary_decode() if k in _METHOD_COLUMNS else v for k, v in cols.items()
            }
            pcsv.write_csv(pa.table(text), sink)
        atomic_write_bytes(path, sink.getvalue())


class PoseRecorder:
    """Snapshots of a batch of ``trials`` x ``robots`` at up to ``steps`` times.

    Parameters
    ----------
    trials, robots, steps : int
    methods : sequence of str
        The labels of the method codes given to :meth:`add`.
    energy_column : str, optional
        Name of the cost meter given to :meth:`add` (none recorded when None).
    """

    def __init__(
        self,
        trials: int,
        robots: int,
        steps: int,
        methods: Sequence[str],
        energy_column: str | None = None,
    ):
        shape = (steps, trials, robots)
        rows = float(steps) * trials * robots
        Estimate(
            f"recording poses: {trials} trials x {robots} robots x {steps} steps",
            _BYTES_PER_POSE * rows,
            1e-6 * rows,
        ).require()
        self.methods = tuple(methods)
        self.energy_column = energy_column
        self.t = np.zeros(steps)
        self.x = np.zeros(shape)
        self.y = np.zeros(shape)
        self.method = np.zeros(shape, dtype=np.int16)
        self.energy = np.zeros(shape) if energy_column else None
        self.n = 0

    def add(self, t: float, x, y, method, energy=None) -> None:
        """Record the step at time ``t``: positions, each robot's method code (-1: none)
        and, when recording one, the cost meter; each of shape (trials, robots)."""
        k = self.n
        if k >= len(self.t):
            raise LctInputError(f"pose recorder is full ({len(self.t)} steps)")
        self.t[k] = t
        self.x[k] = x
        self.y[k] = y
        self.method[k] = method
        if self.energy is not None:
            self.energy[k] = energy
        self.n = k + 1

    def table(self) -> PoseTable:
        """The recorded steps as one table (rows by trial, robot, time)."""
        n = self.n
        _, T, N = self.x.shape
        method = self.method[:n]
        # the cycle's method: the last method recorded at or before each step; before the
        # first one, the first one (-1 for a robot that never coordinated)
        has = method >= 0
        last = np.where(has, np.arange(n)[:, None, None], -1)
        np.maximum.accumulate(last, axis=0, out=last)
        first = np.argmax(has, axis=0)[None]
        pick = np.where(last >= 0, last, first)
        cycle = np.take_along_axis(method, pick, axis=0).astype(np.int16)

        def flat(a: np.ndarray) -> np.ndarray:
            return np.ascontiguousarray(a[:n].transpose(1, 2, 0)).reshape(-1)

        columns = {
            "trial": np.repeat(np.arange(T, dtype=np.int64), N * n),
            "robot": np.tile(np.repeat(np.arange(N, dtype=np.int64), n), T),
            "t": np.tile(self.t[:n], T * N),
            "x": flat(self.x),
            "y": flat(self.y),
            "method": flat(method),
            "cycle_method": flat(cycle),
        }
        if self.energy is not None and self.energy_column:
            columns[self.energy_column] = flat(self.energy)
        return PoseTable(columns, self.methods, self.energy_column)
