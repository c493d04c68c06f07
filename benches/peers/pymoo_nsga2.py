#!/usr/bin/env python3
"""pymoo's NSGA-II on rosa's noisy benchmark problems, for `benches/peers/run.sh`.

Population 100, pymoo's default SBX crossover and polynomial mutation, the same number of
noisy evaluations as rosa, noise f + N(0, sigma^2) on each objective. Writes the final
non-dominated decision vectors of every run as JSON (an array of runs), which
`rosa bench score` measures exactly as `rosa bench moo` measures rosa's archive.
"""
import argparse
import json
import math
import sys
import time

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.optimize import minimize


def spec(name):
    """(variables, lower, upper) of a problem name."""
    table = {"ff2": (2, -4.0, 4.0), "ff3": (3, -4.0, 4.0), "zdt3-2": (2, 0.0, 1.0), "zdt3-30": (30, 0.0, 1.0)}
    if name not in table:
        sys.exit(f"unknown problem {name!r}; known: {', '.join(table)}")
    return table[name]


def objectives(name, x):
    """Noise-free objectives of a batch of decision vectors (rows)."""
    n = x.shape[1]
    if name.startswith("ff"):
        c = 1.0 / math.sqrt(n)
        f1 = 1.0 - np.exp(-((x - c) ** 2).sum(axis=1))
        f2 = 1.0 - np.exp(-((x + c) ** 2).sum(axis=1))
        return np.column_stack([f1, f2])
    scale = 9.0 / 29.0 if name == "zdt3-2" else 9.0 / (n - 1)
    f1 = x[:, 0]
    g = 1.0 + scale * x[:, 1:].sum(axis=1)
    r = f1 / g
    f2 = g * (1.0 - np.sqrt(r) - r * np.sin(10.0 * math.pi * f1))
    return np.column_stack([f1, f2])


class Noisy(Problem):
    def __init__(self, name, noise_var, rng):
        n, lo, hi = spec(name)
        super().__init__(n_var=n, n_obj=2, xl=lo, xu=hi)
        self.name, self.sd, self.rng = name, math.sqrt(noise_var), rng

    def _evaluate(self, x, out, *args, **kwargs):
        f = objectives(self.name, x)
        out["F"] = f + self.rng.normal(0.0, self.sd, f.shape) if self.sd > 0 else f


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--problem", required=True)
    ap.add_argument("--noise", type=float, required=True, help="noise variance sigma^2")
    ap.add_argument("--evals", type=int, default=10000)
    ap.add_argument("--runs", type=int, default=30)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", required=True, help="JSON file for the final solutions of every run")
    a = ap.parse_args()
    runs, seconds = [], 0.0
    for r in range(a.runs):
        seed = a.seed * 1000 + r
        problem = Noisy(a.problem, a.noise, np.random.default_rng(seed))
        started = time.perf_counter()
        res = minimize(problem, NSGA2(pop_size=100), ("n_eval", a.evals), seed=seed, verbose=False)
        seconds += time.perf_counter() - started
        x = np.atleast_2d(res.X)
        runs.append(x.tolist())
    with open(a.out, "w") as f:
        json.dump(runs, f)
    print(json.dumps({"ms_per_run": 1000.0 * seconds / max(a.runs, 1)}))


if __name__ == "__main__":
    main()
