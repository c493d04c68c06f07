#!/usr/bin/env bash
# rosa's exact and deterministic methods and OR-Tools CP-SAT side by side, per instance:
# objective, proven bound, status and time. Not part of `cargo test`.
#
# IAD windows (`rosa generate scenario`, makespan): rosa --method exact (default node budget),
# rosa --method deterministic --objective makespan (200 000 evaluations), CP-SAT.
# OR-Library airland1–8 (et-cost, every runway count with a published optimum): rosa
# --method exact, rosa --method deterministic (50 000 evaluations), CP-SAT, and the published
# optimum.
# Large generated instances (`rosa generate airland`, et-cost, LARGE planes x LARGE_RUNWAYS):
# rosa --method exact (default node budget), rosa --method deterministic (LARGE_EVALS
# evaluations) and CP-SAT; the last column is when CP-SAT first reached rosa's deterministic
# value (or "-": not within its limit).
# Both solvers read the same instance: `rosa resolve` writes it with the airport's rules
# resolved, and benches/peers/cpsat_runway.py models it on its own.
#
# Installs ortools into target/peers-venv (pip only). Settings via the environment:
#   SCENARIOS="1 2 3" SEEDS="1 2 3 4 5" WINDOWS="0 1 2" AIRLAND=1 LIMIT=60 WORKERS=2
#   LARGE="100 200 300 500" LARGE_RUNWAYS="1 2 3 4 5" LARGE_EVALS=1000000 (LARGE="" skips them)
#   FILES="" (OR-Library airland files of your own, e.g. airland9–13: each run like the large
#   generated instances, on LARGE_RUNWAYS)
#   ROSA=target/release/rosa (built here unless given)
#   CLOSE_PARALLELS=1: the IAD windows on IAD with its parallels moved close (01R-01C
#   2 000 ft: 19L and 19C separated as one runway for departure-departure, departure-arrival
#   and arrival-arrival; 01C-01L 3 000 ft: arrivals 40 s apart), derived from
#   config/airports/iad.toml without its surveyed thresholds, which would contradict it
set -euo pipefail
cd "$(dirname "$0")/../.."
SCENARIOS=${SCENARIOS-"1 2 3"}
SEEDS=${SEEDS:-"1 2 3 4 5"}
WINDOWS=${WINDOWS:-"0 1 2"}
AIRLAND=${AIRLAND:-1}
LIMIT=${LIMIT:-60}
WORKERS=${WORKERS:-2}
LARGE=${LARGE-"100 200 300 500"}
LARGE_RUNWAYS=${LARGE_RUNWAYS:-"1 2 3 4 5"}
LARGE_EVALS=${LARGE_EVALS:-1000000}
FILES=${FILES:-}
CLOSE_PARALLELS=${CLOSE_PARALLELS:-0}
venv=target/peers-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c "import ortools" 2>/dev/null || "$venv/bin/pip" install -q ortools
if [ -z "${ROSA:-}" ]; then
  cargo build --release -q
  ROSA=target/release/rosa
fi
work=target/peers/cpsat
mkdir -p "$work"
airport=() label=iad
if [ "$CLOSE_PARALLELS" = 1 ]; then
  label=close
  python3 - config/airports/iad.toml "$work/iad-close-parallels.toml" <<'PY'
import sys
text = open(sys.argv[1]).read()
text = text.replace("spacing_ft = 6680", "spacing_ft = 2000").replace("spacing_ft = 4300\n", "spacing_ft = 3000\n")
open(sys.argv[2], "w").write(text[: text.index("\n[surveillance]")] + "\n")
PY
  airport=(--airport "$PWD/$work/iad-close-parallels.toml")
fi
cpsat() { "$venv/bin/python" benches/peers/cpsat_runway.py --time-limit "$LIMIT" --workers "$WORKERS" "$@"; }

