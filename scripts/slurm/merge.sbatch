#!/usr/bin/env bash
# The merge job of a sharded yawdyn sweep (see docs/cluster.md): joins OUTDIR/shard-1..N into
# OUTDIR/merged, byte-identical to the unsharded run. Submitted by submit.sh with
# --dependency=afterok on the shard array, so it starts only when every shard succeeded.
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/merge.sbatch OUTDIR N
#SBATCH --job-name=yawdyn-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

out=${1:?usage: sbatch merge.sbatch OUTDIR N}
n=${2:?usage: sbatch merge.sbatch OUTDIR N}
shards=()
for k in $(seq 1 "$n"); do shards+=("$out/shard-$k"); done
exec "${YAWDYN:-yawdyn}" merge "${shards[@]}" --out "$out/merged"
