#!/usr/bin/env bash
# One shard of a yawdyn sweep, as a task of a Slurm job array (see docs/cluster.md).
#
#   sbatch --array=1-N scripts/slurm/sweep.sbatch CONFIG OUTDIR
#
# Task K of the array computes shard K/N of the grid (N = the array's task count) into
# OUTDIR/shard-K. The run is resumable: a task that is requeued or resubmitted continues its
# shard (--resume) instead of starting it again. The kernel is pinned (YAWDYN_KERNEL, default
# avx2) so that every node rounds the same way; `yawdyn merge` refuses shards of mixed kernels.
#
# Environment: YAWDYN (the binary, default `yawdyn` on PATH), YAWDYN_COMMAND (sweep, map or
# basins; default sweep), YAWDYN_KERNEL (avx2, sse2, avx512, portable or reference),
# YAWDYN_SHARDS (N, default SLURM_ARRAY_TASK_COUNT).
#SBATCH --job-name=yawdyn-sweep
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -euo pipefail

config=${1:?usage: sbatch --array=1-N sweep.sbatch CONFIG OUTDIR}
out=${2:?usage: sbatch --array=1-N sweep.sbatch CONFIG OUTDIR}
k=${SLURM_ARRAY_TASK_ID:?run as a task of a job array (sbatch --array=1-N)}
n=${YAWDYN_SHARDS:-${SLURM_ARRAY_TASK_COUNT:?set YAWDYN_SHARDS}}
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}

cmd=${YAWDYN_COMMAND:-sweep}
case $cmd in
  sweep | map | basins) ;;
  *) echo "YAWDYN_COMMAND=$cmd: must be sweep, map or basins" >&2; exit 2 ;;
esac

exec "${YAWDYN:-yawdyn}" --set "$cmd.kernel=${YAWDYN_KERNEL:-avx2}" \
  "$cmd" "$config" --shard "$k/$n" --out "$out/shard-$k" --resume
