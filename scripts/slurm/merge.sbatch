#!/usr/bin/env bash
# The step after a sharded generation: `apparatus merge` joins the shard folders into one
# stimulus set (verifying every file's hash), then checks that the set holds every stimulus of
# the protocol. scripts/slurm/submit queues it with --dependency=afterok:<array job>, so it
# starts only when every shard task has succeeded.
#
# Environment: APPARATUS, PROTOCOL, SHARDS, SHARD_ROOT as for generate.sbatch, and
#   OUT     the merged stimulus-set folder (must not exist yet)
#   EXTRA   protocol options shared with the shards (--allow-outside-paths)
#SBATCH --job-name=apparatus-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --mem=1G
#SBATCH --time=60
#SBATCH --output=apparatus-merge-%j.log
set -euo pipefail

: "${APPARATUS:?set APPARATUS to the apparatus binary}"
: "${PROTOCOL:?set PROTOCOL to the protocol file}"
: "${SHARDS:?set SHARDS to the number of shards}"
: "${SHARD_ROOT:?set SHARD_ROOT to the folder of the shard folders}"
: "${OUT:?set OUT to the merged stimulus-set folder}"

shards=()
for ((i = 1; i <= SHARDS; i++)); do
  [ -f "$SHARD_ROOT/shard-$i/manifest.json" ] || {
    echo "apparatus-merge: shard $i/$SHARDS has no manifest ($SHARD_ROOT/shard-$i); resubmit its task" >&2
    exit 1
  }
  shards+=("$SHARD_ROOT/shard-$i")
done

start=$(date +%s.%N)
"$APPARATUS" merge "$OUT" "${shards[@]}"

# Every stimulus of the protocol must be in the merged manifest (a shard that made fewer
# stimuli than its share would otherwise go unnoticed).
allow=()
case " ${EXTRA:-} " in *" --allow-outside-paths "*) allow=(--allow-outside-paths) ;; esac
missing=0
while IFS=, read -r id _; do
  grep -qF "\"$id\"" "$OUT/manifest.json" || { echo "apparatus-merge: missing stimulus $id" >&2; missing=$((missing + 1)); }
done < <("$APPARATUS" expand "$PROTOCOL" --format csv "${allow[@]}" | tail -n +2)
if [ "$missing" -gt 0 ]; then
  echo "apparatus-merge: $missing stimuli of the protocol are not in $OUT" >&2
  exit 1
fi
end=$(date +%s.%N)
awk -v a="$start" -v b="$end" -v n="$SHARDS" 'BEGIN { printf "apparatus-merge: %s shards merged and checked in %.2f s\n", n, b - a }'