row() { # name, objective, rosa-exact.json|-, rosa-det.json, cpsat.json, published optimum|-
  python3 - "$@" <<'PY'
import json, sys
name, objective, exact, det, cp, published = sys.argv[1:]
def load(p):
    return json.load(open(p)) if p != "-" else None
e, d, c = load(exact), load(det), load(cp)
def value(r):
    o = r["objectives"]
    return o["makespan_s"] if objective == "makespan" else o["et_cost"]
cols = [f"{name:<22}", f"{c['flights']:>4}", f"{c['runways']:>2}"]
p = 2 if objective == "et-cost" else 1  # OR-Library weights have two decimals
if e:
    x = e["exact"]
    if x["value"] is None:  # no schedule keeps every due time
        status = "infeas" if x["proven"] else "open"
        cols.append(f"{'-':>9} {'-':>9} {status:>6} {e['elapsed_ms']:>8.0f}")
    else:
        lb = x["lower_bound"]
        cols.append(f"{value(e):>9.{p}f} {lb:>9.{p}f} {'proven' if x['proven'] else 'open':>6} {e['elapsed_ms']:>8.0f}")
else:
    cols.append(f"{'-':>9} {'-':>9} {'-':>6} {'-':>8}")
cols.append(f"{value(d):>9.{p}f} {d['elapsed_ms']:>8.0f}")
cv = "-" if c["value"] is None else f"{c['value']:.{p}f}"
cb = "-" if c["bound"] is None else f"{c['bound']:.{p}f}"
cols.append(f"{cv:>9} {cb:>9} {c['status']:>8} {c['wall_s'] * 1000:>8.0f}")
cols.append(f"{published:>9}")
# When CP-SAT first matched rosa's value (deterministic), from its improving solutions.
reached = [t for t, v in c.get("incumbents", []) if v <= value(d) + 1e-6]
cols.append(f"{reached[0] * 1000:>8.0f}" if reached else f"{'-':>8}")
print(" | ".join(cols))
PY
}

printf '%-22s | %4s %2s | %9s %9s %6s %8s | %9s %8s | %9s %9s %8s %8s | %9s | %8s\n' instance n R \
  'exact' 'bound' '' 'ms' 'determ.' 'ms' 'CP-SAT' 'bound' 'status' 'ms' 'published' 'cp=det@ms'
for s in $SCENARIOS; do
  for seed in $SEEDS; do
    for w in $WINDOWS; do
      base="$work/$label-s$s-$seed-w$w"
      "$ROSA" generate scenario "${airport[@]}" --scenario "$s" --seed "$seed" --window "$w" \
        --out "$base.json" >/dev/null 2>&1
      "$ROSA" resolve --instance "$base.json" --out "$base.resolved.json"
      "$ROSA" optimize --instance "$base.json" --method exact --json > "$base.exact.json" || true
      "$ROSA" optimize --instance "$base.json" --method deterministic --objective makespan \
        --budget-evals 200000 --json > "$base.det.json" || true
      cpsat --instance "$base.resolved.json" --objective makespan > "$base.cpsat.json"
      row "$label s$s seed $seed w$w" makespan "$base.exact.json" "$base.det.json" "$base.cpsat.json" -
    done
  done
done
if [ "$AIRLAND" = 1 ]; then
  data=../shared/data/airland
  python3 - "$data/README.md" <<'PY' > "$work/airland-optima.txt"
import sys
for line in open(sys.argv[1]):
    cells = [c.strip() for c in line.strip().strip("|").split("|")]
    if cells and cells[0].startswith("airland"):
        for runways, c in enumerate(cells[2:], start=1):
            try:
                print(cells[0], runways, float(c))
            except ValueError:
                pass
PY
  while read -r name runways optimum; do
    base="$work/$name-r$runways"
    "$ROSA" resolve --instance "$data/$name.txt" --runways "$runways" --out "$base.resolved.json"
    "$ROSA" optimize --instance "$data/$name.txt" --runways "$runways" --method exact \
      --json > "$base.exact.json" || true
    "$ROSA" optimize --instance "$data/$name.txt" --runways "$runways" --method deterministic \
      --budget-evals 50000 --json > "$base.det.json" || true
    cpsat --instance "$base.resolved.json" --objective et-cost > "$base.cpsat.json"
    row "$name ${runways}rw" et-cost "$base.exact.json" "$base.det.json" "$base.cpsat.json" "$optimum"
  done < "$work/airland-optima.txt"
fi
# One row per runway count of LARGE_RUNWAYS: rosa deterministic and CP-SAT on an airland file.
large_rows() { # instance file, row name
  for runways in $LARGE_RUNWAYS; do
    base="$work/$2-r$runways"
    "$ROSA" resolve --instance "$1" --runways "$runways" --out "$base.resolved.json"
    "$ROSA" optimize --instance "$1" --runways "$runways" --method exact \
      --json > "$base.exact.json" || true
    "$ROSA" optimize --instance "$1" --runways "$runways" --method deterministic \
      --budget-evals "$LARGE_EVALS" --seed 1 --json > "$base.det.json" || true
    cpsat --instance "$base.resolved.json" --objective et-cost > "$base.cpsat.json"
    row "$2 ${runways}rw" et-cost "$base.exact.json" "$base.det.json" "$base.cpsat.json" -
  done
}
for planes in $LARGE; do
  instance="$work/gen$planes.txt"
  "$ROSA" generate airland --planes "$planes" --seed 1 --out "$instance" >/dev/null
  large_rows "$instance" "gen$planes"
done
for file in $FILES; do
  large_rows "$file" "$(basename "$file" .txt)"
done
