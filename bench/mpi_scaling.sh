#!/usr/bin/env bash
# MPI scaling of a study: the same study on one MPI rank and on two, one worker
# thread per rank, timed in turn (one, two, one, two, ...) so that a machine whose speed drifts
# slows both alike; prints each run's wall time, the medians and their ratio, and checks that
# both give the same records (every field but the timings).
#   bench/mpi_scaling.sh [REPETITIONS=4] [STUDY=bench/mpi-scaling.json] [KINETUNE=build/kinetune]
set -euo pipefail
cd "$(dirname "$0")/.."
reps="${1:-4}"
study="${2:-bench/mpi-scaling.json}"
cli="${3:-build/kinetune}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
run() {  # ranks -> wall seconds
  rm -rf "$out/r$1"
  local start end
  start=$(date +%s.%N)
  mpirun -n "$1" "$cli" study "$study" --jobs 1 --quiet --no-report -o "$out/r$1" >/dev/null 2>&1
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}
one=() two=()
for ((r = 0; r < reps; ++r)); do
  one+=("$(run 1)")
  two+=("$(run 2)")
  printf 'repetition %d: 1 rank %.2f s, 2 ranks %.2f s\n' "$((r + 1))" "${one[-1]}" "${two[-1]}"
done
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
m1=$(median "${one[@]}")
m2=$(median "${two[@]}")
printf 'median: 1 rank %.2f s, 2 ranks %.2f s, speed-up %.3f (expected >= 1.8)\n' "$m1" "$m2" \
  "$(echo "$m1 / $m2" | bc -l)"
strip() { python3 -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])][1:]  # the header names the machine
for r in sorted(rows, key=lambda r: r["key"]):
    r.pop("wall_time_s", None)
    print(json.dumps(r, sort_keys=True))' "$1"; }
if diff <(strip "$out/r1/results.jsonl") <(strip "$out/r2/results.jsonl") >/dev/null; then
  echo "records: identical on 1 and 2 ranks"
else
  echo "records: DIFFER between 1 and 2 ranks" >&2
  exit 1
fi
