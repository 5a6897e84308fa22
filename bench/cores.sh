#!/usr/bin/env bash
# What the two CPUs of this machine share (bench/cores.cpp): each kernel alone on CPU 0, then two
# copies at once on CPUs 0 and 1, REPS times interleaved; the ratio is the pair's mean time over
# the lone run's (1.0: nothing shared; 2.0: one resource shared whole, as two hyperthreads of
# one core share its floating-point ports). Then the rows kernel (a pass over 10 000 balls'
# arrays, as Scree's half steps make) on one thread and on two, and the time one cache line
# takes to pass from one CPU to the other. Writes OUT/cores.md. Run it on an otherwise idle machine.
#   REPS=3 bash bench/cores.sh
set -eu
REPO=$(cd "$(dirname "$0")/.." && pwd)
OUT=${OUT:-$REPO/bench/results}
REPS=${REPS:-3}
BIN=$(mktemp -t scree-cores.XXXXXX)
trap 'rm -f "$BIN"' EXIT
g++ -O3 -march=native -fopenmp -std=c++17 -o "$BIN" "$REPO/bench/cores.cpp"
CPUS=$(nproc)
export OMP_NUM_THREADS=1
mkdir -p "$OUT"
secs() { cut -d' ' -f2; }
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
{
  echo "# What the two CPUs share"
  echo
  echo "$(date -u '+%Y-%m-%d %H:%M UTC'), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $CPUS CPUs, load before $(cut -d' ' -f1 /proc/loadavg); $REPS interleaved repetitions, medians (bench/cores.sh)."
  echo
  echo "| kernel | alone, s | two at once, s (CPU 0, CPU 1) | ratio |"
  echo "|---|---|---|---|"
  for k in fma chain l2 l3 dram rows; do
    alone=() pair=() a0=() a1=()
    for r in $(seq "$REPS"); do
      alone+=("$(taskset -c 0 "$BIN" "$k" | secs)")
      taskset -c 0 "$BIN" "$k" > "$BIN.0" &
      taskset -c 1 "$BIN" "$k" > "$BIN.1" &
      wait
      t0=$(secs < "$BIN.0") t1=$(secs < "$BIN.1")
      a0+=("$t0") a1+=("$t1")
      pair+=("$(echo "$t0 $t1" | awk '{print ($1 + $2) / 2}')")
    done
    ma=$(printf '%s\n' "${alone[@]}" | median)
    mp=$(printf '%s\n' "${pair[@]}" | median)
    m0=$(printf '%s\n' "${a0[@]}" | median)
    m1=$(printf '%s\n' "${a1[@]}" | median)
    echo "| $k | $ma | $mp ($m0, $m1) | $(echo "$mp $ma" | awk '{printf "%.2f", $1 / $2}') |"
  done
  # the rows kernel once more, as one process whose two threads take half the rows each
  one=() two=()
  for r in $(seq "$REPS"); do
    one+=("$(taskset -c 0 "$BIN" rows | secs)")
    two+=("$(OMP_NUM_THREADS=2 taskset -c 0,1 "$BIN" rows | secs)")
  done
  m1=$(printf '%s\n' "${one[@]}" | median)
  m2=$(printf '%s\n' "${two[@]}" | median)
  echo
  echo "One process, the rows kernel on one thread: $m1 s; on two threads (half the rows each): $m2 s, $(echo "$m1 $m2" | awk '{printf "%.2f", $1 / $2}')x."
  pp=()
  for r in $(seq "$REPS"); do pp+=("$(OMP_NUM_THREADS=2 taskset -c 0,1 "$BIN" pingpong | cut -d' ' -f3)"); done
  echo
  echo "One cache line handed between the two CPUs: $(printf '%s\n' "${pp[@]}" | median) ns per hand-over (the time one core takes to see a line the other wrote)."
  rm -f "$BIN.0" "$BIN.1"
} > "$OUT/cores.md"
cat "$OUT/cores.md"
