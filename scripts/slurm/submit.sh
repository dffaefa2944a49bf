#!/usr/bin/env bash
# Submits a yawdyn sweep to Slurm as N shards plus a merge job (see docs/cluster.md):
#
#   scripts/slurm/submit.sh CONFIG N OUTDIR [sbatch options...]
#
# The array job runs sweep.sbatch for shards 1..N (OUTDIR/shard-K); the merge job runs
# merge.sbatch with --dependency=afterok on the whole array and writes OUTDIR/merged. Prints
# the two job ids ("ARRAY_ID MERGE_ID"). Options after OUTDIR (--partition, --time, --account,
# --cpus-per-task, ...) go to both sbatch calls. The environment (YAWDYN, YAWDYN_KERNEL) is
# passed to the jobs.
set -euo pipefail

config=${1:?usage: submit.sh CONFIG N OUTDIR [sbatch options...]}
n=${2:?usage: submit.sh CONFIG N OUTDIR [sbatch options...]}
out=${3:?usage: submit.sh CONFIG N OUTDIR [sbatch options...]}
shift 3
here=$(cd "$(dirname "$0")" && pwd)
config=$(cd "$(dirname "$config")" && pwd)/$(basename "$config")
mkdir -p "$out"
out=$(cd "$out" && pwd)
export YAWDYN_KERNEL=${YAWDYN_KERNEL:-avx2}

array=$(sbatch --parsable --export=ALL --array="1-$n" --output="$out/shard-%a.log" \
  "$@" "$here/sweep.sbatch" "$config" "$out")
array=${array%%;*}
merge=$(sbatch --parsable --export=ALL --dependency="afterok:$array" --kill-on-invalid-dep=yes \
  --output="$out/merge.log" "$@" "$here/merge.sbatch" "$out" "$n")
merge=${merge%%;*}
echo "$array $merge"
