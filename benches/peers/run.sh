#!/usr/bin/env bash
# rosa's Tabu/Scatter Search and pymoo's NSGA-II side by side on the noisy benchmarks, with the
# same budget, noise and quality measure (rosa scores both). Not part of `cargo test`.
# Installs pymoo into target/peers-venv (pip only). Settings via the environment:
#   RUNS=30 EVALS=10000 NOISE="0.01 0.05 0.1 0.15 0.2" PROBLEMS="ff2 zdt3-2 ff3 zdt3-30"
set -euo pipefail
cd "$(dirname "$0")/../.."
RUNS=${RUNS:-30}
EVALS=${EVALS:-10000}
NOISE=${NOISE:-"0.01 0.05 0.1 0.15 0.2"}
PROBLEMS=${PROBLEMS:-"ff2 zdt3-2 ff3 zdt3-30"}
venv=target/peers-venv
[ -x "$venv/bin/python" ] || python3 -m venv "$venv"
"$venv/bin/python" -c "import pymoo" 2>/dev/null || "$venv/bin/pip" install -q pymoo
cargo build --release -q
rosa=target/release/rosa
work=target/peers
mkdir -p "$work"
printf '%-8s %6s | %9s %7s %9s | %9s %7s %9s\n' problem 'σ²' 'rosa HV' '± sd' 'ms/run' 'NSGA-II' '± sd' 'ms/run'
for p in $PROBLEMS; do
  for s in $NOISE; do
    "$rosa" bench moo --problem "$p" --noise "$s" --evals "$EVALS" --runs "$RUNS" --json > "$work/rosa.json"
    "$venv/bin/python" benches/peers/pymoo_nsga2.py --problem "$p" --noise "$s" --evals "$EVALS" --runs "$RUNS" \
      --out "$work/nsga2-solutions.json" > "$work/nsga2-time.json"
    "$rosa" bench score --problem "$p" --solutions "$work/nsga2-solutions.json" > "$work/nsga2.json"
    python3 - "$p" "$s" "$work" <<'PY'
import json, sys
p, s, work = sys.argv[1], float(sys.argv[2]), sys.argv[3]
r = json.load(open(f"{work}/rosa.json"))[0]
n = json.load(open(f"{work}/nsga2.json"))
t = json.load(open(f"{work}/nsga2-time.json"))
print(f"{p:<8} {s:6.2f} | {r['hv_ratio_mean']:9.3f} {r['hv_ratio_sd']:7.3f} {r['ms_per_run']:9.1f} | "
      f"{n['hv_ratio_mean']:9.3f} {n['hv_ratio_sd']:7.3f} {t['ms_per_run']:9.1f}")
PY
  done
done
