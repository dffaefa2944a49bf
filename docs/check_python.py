#!/usr/bin/env python3
"""Runs the Python snippets of docs/python.md against freshly produced yawdyn outputs.

    python3 docs/check_python.py [--bin target/debug/yawdyn] [--keep DIR]

1. Runs yawdyn on one shipped config per kind of output (JOBS) into DIR/out/<config name>/,
   the layout of the default output directories the page's paths name.
2. Runs every ```python block of docs/python.md in order, in one namespace (the blocks build
   on each other like notebook cells), with DIR as the working directory, warnings as errors
   and the matplotlib Agg backend.
3. Checks that every CSV file the runs wrote was loaded by the page with both pandas and
   polars, with typed columns (no pandas `object` column; no polars text column but `reason`),
   and that the figures the page saves exist.

Exit status 0 when all of this holds, 1 otherwise (with the failing block's line in the page).
Needs pandas, polars and matplotlib (.ci/python installs them in a venv).
"""

import argparse
import contextlib
import io
import os
import re
import subprocess
import sys
import tempfile
import traceback
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PAGE = ROOT / "docs" / "python.md"

# One config per kind of output: together they write every CSV file the tool has.
JOBS = [
    ("sweep", "configs/paper/fig6b.toml"),
    ("sweep", "configs/paper/fig5a.toml"),
    ("sweep", "configs/seas/montecarlo-hs.toml"),
    ("hbm", "configs/paper/fig3.toml"),
    ("simulate", "configs/paper/fig5bcd.toml"),
    ("simulate", "configs/paper/table2.toml"),
    ("turn", "configs/abkowitz/turn-unstable.toml"),
    ("trial", "configs/abkowitz/trial-paper.toml"),
    ("compare", "configs/abkowitz/compare-paper.toml"),
]

# Runs with options: (command, config, output folder name, extra arguments).
EXTRA_JOBS = [
    ("sweep", "configs/paper/fig6b.toml", "fig6b-distinct", ["--set", "output.poincare=distinct"]),
]

# Figures the page saves (relative to the working directory).
FIGURES = ["fig6b-bifurcation.png", "fig3-frequency-response.png"]

# Free-text columns: the only ones allowed to stay text.
TEXT_COLUMNS = {"reason"}


def python_blocks(text):
    """(first line number, code) of every ```python block."""
    blocks = []
    for m in re.finditer(r"^```python\n(.*?)^```$", text, flags=re.S | re.M):
        line = text.count("\n", 0, m.start(1)) + 1
        blocks.append((line, m.group(1)))
    return blocks


def produce(binary, workdir):
    jobs = [(command, config, Path(config).stem, []) for command, config in JOBS] + EXTRA_JOBS
    for command, config, name, extra in jobs:
        out = workdir / "out" / name
        run = subprocess.run(
            [str(binary), command, config, "--quiet", "--out", str(out), *extra],
            cwd=ROOT,
            capture_output=True,
            text=True,
        )
        if run.returncode != 0:
            sys.exit(f"yawdyn {command} {config} failed ({run.returncode}):\n{run.stderr}")


def record_reads(pd, pl, reads):
    """Wraps pandas.read_csv and polars.read_csv to record what each file was read as."""
    pd_read, pl_read = pd.read_csv, pl.read_csv

    def pandas_read(path, *args, **kwargs):
        frame = pd_read(path, *args, **kwargs)
        if kwargs.get("nrows") != 0:
            reads.append(("pandas", Path(path).resolve(), frame))
        return frame

    def polars_read(path, *args, **kwargs):
        frame = pl_read(path, *args, **kwargs)
        if kwargs.get("n_rows") != 0:
            reads.append(("polars", Path(path).resolve(), frame))
        return frame

    pd.read_csv, pl.read_csv = pandas_read, polars_read


def untyped_columns(library, frame, pl):
    if library == "pandas":
        return [c for c, t in frame.dtypes.items() if t == object and c not in TEXT_COLUMNS]
    return [c for c, t in frame.schema.items() if t == pl.String and c not in TEXT_COLUMNS]


def main():
    default_bin = ROOT / "target" / "debug" / "yawdyn"
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", type=Path, default=default_bin, help="the yawdyn binary")
    ap.add_argument("--keep", type=Path, help="work in this directory and keep it")
    args = ap.parse_args()
    if not args.bin.is_file():
        sys.exit(f"{args.bin}: no such binary (cargo build first, or --bin)")

    os.environ["MPLBACKEND"] = "Agg"
    import pandas as pd
    import polars as pl

    with tempfile.TemporaryDirectory(prefix="yawdyn-python-") as tmp:
        workdir = args.keep.resolve() if args.keep else Path(tmp)
        workdir.mkdir(parents=True, exist_ok=True)
        produce(args.bin.resolve(), workdir)

        reads = []
        record_reads(pd, pl, reads)
        blocks = python_blocks(PAGE.read_text(encoding="utf-8"))
        if not blocks:
            sys.exit(f"{PAGE}: no python blocks")
        namespace = {"__name__": "__main__"}
        os.chdir(workdir)
        for line, code in blocks:
            # Pad so that tracebacks give the line number in the page.
            source = "\n" * (line - 1) + code
            printed = io.StringIO()
            with warnings.catch_warnings(), contextlib.redirect_stdout(printed):
                warnings.simplefilter("error")
                try:
                    exec(compile(source, str(PAGE), "exec"), namespace)
                except Exception:
                    failed = traceback.format_exc()
                else:
                    failed = None
            if failed:
                print(printed.getvalue() + failed, file=sys.stderr)
                sys.exit(f"{PAGE.name}: the block at line {line} failed")

        failures = []
        written = sorted(p.resolve() for p in (workdir / "out").glob("*/*.csv"))
        for library in ("pandas", "polars"):
            loaded = {path for lib, path, _ in reads if lib == library}
            for path in written:
                if path not in loaded:
                    failures.append(f"{path.relative_to(workdir)} is not loaded with {library}")
        for library, path, frame in reads:
            bad = untyped_columns(library, frame, pl)
            if bad:
                failures.append(f"{library} reads {path.name} with untyped columns {bad}")
        for fig in FIGURES:
            if not (workdir / fig).is_file() or (workdir / fig).stat().st_size == 0:
                failures.append(f"{fig} was not drawn")
        os.chdir(ROOT)
        if failures:
            print("\n".join(failures), file=sys.stderr)
            sys.exit(1)
        print(
            f"docs/python.md: {len(blocks)} blocks ran; {len(written)} CSV files "
            f"loaded with pandas and polars; {len(FIGURES)} figures drawn"
        )


if __name__ == "__main__":
    main()
