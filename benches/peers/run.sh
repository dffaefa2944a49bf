#!/usr/bin/env bash
# Workload BIF measured side by side: yawdyn's lane-batched kernels (examples/bif.rs), a small
# Boost.Odeint program and scipy/numpy, run alternately, then one table (markdown) on stdout.
#
#   benches/peers/run.sh                 # N = 1000, 3 alternating rounds
#   N=200 ROUNDS=1 benches/peers/run.sh  # quicker
#
# Variant B: RK4, 200 steps per forcing period; variant A: Dormand-Prince 5(4),
# rtol = atol = 1e-9. yawdyn variant B runs twice per round: with the window mean and the
# located extrema of y (what `yawdyn sweep` writes) and with the Poincare points only
# (--no-range, the same output as the peers). 500 transient + 200 recorded periods from rest. yawdyn runs on one thread
# (RAYON_NUM_THREADS=1) for the CPU figures, plus once on all threads for the wall time.
# scipy/numpy integrate a few points of the grid and are scaled to N (SCIPY_A, SCIPY_B).
# yawdyn's scalar path (examples/bif_scalar.rs: integrate::Rk4 / Dopri5, one point after the
# other, as Boost's program runs) integrates SCALAR_N points (default N; 0 skips it), per step
# against Boost.
# The reference for the accuracy column is Boost's runge_kutta_fehlberg78 at rtol = atol = 1e-13.
set -euo pipefail
cd "$(dirname "$0")/../.."
N=${N:-1000}
ROUNDS=${ROUNDS:-3}
SCIPY_A=${SCIPY_A:-4}
SCIPY_B=${SCIPY_B:-100}
SCALAR_N=${SCALAR_N:-$N}
OUT=${OUT:-target/peers}
mkdir -p "$OUT"
RES="$OUT/results.txt"
: > "$RES"

if [ ! -f /usr/include/boost/numeric/odeint.hpp ]; then
  echo "installing libboost-dev" >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libboost-dev >&2
fi
if ! python3 -c "import numpy, scipy" 2>/dev/null; then
  echo "installing numpy scipy" >&2
  python3 -m pip install -q numpy scipy >&2
fi

cargo build --release --example bif --example bif_scalar >&2
BIF=target/release/examples/bif
SCALAR=target/release/examples/bif_scalar
g++ -O3 -march=native -DNDEBUG -o "$OUT/bif_odeint" benches/peers/bif_odeint.cpp
ODE="$OUT/bif_odeint"

"$ODE" --method rkf78 --n 1 --omega 1.8 --tol 1e-13 --dump "$OUT/ref18.txt" >&2

for round in $(seq "$ROUNDS"); do
  echo "round $round/$ROUNDS" >&2
  RAYON_NUM_THREADS=1 "$BIF" --variant B --n "$N" --dump "$OUT/yawdyn_B.txt" | tee -a "$RES" >&2
  RAYON_NUM_THREADS=1 "$BIF" --variant B --n "$N" --no-range | tee -a "$RES" >&2
  "$ODE" --method rk4 --n "$N" --dump "$OUT/boost_B.txt" | tee -a "$RES" >&2
  RAYON_NUM_THREADS=1 "$BIF" --variant A --n "$N" --dump "$OUT/yawdyn_A.txt" | tee -a "$RES" >&2
  "$ODE" --method dopri5 --n "$N" --tol 1e-9 --dump "$OUT/boost_A.txt" | tee -a "$RES" >&2
  if [ "$SCALAR_N" -gt 0 ]; then
    "$SCALAR" --variant B --n "$SCALAR_N" --dump "$OUT/yawdyn-scalar_B.txt" | tee -a "$RES" >&2
    "$SCALAR" --variant A --n "$SCALAR_N" --dump "$OUT/yawdyn-scalar_A.txt" | tee -a "$RES" >&2
  fi
done
"$BIF" --variant B --n "$N" | tee -a "$RES" >&2
"$BIF" --variant A --n "$N" | tee -a "$RES" >&2
python3 benches/peers/bif_scipy.py --variant B --n "$N" --subset "$SCIPY_B" --dump "$OUT/scipy_B.txt" | tee -a "$RES" >&2
python3 benches/peers/bif_scipy.py --variant A --n "$N" --subset "$SCIPY_A" --dump "$OUT/scipy_A.txt" | tee -a "$RES" >&2

echo "machine: $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)"
python3 benches/peers/table.py "$RES" "$OUT"
