#!/usr/bin/env bash
# One task of a sharded stimulus generation: `apparatus generate --shard I/N` for I =
# SLURM_ARRAY_TASK_ID. scripts/slurm/submit fills in the array, the cores, the memory and the
# time from `apparatus plan-cluster`; the lines below are only the defaults of a bare
#   sbatch --array=1-N --export=ALL,APPARATUS=...,PROTOCOL=...,SHARDS=N,SHARD_ROOT=... generate.sbatch
#
# Environment (all required but PREVIEW and EXTRA):
#   APPARATUS   the apparatus binary, on a path every node sees
#   PROTOCOL    the protocol file; what it references lies in its folder, or in assets/
#               (the source tree's, or APPARATUS_ASSETS)
#   SHARDS      N, the number of tasks in the array
#   SHARD_ROOT  folder for the shard folders shard-1 .. shard-N (a shared file system)
#   PREVIEW     1: generate --preview
#   EXTRA       more generate options (--allow-outside-paths, --jobs 2)
#
# A task that is killed (time limit, node failure) loses only the stimulus it was making:
# submitting the same task again resumes its shard folder.
#SBATCH --job-name=apparatus-generate
#SBATCH --array=1-1
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=60
#SBATCH --output=apparatus-generate-%A_%a.log
set -euo pipefail

: "${APPARATUS:?set APPARATUS to the apparatus binary}"
: "${PROTOCOL:?set PROTOCOL to the protocol file}"
: "${SHARDS:?set SHARDS to the number of array tasks}"
: "${SHARD_ROOT:?set SHARD_ROOT to the folder for the shard folders}"
index=${SLURM_ARRAY_TASK_ID:?generate.sbatch runs as a job array (sbatch --array=1-N)}
cpus=${SLURM_CPUS_PER_TASK:-1}

args=("$PROTOCOL" --shard "$index/$SHARDS" --out "$SHARD_ROOT/shard-$index" --threads "$cpus"
      --no-contact-sheet)
[ "${PREVIEW:-0}" = 1 ] && args+=(--preview)
# shellcheck disable=SC2206  # EXTRA is a list of options, split on spaces on purpose
[ -n "${EXTRA:-}" ] && args+=($EXTRA)

echo "apparatus-task: shard $index/$SHARDS on $(hostname -s), $cpus core(s), job ${SLURM_ARRAY_JOB_ID:-?}_$index"
start=$(date +%s.%N)
# Peak memory, when GNU time is there to measure it (Debian's `time` package).
if [ -x /usr/bin/time ]; then
  /usr/bin/time -f "apparatus-task: peak resident memory %M KiB" "$APPARATUS" generate "${args[@]}"
else
  "$APPARATUS" generate "${args[@]}"
fi
end=$(date +%s.%N)
awk -v a="$start" -v b="$end" -v t="$index/$SHARDS" 'BEGIN { printf "apparatus-task: shard %s done in %.2f s\n", t, b - a }'
