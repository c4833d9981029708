"""A run's numbers do not depend on the CPU's BLAS kernel (docs/physics.md, "Determinism"): numpy's
`@` calls OpenBLAS, which picks its kernel by processor family; the learner, the CPG and the model
building (MuJoCo's armature, frozen joints) use cpg_lab/exact.py's products instead, so that a run is
bit for bit the same on every x86-64 CPU."""
import os
import platform
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import reproduction_prose
from cpg_lab import exact

ROOT = Path(__file__).resolve().parents[1]


def test_the_products_are_numpys_products():
    rng = np.random.default_rng(3)
    a, b, x = rng.normal(size=(300, 8)), rng.normal(size=(8, 4)), rng.normal(size=8)
    np.testing.assert_allclose(exact.matmul(a, b), a @ b, rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(exact.matvec(b.T, x), b.T @ x, rtol=1e-13, atol=1e-13)
    assert exact.vecdot(x, x) == pytest.approx(float(x @ x), rel=1e-13)
    assert isinstance(exact.vecdot(x, x), float)


@pytest.mark.slow
@pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="the OpenBLAS core types named are x86-64's")
@pytest.mark.parametrize("engine", ["pybullet", "mujoco"])
def test_a_run_does_not_change_with_the_blas_kernel(tmp_path, engine):
    """The same run under OpenBLAS's default kernel and under its Prescott one (SSE3, which every
    x86-64 CPU runs): every column of every trial equal, bit for bit. With numpy's `@` in the CPG and
    the learner, the first trial's reward already differed (by ~1e-11) and the run went apart."""
    def run(name, env):
        res = subprocess.run([sys.executable, str(ROOT / "run.py"), f"physics={engine}", "hand=dlr", "cpg=H", "trials=12", "progress=none",
                              f"hydra.run.dir={tmp_path / name}"], cwd=tmp_path, env={**os.environ, **env},
                             capture_output=True, text=True, timeout=600)
        assert res.returncode == 0, res.stderr[-2000:]
        return pd.read_parquet(tmp_path / name / "trials.parquet")
    default = run("default", {})
    other = run("prescott", {"OPENBLAS_CORETYPE": "Prescott"})
    assert len(default) == 12
    pd.testing.assert_frame_equal(default, other, check_exact=True)




def icub_runs_before_exact() -> int:
    """How many of the PyBullet grid's iCub runs, the first by start time, predate cpg_lab/exact.py
    (docs/reproduction.md, "Status", says so; they reproduce only on the machine they ran on)."""
    import re
    said = re.search(r"predate `cpg_lab/exact.py` \(the DLR's \d+ of seed 0 and the iCub's first (\d+)\)",
                     reproduction_prose())
    assert said, "docs/reproduction.md no longer says which PyBullet grid runs predate cpg_lab/exact.py"
    return int(said.group(1))


def test_committed_twins_made_by_another_sweep_days_later_are_equal_bit_for_bit():
    """The size × opposition factorial's cells at the iCub's own size with its thumb active are the
    grid's iCub config (only their sweep differs): each committed twin pair, run by different sweeps
    days apart (some resumed from a checkpoint), is equal in every column of every committed
    trial row and in its final rewards — except where the grid's run predates cpg_lab/exact.py."""
    import json
    grid = ROOT / "results" / "paper_grid_rad" / "paper_icub"
    started = sorted((json.loads(f.read_text())["started_at"], f.parent.name) for f in grid.glob("*/result.json"))
    before_exact = {name for _, name in started[:icub_runs_before_exact()]}
    twins = sorted((ROOT / "results" / "opposition_vs_size" / "opposition_vs_size").glob(
        "cpg=*,hand.scale=1.0,hand.thumb.opposition=active,object=*,seed=*"))
    equal, apart = [], []
    for run in twins:
        name = run.name.replace(",hand.scale=1.0,hand.thumb.opposition=active", "")
        ours, theirs = (json.loads((d / "result.json").read_text()) for d in (run, grid / name))
        same = all(ours[k] == theirs[k] for k in ("final_reward", "final_reward_eval", "trials")) and \
            pd.read_parquet(run / "trials.parquet").equals(pd.read_parquet(grid / name / "trials.parquet"))
        (equal if same else apart).append(name)
    assert equal, "no committed twin to compare"
    assert set(apart) <= before_exact, (
        f"runs made after cpg_lab/exact.py that do not reproduce: {sorted(set(apart) - before_exact)}")
