"""The cases of a study: a full-factorial grid, a list, or N samples with a seed.

Samples are drawn as uniform numbers in [0, 1)^d (numpy's PCG64 generator from the seed,
or scipy's Latin hypercube with the same seed: one stratum of width 1/N per run and
input) and mapped through each input's inverse distribution function, so both samplings
share one path and a seed gives the same cases on every machine (the cases are also
stored in the results table, which is what a run is reproduced from).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np
from scipy import stats
from scipy.stats import qmc

from .spec import Input, Study


@dataclass(frozen=True)
class Case:
    index: int
    values: dict            # input name -> value

    def parameters(self, study: Study) -> dict:
        """Every parameter the case sets, with the study's fixed ones under it."""
        varied = {p: self.values[i.name] for i in study.inputs for p in i.parameters}
        return {**study.parameters, **varied}


def inverse_cdf(item: Input, u: np.ndarray) -> np.ndarray:
    """The input's values at probabilities ``u`` (its distribution's quantile function)."""
    a = item.arguments
    if item.distribution == "uniform":
        return stats.uniform.ppf(u, loc=a["low"], scale=a["high"] - a["low"])
    if item.distribution == "normal":
        return stats.norm.ppf(u, loc=a["mean"], scale=a["std"])
    low, high = (a["low"] - a["mean"]) / a["std"], (a["high"] - a["mean"]) / a["std"]
    return stats.truncnorm.ppf(u, low, high, loc=a["mean"], scale=a["std"])


def unit_samples(n: int, d: int, sampling: str, seed: int) -> np.ndarray:
    """``n`` points in [0, 1)^d: independent uniforms, or a Latin hypercube."""
    if sampling == "lhs":
        return qmc.LatinHypercube(d=d, seed=np.random.default_rng(seed)).random(n)
    return np.random.default_rng(seed).random((n, d))


def cases(study: Study) -> list[Case]:
    """The study's cases, numbered from 0."""
    names = [i.name for i in study.inputs]
    if study.design == "grid":
        rows = itertools.product(*(i.values for i in study.inputs))
        return [Case(k, dict(zip(names, map(float, row)))) for k, row in enumerate(rows)]
    if study.design == "cases":
        return [Case(k, dict(c)) for k, c in enumerate(study.cases)]
    u = unit_samples(study.n, len(names), study.sampling, study.seed)
    columns = [inverse_cdf(item, u[:, j]) for j, item in enumerate(study.inputs)]
    return [Case(k, {name: float(column[k]) for name, column in zip(names, columns)})
            for k in range(study.n)]
