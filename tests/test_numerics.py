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
