#!/usr/bin/env python3
"""Reads the RESULT lines of benches/peers/run.sh and prints the comparison table (markdown).

usage: table.py RESULTS_FILE OUT_DIR
For each (variant, tool) the run with the least CPU time is shown; "max |dP|" is the largest
difference of the Poincare points (y and y') at W = 1.8 against the reference dump ref18.txt.
The ratios are to yawdyn on one thread computing what the peers compute (Poincare points only,
the --no-range rows) where that ran, else to its run with the window statistics.
"""
import os
import sys


def load(path):
    rows = []
    for line in open(path):
        if line.startswith("RESULT "):
            rows.append(dict(kv.split("=", 1) for kv in line.split()[1:]))
    return rows


def maxdiff(a, b):
    try:
        pa = [list(map(float, l.split())) for l in open(a)]
        pb = [list(map(float, l.split())) for l in open(b)]
    except OSError:
        return float("nan")
    if len(pa) != len(pb) or not pa:
        return float("nan")
    return max(max(abs(x - y) for x, y in zip(p, q)) for p, q in zip(pa, pb))


def main():
    rows, out = load(sys.argv[1]), sys.argv[2]
    ref = os.path.join(out, "ref18.txt")
    best = {}
    for r in rows:
        variant = r.get("variant") or {"rk4": "B", "dopri5": "A"}[r["method"]]
        # yawdyn rows: with or without the window statistics (range=true/false).
        key = (variant, r["tool"], r.get("threads", "1"), r.get("range", "true"))
        if key not in best or float(r["cpu_s"]) < float(best[key]["cpu_s"]):
            best[key] = dict(r, variant=variant)
    names = {
        ("B", "yawdyn"): "yawdyn RK4 kernel ({kernel}){what}",
        ("B", "boost"): "Boost.Odeint runge_kutta4",
        ("B", "scipy"): "numpy RK4, vectorized over Ω ({subset} of N, scaled)",
        ("A", "yawdyn"): "yawdyn DP5 kernel ({kernel}){what}",
        ("A", "boost"): "Boost.Odeint runge_kutta_dopri5 (dense output)",
        ("A", "scipy"): "scipy solve_ivp RK45 ({subset} of N, scaled)",
        ("B", "yawdyn-scalar"): "yawdyn scalar path, integrate::Rk4 ({n} points, one after the other)",
        ("A", "yawdyn-scalar"): "yawdyn scalar path, integrate::Dopri5 ({n} points, one after the other)",
    }
    print("| variant | program | threads | steps | CPU s | wall s | ns/step | CPU ratio to yawdyn | max abs dP at Ω=1.8 |")
    print("|---|---|---|---|---|---|---|---|---|")
    for variant in ["B", "A"]:
        # Ratios against yawdyn doing what the peers do (Poincaré points only) where it ran so.
        base = best.get((variant, "yawdyn", "1", "false")) or best.get((variant, "yawdyn", "1", "true"))
        order = lambda kv: (kv[0][1] != "yawdyn", kv[0][1], kv[0][2], kv[0][3] != "true")
        for (v, tool, th, rng), r in sorted(best.items(), key=order):
            if v != variant:
                continue
            what = "" if tool != "yawdyn" else (
                ", + mean and located extrema" if rng == "true" else ", Poincaré points only")
            fields = {k: r.get(k, "?") for k in ["kernel", "subset", "n"]}
            name = names[(v, tool)].format(what=what, **fields)
            ratio = float(r["cpu_s"]) / float(base["cpu_s"]) if base else float("nan")
            dump = os.path.join(out, f"{tool}_{variant}.txt")
            d = maxdiff(dump, ref)
            wall = r.get("wall_s", "")
            print(f"| {variant} | {name} | {th} | {int(r['steps']):.3e} | {float(r['cpu_s']):.3f} | "
                  f"{wall} | {float(r['ns_per_step']):.2f} | {ratio:.1f} | {d:.1e} |")


if __name__ == "__main__":
    main()
