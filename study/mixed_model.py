"""The linear mixed model of a within-subjects study: does the arm matter?

Every participant meets every arm once; a participant's sessions share the person
(their traits), so their measures are correlated. The model (statsmodels
``MixedLM``, fitted by REML) is

    y_ij = mu + beta_j + u_i + e_ij,   u_i ~ N(0, tau^2),  e_ij ~ N(0, sigma^2),

with the participant i as a random intercept and the arm j a categorical fixed
effect (the first arm the reference, beta_1 = 0). The fixed effect tested is
``arm``: the joint Wald test of its K - 1 coefficients, as an F statistic
F = b' V^-1 b / (K - 1) with K - 1 and (N - 1)(K - 1) degrees of freedom (the
"between-within" denominator, SAS's DDFM=BETWITHIN). statsmodels reports normal
(z) p values, which at N = 8 reject a true null about 9 % of the time instead of
5 %; for a balanced design with a random intercept the F above is the classical
repeated-measures ANOVA's, exact for normal data, and with two arms it is the paired
t-test squared (tests/test_power_estimate.py checks both).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

#: The fixed effect the test is of, as power.json and report.md name it.
FIXED_EFFECT = "arm"
DESCRIPTION = ("a linear mixed model (statsmodels MixedLM, REML) with the participant as a "
               "random intercept; the fixed effect tested is the arm (categorical, the first "
               "arm the reference): the joint Wald F test of its coefficients with "
               "between-within degrees of freedom")


def arm_effect_test(values) -> dict:
    """The arm's fixed effect in a (K arms, N participants) table of one measure: its
    coefficients (each arm against the first), the F statistic, its degrees of
    freedom and p. A fit that fails (a singular design: a measure constant across
    participants) has p None."""
    from scipy import stats
    y = np.asarray(values, dtype=float)
    k, n = y.shape
    df = (k - 1, (n - 1) * (k - 1))
    undefined = {"coefficients": [None] * (k - 1), "f": None, "df": list(df), "p": None}
    if n < 2 or k < 2 or not np.all(np.isfinite(y)):
        return undefined
    fit = _fit(y)
    if fit is None:
        return undefined
    beta = np.asarray(fit.fe_params[1:], dtype=float)
    cov = np.asarray(fit.cov_params(), dtype=float)[1:k, 1:k]
    try:
        wald = float(beta @ np.linalg.solve(cov, beta))
    except np.linalg.LinAlgError:
        return undefined
    if not math.isfinite(wald) or wald < 0:
        return undefined
    f = wald / (k - 1)
    return {"coefficients": [float(b) for b in beta], "f": f, "df": list(df),
            "p": float(stats.f.sf(f, *df))}


def _fit(y: np.ndarray):
    """The REML fit of the model to y (K, N), or None where statsmodels cannot fit it."""
    from statsmodels.regression.mixed_linear_model import MixedLM
    k, n = y.shape
    arm = np.repeat(np.arange(k), n)
    design = np.column_stack([np.ones(k * n)] + [(arm == j).astype(float) for j in range(1, k)])
    groups = np.tile(np.arange(n), k)
    with warnings.catch_warnings(), np.errstate(all="ignore"):
        # Convergence and boundary warnings (a random intercept's variance estimated at
        # 0): the fit is still the REML estimate, and the test says what it says.
        warnings.simplefilter("ignore")
        try:
            fit = MixedLM(y.reshape(-1), design, groups=groups).fit(reml=True)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError):
            return None
    if not np.all(np.isfinite(fit.fe_params)):
        return None
    return fit


def mixed_p_values(values) -> np.ndarray:
    """p of the arm effect for each replicate study in (K arms, R replicates, N
    participants); NaN where the fit fails."""
    y = np.asarray(values, dtype=float)
    out = np.full(y.shape[1], math.nan)
    for r in range(y.shape[1]):
        p = arm_effect_test(y[:, r, :])["p"]
        if p is not None:
            out[r] = p
    return out


def check_installed() -> None:
    """statsmodels is an optional dependency: one line if it is missing."""
    try:
        import statsmodels  # noqa: F401
    except ImportError:
        from hri_sim.infra.errors import SetupError
        raise SetupError("--test mixed: statsmodels is not installed "
                         "(pip install 'hri-sim[mixed]')") from None
