#!/usr/bin/env python3
"""OR-Tools CP-SAT on one runway instance, for `benches/peers/cpsat.sh`.

Reads the solver-neutral JSON of `rosa resolve` (flights with windows, occupancy and usable
runways; frozen operations; class tables and the rule for every ordered pair of runways, or a
per-pair matrix) and models what rosa's checker enforces, in its own formulation:

- a start time per flight in [ready, due] (also >= target for deviation), in tenths of a
  second, and exactly one usable runway;
- for every pair of flights that could constrain each other on some pair of runways, one
  order literal: if it says i leads, then on runways (a, b) j starts at least gap(i, a -> j, b)
  after i, else the other way round; on the same runway the gap is the class separation and at
  least the leader's occupancy; a rule of "independent" in one direction only asks for the order;
- the same either-or against every frozen operation (fixed in time);
- objective makespan (latest start), deviation (sum of start - target, never before target) or
  et-cost (the OR-Library weighted earliness and tardiness, flights may go early).

Prints one JSON object: status, objective and best bound (seconds, or cost), wall time, and
every improving solution with the time it was found (so that the time CP-SAT needed to reach
another solver's value can be read off).
"""
import argparse
import json
import math
import sys
import time

from ortools.sat.python import cp_model

SCALE = 10  # tenths of a second: generated IAD times have one decimal, OR-Library integers


def ticks(seconds, up):
    """Seconds to ticks; exact when the value is on the grid, else rounded safely."""
    v = seconds * SCALE
    r = round(v)
    if abs(v - r) < 1e-6:
        return int(r)
    return math.ceil(v) if up else math.floor(v)


class Rules:
    def __init__(self, inst):
        self.sep = inst["separation"]
        self.wake = self.sep["kind"] == "wake"

    def same(self, lead, follow):
        """Same-runway separation from leader to follower (dicts with operation, class, index)."""
        if self.wake:
            op = {"arrival": 0, "departure": 1}
            table = self.sep["same_runway"][op[lead["operation"]]][op[follow["operation"]]]
            return table[lead["class"]][follow["class"]]
        return self.sep["gaps"][lead["index"]][follow["index"]]

    def gap(self, lead, lead_runway, follow, follow_runway):
        """Seconds the follower needs after the leader, or None when the leader does not
        constrain it."""
        if lead_runway == follow_runway:
            return max(self.same(lead, follow), lead["occupancy_s"])
        if not self.wake:
            return None
        op = {"arrival": 0, "departure": 1}
        rule = self.sep["cross"][lead_runway][follow_runway][op[lead["operation"]]][op[follow["operation"]]]
        if rule == "independent":
            return None
        if rule == "same-runway":
            return self.same(lead, follow)
        return float(rule)


