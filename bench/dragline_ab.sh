#!/usr/bin/env bash
# Wall time of the dragline drag (scenarios/dragline.lua) for two builds of Scree, interleaved
# REPS times on a cached bed: the drag's own cost (wall s per simulated s, from each run's
# report), its phases, and the medians side by side. The tile and bed are built once per build,
# by its first run, and every later run restores it, so the runs differ only in the binary.
#   OLD=/path/to/old/scree bash bench/dragline_ab.sh               # size small, 0.1 s of drag, 3 reps
#   OLD=... NEW=build/scree SIZE=full TIME=0.02 REPS=2 THREADS=2 bash bench/dragline_ab.sh
# Writes OUT/dragline_ab.csv and OUT/dragline_ab.md. The machine should be otherwise idle.
set -u
REPO=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$REPO/bench/results}
OLD=${OLD:?set OLD to the scree binary to compare against}
NEW=${NEW:-$REPO/build/scree}
SIZE=${SIZE:-small}
TIME=${TIME:-0.1}
REPS=${REPS:-3}
THREADS=${THREADS:-2}
if [ -z "${CACHE:-}" ]; then CACHE=$(mktemp -d -t scree-dragline-ab.XXXXXX); trap 'rm -rf "$CACHE"' EXIT; fi
# one cache folder per build: two builds with different checkpoint formats cannot share a bed
# (a build refuses the other's file); with the same physics both build the same bed
mkdir -p "$CACHE/old" "$CACHE/new"
mkdir -p "$OUT"
CSV=$OUT/dragline_ab.csv
echo "binary,rep,wall_per_second,load" > "$CSV"
run() {  # binary label rep
  local d
  d=$(mktemp -d -t scree-ab-run.XXXXXX)
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  "$1" run "$REPO/scenarios/dragline.lua" --quiet --threads "$THREADS" --set size="$SIZE" --set time="$TIME" --set pictures=0 \
    --set cache="$CACHE/$2" --out "$d" > "$d/log.txt" 2>&1 || { echo "$2 run $3 failed: $d/log.txt" >&2; exit 1; }
  local wps
  wps=$(awk '$1 == "wall_per_second" { print $2 }' "$d/dragline_report.txt")
  echo "$2,$3,$wps,$load" >> "$CSV"
  grep "^phases" "$d/dragline_report.txt" | sed "s/^/$2 rep $3: /"
  rm -rf "$d"
}
for rep in $(seq 1 "$REPS"); do
  run "$OLD" old "$rep"
  run "$NEW" new "$rep"
done
python3 - "$CSV" "$OUT/dragline_ab.md" "$SIZE" "$TIME" "$THREADS" <<'EOF'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
med = {b: statistics.median(float(r["wall_per_second"]) for r in rows if r["binary"] == b) for b in ("old", "new")}
with open(sys.argv[2], "w") as f:
    f.write(f"dragline drag, size {sys.argv[3]}, {sys.argv[4]} s, {sys.argv[5]} threads, {len(rows) // 2} interleaved reps\n\n")
    f.write("| build | runs (wall s per simulated s) | median |\n|---|---|---|\n")
    for b in ("old", "new"):
        f.write(f"| {b} | {', '.join(r['wall_per_second'] for r in rows if r['binary'] == b)} | {med[b]:.1f} |\n")
    f.write(f"\nnew / old: {med['new'] / med['old']:.2f} (speed-up {med['old'] / med['new']:.2f}x)\n")
print(open(sys.argv[2]).read())
EOF
