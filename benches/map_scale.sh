#!/usr/bin/env bash
# The map figure of issue 12, end to end with the release binary: the 1000 x 1000 Omega x F map
# of configs/maps/scale/omega-F-1000.toml (RK4 200 steps/period, 500 + 200 periods, lambda1),
# or fewer rows of it. Prints one markdown row: cells, wall, CPU, ns per lane-step, max RSS and
# the size of map.csv. Run it on an otherwise idle machine for the wall time.
#
#   benches/map_scale.sh            # 10^5 cells (Y = 100 rows of F)
#   Y=1000 benches/map_scale.sh     # the full 10^6 cells (about 10 CPU-minutes)
#   BIN=path/to/yawdyn benches/map_scale.sh   # a binary built already (no cargo build)
set -euo pipefail
cd "$(dirname "$0")/.."
Y=${Y:-100}
OUT=${OUT:-target/map-scale}
if [ -z "${BIN:-}" ]; then
    cargo build --release --quiet
    BIN=target/release/yawdyn
fi
rm -rf "$OUT"
log=$(mktemp)
/usr/bin/time -v "$BIN" map configs/maps/scale/omega-F-1000.toml \
    --set "map.y.points=$Y" --out "$OUT" --quiet 2> "$log"
get() { grep -F "$1" "$log" | sed 's/.*: //'; }
wall=$(get "Elapsed (wall clock)")
user=$(get "User time (seconds)")
sys=$(get "System time (seconds)")
rss=$(get "Maximum resident set size")
cells=$((1000 * Y))
steps=$((cells * 700 * 200))
python3 - "$cells" "$wall" "$user" "$sys" "$rss" "$steps" "$(stat -c %s "$OUT/map.csv")" <<'PY'
import sys
cells, wall, user, sys_, rss, steps, size = sys.argv[1:]
h, m, s = (["0", "0"] + wall.split(":"))[-3:]
wall_s = float(h) * 3600 + float(m) * 60 + float(s)
cpu = float(user) + float(sys_)
print("| cells | wall | CPU (user+sys) | ns per lane-step (CPU) | max RSS | map.csv |")
print("|---|---|---|---|---|---|")
print(f"| {int(cells):,} | {wall_s:.1f} s | {cpu:.1f} s | {cpu / int(steps) * 1e9:.2f} | "
      f"{int(rss) / 1024:.0f} MB | {int(size) / 1e6:.0f} MB |")
PY
rm -f "$log"