def build(inst, objective):
    model = cp_model.CpModel()
    rules = Rules(inst)
    flights = inst["flights"]
    for i, f in enumerate(flights):
        f["index"] = i
    n = len(flights)
    lo, hi, start, on = [], [], [], []
    for f in flights:
        # Deviation never starts before target; et-cost may land early (OR-Library).
        earliest = max(f["ready_s"], f["target_s"]) if objective == "deviation" else f["ready_s"]
        a, b = ticks(earliest, True), ticks(f["due_s"], False)
        lo.append(a)
        hi.append(b)
        start.append(model.NewIntVar(a, max(a, b), f"t_{f['id']}"))
        if a > b:
            model.AddBoolOr([])  # no start fits the window: infeasible
        choice = {r: model.NewBoolVar(f"x_{f['id']}_{r}") for r in f["runways"]}
        model.AddExactlyOne(choice.values())
        on.append(choice)
    for i in range(n):
        for j in range(i + 1, n):
            fi, fj = flights[i], flights[j]
            combos = []
            for a in fi["runways"]:
                for b in fj["runways"]:
                    gij, gji = rules.gap(fi, a, fj, b), rules.gap(fj, b, fi, a)
                    if gij is None and gji is None:
                        continue
                    combos.append((a, b, gij, gji))
            if not combos:
                continue
            # Windows so far apart that every rule holds whatever the runways: no literal.
            if all(hi[i] + ticks(c[2] or 0, True) <= lo[j] for c in combos):
                continue
            if all(hi[j] + ticks(c[3] or 0, True) <= lo[i] for c in combos):
                continue
            i_leads = model.NewBoolVar(f"o_{i}_{j}")
            for a, b, gij, gji in combos:
                both = [on[i][a], on[j][b]]
                model.Add(start[j] >= start[i] + ticks(gij or 0, True)).OnlyEnforceIf(both + [i_leads])
                model.Add(start[i] >= start[j] + ticks(gji or 0, True)).OnlyEnforceIf(both + [i_leads.Not()])
    for k, z in enumerate(inst["frozen"]):
        z = dict(z, index=None)
        t = ticks(z["time_s"], False)
        for j, f in enumerate(flights):
            for b in f["runways"]:
                g_after, g_before = rules.gap(z, z["runway"], f, b), rules.gap(f, b, z, z["runway"])
                if g_after is None and g_before is None:
                    continue
                after = model.NewBoolVar(f"z_{k}_{j}_{b}")
                model.Add(start[j] >= t + ticks(g_after or 0, True)).OnlyEnforceIf([on[j][b], after])
                model.Add(start[j] <= t - ticks(g_before or 0, True)).OnlyEnforceIf([on[j][b], after.Not()])
    scale = SCALE
    if objective == "makespan":
        last = model.NewIntVar(0, max(hi + [0]), "makespan")
        for s in start:
            model.Add(last >= s)
        model.Minimize(last)
    elif objective == "deviation":
        model.Minimize(sum(s - ticks(f["target_s"], False) for s, f in zip(start, flights)))
    else:
        weight = 100  # cost weights to integers (OR-Library weights have at most two decimals)
        terms = []
        for s, f in zip(start, flights):
            target = ticks(f["target_s"], False)
            early = model.NewIntVar(0, max(0, target - lo[f["index"]]), f"e_{f['id']}")
            late = model.NewIntVar(0, max(0, hi[f["index"]] - target), f"l_{f['id']}")
            model.Add(early >= target - s)
            model.Add(late >= s - target)
            terms.append(round(f["cost_early"] * weight) * early + round(f["cost_late"] * weight) * late)
        model.Minimize(sum(terms))
        scale = SCALE * weight
    return model, scale


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--instance", required=True, help="JSON written by `rosa resolve`")
    p.add_argument("--objective", choices=["makespan", "deviation", "et-cost"], required=True)
    p.add_argument("--time-limit", type=float, default=60.0, help="seconds")
    p.add_argument("--workers", type=int, default=2)
    args = p.parse_args()
    inst = json.load(open(args.instance))
    started = time.perf_counter()
    model, scale = build(inst, args.objective)
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = args.time_limit
    solver.parameters.num_workers = args.workers
    incumbents = []

    class Incumbents(cp_model.CpSolverSolutionCallback):
        def on_solution_callback(self):
            value = self.ObjectiveValue() / scale
            incumbents.append([round(time.perf_counter() - started, 3), value])

    status = solver.Solve(model, Incumbents())
    wall = time.perf_counter() - started
    name = solver.StatusName(status)
    found = status in (cp_model.OPTIMAL, cp_model.FEASIBLE)
    json.dump(
        {
            "instance": inst["name"],
            "flights": len(inst["flights"]),
            "runways": len(inst["runways"]),
            "objective": args.objective,
            "status": name,
            "value": solver.ObjectiveValue() / scale if found else None,
            "bound": solver.BestObjectiveBound() / scale if found else None,
            "wall_s": round(wall, 3),
            "workers": args.workers,
            "incumbents": incumbents,
        },
        sys.stdout,
    )
    print()


if __name__ == "__main__":
    main()
