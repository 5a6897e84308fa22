#!/usr/bin/env bash
# Two builds of Scree on the peers' linear (or settle) scene, interleaved: OLD, NEW, OLD, NEW, ...
# for each repetition, size and thread count; medians and the NEW/OLD throughput ratio.
#   OLD=/path/to/old/scree [OLD_SCRIPT=/path/to/old/bench/linear.lua] bash bench/ab_linear.sh
#   SIZES="10000 50000" CORES="1 2" REPS=3 STEPS=10000 SCENE=linear|settle
# Writes OUT/ab_linear.csv and OUT/ab_linear.md. The machine should be otherwise idle.
set -u
REPO=$(cd "$(dirname "$0")/.." && pwd)
PEERS_DIR=${PEERS_DIR:-$REPO/../shared/peers}
OUT=${OUT:-$REPO/bench/results}
OLD=${OLD:?set OLD to the scree binary to compare against}
NEW=${NEW:-$REPO/build/scree}
OLD_SCRIPT=${OLD_SCRIPT:-$REPO/bench/linear.lua}
NEW_SCRIPT=${NEW_SCRIPT:-$REPO/bench/linear.lua}
SIZES=${SIZES:-"10000 50000"}
CORES=${CORES:-"1 2"}
REPS=${REPS:-3}
STEPS=${STEPS:-10000}
SCENE=${SCENE:-linear}
case $SCENE in linear) EXTRA="";; settle) EXTRA="--set model=hertz_mindlin";; *) echo "SCENE must be linear or settle" >&2; exit 2;; esac
WORK=$(mktemp -d -t scree-ab.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
mkdir -p "$OUT"
CSV=$OUT/ab_linear.csv
echo "scene,binary,N,cores,rep,loop_s,mps,load" > "$CSV"
box() { case $1 in 10000) echo "0.3 0.24";; 50000) echo "0.6 0.6";; 200000) echo "1.2 1.2";; esac; }
for n in $SIZES; do python3 "$PEERS_DIR/gen_scene.py" "$n" "$WORK/data.$n" > /dev/null || exit 1; done
run() {  # label binary script N cores rep
  local lx ly
  read -r lx ly < <(box "$4")
  local load
  load=$(cut -d' ' -f1 /proc/loadavg)
  local loop
  loop=$("$2" run "$3" --quiet --threads "$5" --out "$WORK/out" --set data="$WORK/data.$4" --set lx="$lx" --set ly="$ly" \
           --set steps="$STEPS" $EXTRA 2>&1 | awk '/^Loop time of/ { print $4 }')
  [ -n "$loop" ] || { echo "$1 N=$4 cores=$5 rep $6 failed" >&2; return 1; }
  local mps
  mps=$(awk -v s="$loop" -v n="$4" -v st="$STEPS" 'BEGIN { printf "%.3f", n * st / s / 1e6 }')
  echo "$SCENE,$1,$4,$5,$6,$loop,$mps,$load" >> "$CSV"
  printf '%-4s N=%-6s cores=%s rep %s: %8.2f s  %6.2f Mparticle-steps/s\n' "$1" "$4" "$5" "$6" "$loop" "$mps"
}
for rep in $(seq 1 "$REPS"); do
  for n in $SIZES; do
    for c in $CORES; do
      run old "$OLD" "$OLD_SCRIPT" "$n" "$c" "$rep"
      run new "$NEW" "$NEW_SCRIPT" "$n" "$c" "$rep"
    done
  done
done
python3 - "$CSV" "$OUT/ab_linear.md" <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keys = sorted({(r["scene"], int(r["N"]), int(r["cores"])) for r in rows})
out = ["| scene | N | cores | old Mparticle-steps/s (median) | new | new / old |", "|---|---|---|---|---|---|"]
for s, n, c in keys:
    med = {b: statistics.median(float(r["mps"]) for r in rows if r["binary"] == b and r["scene"] == s and int(r["N"]) == n and int(r["cores"]) == c)
           for b in ("old", "new")}
    out.append(f"| {s} | {n} | {c} | {med['old']:.2f} | {med['new']:.2f} | {med['new'] / med['old']:.3f} |")
loads = [float(r["load"]) for r in rows]
out.append(f"\n{len(rows) // 2} interleaved pairs; load average at the runs' starts {min(loads):.2f}-{max(loads):.2f}")
open(sys.argv[2], "w").write("\n".join(out) + "\n")
print("\n".join(out))
PY
