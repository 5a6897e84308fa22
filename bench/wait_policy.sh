#!/usr/bin/env bash
# How Scree's two threads wait between parallel loops (OMP_WAIT_POLICY), on the peers' linear scene
# at N = 10 000 (bench/linear.lua): one thread; two threads that sleep at once (Scree's default,
# passive) and two that spin (active); then the two policies again beside a competing job (one
# `yes` process at the same priority). REPS interleaved repetitions, medians; also the cost of
# one empty parallel region under each policy. Writes OUT/wait_policy.md.
#   REPS=3 STEPS=4000 bash bench/wait_policy.sh
set -eu
REPO=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$REPO/bench/results}
PEERS_DIR=${PEERS_DIR:-$REPO/../shared/peers}
REPS=${REPS:-3}
STEPS=${STEPS:-4000}
SCREE=${SCREE:-$REPO/build/scree}
WORK=$(mktemp -d -t scree-wait.XXXXXX)
trap 'rm -rf "$WORK"; [ -z "${HOG:-}" ] || kill "$HOG" 2>/dev/null || true' EXIT
python3 "$PEERS_DIR/gen_scene.py" 10000 "$WORK/data.10000" > /dev/null
CPUS=$(nproc)
mkdir -p "$OUT"
# one run: the loop time Scree reports; its log (with the phases' shares) kept as WORK/TAG.N.log
RUN=0
loop() {  # threads policy tag
  RUN=$((RUN + 1))
  OMP_WAIT_POLICY=$2 "$SCREE" run "$REPO/bench/linear.lua" --threads "$1" --set data="$WORK/data.10000" --set lx=0.3 --set ly=0.24 \
    --set steps="$STEPS" > "$WORK/$3.$RUN.log" 2>&1
  sed -n 's/^Loop time of \([0-9.]*\) .*/\1/p' "$WORK/$3.$RUN.log"
}
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
# the cost of one parallel region: a tiny OpenMP program
cat > "$WORK/region.cpp" <<'EOF'
#include <omp.h>
#include <chrono>
#include <cstdio>
int main() {
  const int R = 20000;
  static double a[2 * 4096];
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < R; ++r) {
#pragma omp parallel num_threads(2)
    a[omp_get_thread_num() * 4096] += 1;
  }
  std::printf("%.2f\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / R * 1e6);
}
EOF
g++ -O2 -fopenmp -o "$WORK/region" "$WORK/region.cpp"
one=() pas=() act=() hpas=() hact=() rpas=() ract=()
for r in $(seq "$REPS"); do
  one+=("$(loop 1 passive one)")
  pas+=("$(loop 2 passive passive)")
  act+=("$(loop 2 active active)")
  rpas+=("$(OMP_WAIT_POLICY=passive "$WORK/region")")
  ract+=("$(OMP_WAIT_POLICY=active "$WORK/region")")
done
yes > /dev/null &
HOG=$!
for r in $(seq "$REPS"); do
  hpas+=("$(loop 2 passive hog_passive)")
  hact+=("$(loop 2 active hog_active)")
done
kill "$HOG"
HOG=""
m() { printf '%s\n' "$@" | median; }
M1=$(m "${one[@]}") MP=$(m "${pas[@]}") MA=$(m "${act[@]}") HP=$(m "${hpas[@]}") HA=$(m "${hact[@]}")
rate() { echo "$1" | awk -v n=10000 -v s="$STEPS" '{printf "%.2f", n * s / $1 / 1e6}'; }
{
  echo "# Two threads waiting: passive against active"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $CPUS CPUs; the linear scene, N = 10 000, $STEPS steps; $REPS interleaved repetitions, medians (bench/wait_policy.sh)."
  echo
  echo "| run | loop, s | Mparticle-steps/s | over one thread |"
  echo "|---|---|---|---|"
  echo "| one thread | $M1 | $(rate "$M1") | 1.00x |"
  echo "| two threads, passive (the default) | $MP | $(rate "$MP") | $(echo "$M1 $MP" | awk '{printf "%.2f", $1 / $2}')x |"
  echo "| two threads, active | $MA | $(rate "$MA") | $(echo "$M1 $MA" | awk '{printf "%.2f", $1 / $2}')x |"
  echo "| two threads, passive, beside a competing job | $HP | $(rate "$HP") | $(echo "$M1 $HP" | awk '{printf "%.2f", $1 / $2}')x |"
  echo "| two threads, active, beside a competing job | $HA | $(rate "$HA") | $(echo "$M1 $HA" | awk '{printf "%.2f", $1 / $2}')x |"
  echo
  echo "One empty parallel region of two threads: $(m "${rpas[@]}") µs passive, $(m "${ract[@]}") µs active."
  echo
  echo "Each phase's wall time per step, µs (medians; from the runs' w:timers() shares of the loop time):"
  echo
  python3 - "$WORK" "$STEPS" <<'PY'
import glob, os, re, statistics, sys
work, steps = sys.argv[1], int(sys.argv[2])
tags = [("one", "one thread"), ("passive", "two, passive"), ("active", "two, active")]
per = {}
for tag, _ in tags:
    for path in glob.glob(os.path.join(work, tag + ".*.log")):
        text = open(path).read()
        loop = float(re.search(r"^Loop time of ([0-9.]+)", text, re.M).group(1))
        shares = re.search(r"^Phases: (.*)$", text, re.M).group(1)
        for k, v in re.findall(r"(\w+) (\d+)%", shares):
            per.setdefault(k, {}).setdefault(tag, []).append(loop * int(v) / 100 / steps * 1e6)
print("| phase | " + " | ".join(label for _, label in tags) + " | speed-up, active |")
print("|---|" + "---|" * (len(tags) + 1))
for k, d in per.items():
    if max(statistics.median(v) for v in d.values()) < 5:
        continue
    med = [statistics.median(d[t]) for t, _ in tags]
    print("| %s | %s | %.2fx |" % (k, " | ".join("%.0f" % x for x in med), med[0] / med[2] if med[2] > 0 else float("nan")))
PY
} > "$OUT/wait_policy.md"
cat "$OUT/wait_policy.md"
