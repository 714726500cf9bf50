"""The identity and the seed of a run: content-derived, independent of order."""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Mapping

import numpy as np

__all__ = ["canonical_json", "run_seed", "run_key", "record_key", "fingerprint"]


def canonical_json(obj) -> str:
    """Compact JSON with sorted keys: the same data always gives the same text."""
    return json.dumps(
        obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False
    )


def run_seed(base_seed: int, params: Mapping, replicate: int) -> int:
    """The seed of one run: a child of ``base_seed`` identified by its parameters.

    ``SeedSequence(base_seed, spawn_key=(sha256 words of the canonical parameters...,
    replicate))`` generates a 63-bit integer, so the seed depends only on these three
    things, never on the order runs execute in or on the rest of the grid.

    Parameters
    ----------
    base_seed : int
        >= 0.
    params : mapping
        The run's parameters (JSON-serialisable).
    replicate : int
        Replicate index (>= 0).

    Returns
    -------
    int
        In ``[0, 2**63)``.
    """
    digest = hashlib.sha256(canonical_json(dict(params)).encode("utf-8")).digest()
    words = np.frombuffer(digest, dtype="<u4").tolist()
    ss = np.random.SeedSequence(int(base_seed), spawn_key=(*words, int(replicate)))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def run_key(params: Mapping, seed: int) -> str:
    """The identity of a run: canonical JSON of its parameters and seed."""
    return canonical_json({"params": dict(params), "seed": int(seed)})


def record_key(record: Mapping) -> str:
    """The run key of a record read from a sweep's output."""
    return run_key(record["params"], record["seed"])


def fingerprint(obj) -> str:
    """A short digest of a config-like object, stable across runs and processes.

    Dataclasses field by field (with their class name), numpy arrays by dtype, shape and
    bytes, mappings and sequences item by item, other values by ``repr``.  For objects a
    sweep hands to its runs without recording them (:func:`lctgames.sweep.run_grid`'s
    ``context``): their fingerprint in the recorded parameters ties the records to them.

    >>> fingerprint({"a": 1, "b": (2.5, "x")}) == fingerprint({"b": (2.5, "x"), "a": 1})
    True
    >>> len(fingerprint(np.zeros(3)))
    16
    """
    h = hashlib.sha256()

    def feed(x) -> None:
        if dataclasses.is_dataclass(x) and not isinstance(x, type):
            h.update(f"<{type(x).__qualname__}".encode())
            for f in dataclasses.fields(x):
                h.update(f.name.encode())
                feed(getattr(x, f.name))
            h.update(b">")
        elif isinstance(x, np.ndarray):
            h.update(f"<array {x.dtype.str} {x.shape}>".encode())
            h.update(np.ascontiguousarray(x).tobytes())
        elif isinstance(x, Mapping):
            h.update(b"{")
            for k in sorted(x, key=repr):
                h.update(repr(k).encode())
                feed(x[k])
            h.update(b"}")
        elif isinstance(x, list | tuple):
            h.update(b"[")
            for v in x:
                feed(v)
            h.update(b"]")
        else:
            h.update(repr(x).encode())
        h.update(b";")

    feed(obj)
    return h.hexdigest()[:16]
