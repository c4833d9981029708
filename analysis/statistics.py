"""The interval statistics the analysis's tables share: Student's t quantile and a linear contrast of
independent group means with its Welch interval (docs/analysis.md, "Size × opposition factorial")."""

from __future__ import annotations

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
