"""checkpoint.npz's format (cpg_lab/app/outputs.py, docs/app.md): a state tree's values come back
as they were — dtype, shape, memory layout, numpy scalars — from a few packed members, version 1's
files are still read, and damage is an error, not a wrong value."""
from __future__ import annotations

import io
import json

import numpy as np
import pandas as pd
import pytest

from cpg_lab.app.outputs import CHECKPOINT_FORMAT, checkpoint_bytes, read_checkpoint_bytes

ROWS = pd.DataFrame({"trial": [0, 1], "reward": [0.5, 0.25]}).to_parquet()


def state_tree() -> dict:
    rng = np.random.default_rng(1)
    return {"f": rng.random((3, 4)), "fortran": np.asfortranarray(rng.random((4, 3))),
            "ints": np.arange(6, dtype=np.int64).reshape(2, 3), "key": rng.integers(0, 2**32, 5, dtype=np.uint32),
            "flags": np.array([True, False]), "empty": np.zeros((0, 3)), "zero_d": np.array(2.5),
            "scalars": [np.float64(0.1), np.int64(-3), np.bool_(True), np.float32(1.5)],
            "plain": {"a": 1, "b": 0.2, "c": None, "d": "x", "e": [1.0, float("inf")]}}


def same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return type(b) is np.ndarray and a.dtype == b.dtype and a.shape == b.shape and \
            a.flags.f_contiguous == b.flags.f_contiguous and a.flags.c_contiguous == b.flags.c_contiguous and \
            np.array_equal(a, b)
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def members(blob: bytes) -> list[str]:
    with np.load(io.BytesIO(blob), allow_pickle=False) as archive:
        return sorted(archive.files)


def test_values_come_back_as_they_were_from_one_member_per_dtype():
    blob = checkpoint_bytes(state_tree(), ROWS)
    state, rows = read_checkpoint_bytes(blob)
    assert same(state, state_tree())
    pd.testing.assert_frame_equal(rows, pd.read_parquet(io.BytesIO(ROWS)))
    dtypes = {"<f8", "<i8", "<u4", "|b1", "<f4"}
    assert members(blob) == sorted(["meta", "rows", *[f"packed.{i}" for i in range(len(dtypes))]])


def test_a_version_1_checkpoint_with_a_member_per_array_is_read():
    arrays = {"array.0": np.asfortranarray(np.arange(6.0).reshape(2, 3)), "array.1": np.array(7, dtype=np.int64)}
    meta = {"format": CHECKPOINT_FORMAT, "version": 1,
            "state": {"w": {"__ndarray__": "array.0"}, "n": {"__scalar__": "array.1"}, "x": 0.5}}
    buf = io.BytesIO()
    np.savez(buf, meta=np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8),
             rows=np.frombuffer(ROWS, dtype=np.uint8), **arrays)
    state, _ = read_checkpoint_bytes(buf.getvalue())
    assert same(state, {"w": arrays["array.0"], "n": np.int64(7), "x": 0.5})


@pytest.mark.parametrize("ref", [["packed.0", 10, [3, 4], "C"], ["packed.9", 0, [2], "C"],
                                 ["packed.0", -1, [2], "C"], ["packed.0", 0, [2], "A"]])
def test_a_damaged_array_reference_is_an_error(ref):
    blob = checkpoint_bytes({"w": np.zeros((3, 4))}, ROWS)
    archive = dict(np.load(io.BytesIO(blob), allow_pickle=False))
    meta = json.loads(archive["meta"].tobytes())
    meta["state"]["w"]["__ndarray__"] = ref
    archive["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    buf = io.BytesIO()
    np.savez(buf, **archive)
    with pytest.raises((ValueError, KeyError)):
        read_checkpoint_bytes(buf.getvalue())
