#!/usr/bin/env python3
"""A lower bound on the makespan from a time-indexed flow relaxation (OR-Tools GLOP).

Reads `rosa resolve` JSON. Flights of the same operation, wake class and usable runways are
one kind and interchangeable. Each runway is one unit of flow through a graph whose nodes are
(kind of the last service, second): a service of kind i at second t continues to kind j at
t + gap(i, j) or later (the same-runway separation, at least the smallest occupancy of kind
i). Per kind, services up to second t are at most the flights released by t and at least
those due by t, and all are served by C. Every schedule of makespan M maps to an integer flow
with C = floor(M) (floor every start: differences of floors keep integer gaps), so the LP
being infeasible at C proves M >= C + 1. Relaxed: rules between different runways, gaps between
operations that are not consecutive, flight identities within a kind.

Usage: flow_bound.py R.json --low L --high H, with R.json from `rosa resolve`, L a proven
lower bound and H the makespan of a schedule (rosa --method exact prints both). Prints
{"lower_bound", "lp_feasible_at", "raised"}. Not part of `cargo test`.
"""
import argparse, json, math
from ortools.linear_solver import pywraplp


def kinds_of(inst):
    sep = inst["separation"]
    if sep["kind"] != "wake":
        raise SystemExit("only class-based separation (an airport's wake tables) is modelled")
    op = {"arrival": 0, "departure": 1}
    kinds = {}
    for f in inst["flights"]:
        key = (op[f["operation"]], f["class"], tuple(f["runways"]))
        k = kinds.setdefault(key, {"release": [], "due": [], "occupancy": math.inf})
        k["release"].append(math.floor(f["ready_s"] + 1e-6))
        k["due"].append(math.floor(f["due_s"] + 1e-6))
        k["occupancy"] = min(k["occupancy"], f["occupancy_s"])
    table = sep["same_runway"]
    def gap(a, b):
        return max(table[a[0]][b[0]][a[1]][b[1]], kinds[a]["occupancy"])
    return kinds, gap


def feasible(inst, C):
    if inst["frozen"]:
        raise SystemExit("frozen operations are not modelled")
    kinds, gap = kinds_of(inst)
    T0 = min(min(k["release"]) for k in kinds.values())
    times = range(T0, C + 1)
    s = pywraplp.Solver.CreateSolver("GLOP")
    served = {key: {t: [] for t in times} for key in kinds}
    for r in range(len(inst["runways"])):
        ks = [key for key in kinds if r in key[2]]
        if not ks:
            continue
        inflow = {(k, t): [] for k in ks for t in times}
        first = [s.NumVar(0, 1, "") for _ in ks]
        s.Add(sum(first) <= 1)
        for k, v in zip(ks, first):
            inflow[k, T0].append(v)
        for k in ks:
            for t in times:
                y = s.NumVar(0, 1, "")
                served[k][t].append(y)
                nxt = []
                for k2 in ks:
                    t2 = t + math.floor(gap(k, k2) + 1e-6)  # floors of starts keep floor(gap)
                    if t2 <= C:
                        v = s.NumVar(0, 1, "")
                        nxt.append(v)
                        inflow[k2, t2].append(v)
                stop = s.NumVar(0, 1, "")
                s.Add(y == sum(nxt) + stop)
        for k in ks:
            for t in times:
                out = [served[k][t][-1]]
                if t < C:
                    wait = s.NumVar(0, 1, "")
                    inflow[k, t + 1].append(wait)
                    out.append(wait)
                s.Add(sum(inflow[k, t]) == sum(out))
    for key, k in kinds.items():
        total = None
        for t in times:
            c = s.NumVar(0, len(k["release"]), "")
            s.Add(c == (total if total is not None else 0) + sum(served[key][t]))
            s.Add(c <= sum(1 for x in k["release"] if x <= t))
            s.Add(c >= sum(1 for x in k["due"] if x <= t))
            total = c
        s.Add(total >= len(k["release"]))
    status = s.Solve()
    if status == pywraplp.Solver.INFEASIBLE:
        return False
    if status in (pywraplp.Solver.OPTIMAL, pywraplp.Solver.FEASIBLE):
        return True
    raise SystemExit(f"GLOP ended with status {status} at C = {C}: no conclusion")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("instance")
    p.add_argument("--low", type=float, required=True, help="a known lower bound (s)")
    p.add_argument("--high", type=float, required=True, help="a known makespan (s)")
    a = p.parse_args()
    inst = json.load(open(a.instance))
    # Invariants: the LP holds at hi (a schedule of makespan high exists); at lo it does not.
    lo, hi = math.floor(a.low), math.floor(a.high)
    if feasible(inst, lo):
        print(json.dumps({"lower_bound": a.low, "lp_feasible_at": lo, "raised": False}))
        return
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if feasible(inst, mid):
            hi = mid
        else:
            lo = mid
    print(json.dumps({"lower_bound": max(a.low, lo + 1), "lp_feasible_at": hi, "raised": lo + 1 > a.low}))

if __name__ == "__main__":
    main()
