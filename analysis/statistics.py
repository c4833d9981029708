"""The interval statistics the analysis's tables share: Student's t quantile, a linear contrast of
independent group means with its Welch interval (docs/analysis.md, "Size × opposition factorial"), and
the paired percentile bootstrap over seeds (docs/analysis.md, "Claims over seeds")."""

from __future__ import annotations

import functools
import math

import numpy as np
from scipy import stats


def t_quantile(p: float, df: float) -> float:
    """Quantile of Student's t with (real) ``df`` degrees of freedom; NaN where df is not a positive number."""
    if not np.isfinite(df) or df <= 0:
        return float("nan")
    return float(stats.t.ppf(p, df))


def contrast(coefs, means, stds, ns, level: float = 0.95) -> dict:
    """Σ cᵢ·meanᵢ over independent groups, its se √(Σ cᵢ² sᵢ²/nᵢ), the Welch–Satterthwaite df
    (Σ cᵢ² sᵢ²/nᵢ)² / Σ (cᵢ² sᵢ²/nᵢ)² / (nᵢ − 1) and the t interval at ``level``; se, df and the
    interval NaN unless every group has n ≥ 2 and a finite std."""
    c, m = np.asarray(coefs, float), np.asarray(means, float)
    s, n = np.asarray(stds, float), np.asarray(ns, float)
    est = float(np.sum(c * m))
    out = {"mean": est, "se": np.nan, "df": np.nan, "ci_lo": np.nan, "ci_hi": np.nan}
    if not np.isfinite(est) or np.any(n < 2) or not np.all(np.isfinite(s)):
        return out
    v = c * c * s * s / n
    se = float(math.sqrt(v.sum()))
    df = float(v.sum() ** 2 / np.sum(v * v / (n - 1))) if se > 0 else float(np.sum(n - 1))
    half = t_quantile(0.5 + level / 2, df) * se
    out.update(se=se, df=df, ci_lo=est - half, ci_hi=est + half)
    return out


@functools.lru_cache(maxsize=None)
def paired_draws(seeds: tuple, replicates: int, seed: int) -> np.ndarray:
    """(replicates, n) positions into ``seeds`` drawn with replacement, fixed by ``seed`` and the seeds
    themselves: every comparison on the same seeds is resampled with the same draws (paired by seed)."""
    rng = np.random.default_rng([seed, *(int(s) for s in seeds)])
    return rng.integers(0, len(seeds), size=(replicates, len(seeds)))


def percentile_interval(replicates: np.ndarray, confidence: float) -> tuple[float, float]:
    """The central ``confidence`` percentile interval of bootstrap replicates."""
    tail = (1 - confidence) / 2
    lo, hi = np.quantile(replicates, [tail, 1 - tail])
    return float(lo), float(hi)
