#!/usr/bin/env bash
# Scree vs LIGGGHTS on the PEERS.md "linear" scene (linear spring-dashpot, box walls,
# 10 000 steps of dt = 4e-5 s).  See ../shared/peers/PEERS.md sections 2.2, 2.4, 3, 5.
#
#   bash bench/peers_linear.sh                          # N = 10000 50000, 1 and 2 cores, 3 reps
#   REPS=1 SIZES=10000 CORES=1 bash bench/peers_linear.sh   # quick look
#   SCREE_ONLY=1 bash bench/peers_linear.sh             # skip LIGGGHTS
#   LIGGGHTS_ONLY=1 bash bench/peers_linear.sh          # skip Scree
#
# Environment:
#   SIZES      particle counts (10000 50000 200000 are defined)  default "10000 50000"
#   CORES      core / thread counts                               default "1 2"
#   REPS       repetitions                                        default 3
#   STEPS      time steps per run                                 default 10000
#   OUT        folder for the logs and linear.md                  default bench/results
#   PEERS_DIR  the shared peers folder                            default ../shared/peers (from the repo root)
#   SCREE      the Scree executable                               default build/scree
#   SCREE_SCRIPT  the Lua scene script                            default bench/linear.lua
#   SCREE_ONLY=1 / LIGGGHTS_ONLY=1   run only one of the two codes
#   RUN_TIMEOUT   seconds before one run is killed (0 = never)   default 0
#
# Loop order is rep -> N -> cores -> code, so machine noise spreads over both codes.
# Every run writes OUT/CODE__linear__N__CORES__REP.log (command line + stdout/stderr)
# and OUT/CODE__linear__N__CORES__REP.time (/usr/bin/time -v, for the peak RSS).
# bench/summarize.py then writes OUT/linear.md.
#
# Scree prints, like LIGGGHTS, one "Loop time of <s> on <threads> procs for <steps> steps
# with <N> atoms" line and a thermo line "step atoms ke rke zcom zmax coord cpu" every
# 1000 steps.  LIGGGHTS runs under mpirun for CORES > 1 (it has no threads); Scree
# runs as one process with --threads CORES.
#
# Needs: apt-get install liggghts openmpi-bin time ; python3.
set -uo pipefail
set -f                                   # no globbing of the command strings below

BENCH=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$BENCH/.." && pwd)
PEERS_DIR=${PEERS_DIR:-$REPO/../shared/peers}
PEERS_DIR=$(cd "$PEERS_DIR" 2>/dev/null && pwd) || { echo "peers folder not found: ${PEERS_DIR}" >&2; exit 1; }
OUT=${OUT:-$REPO/bench/results}
mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)
SIZES=${SIZES:-"10000 50000"}
CORES=${CORES:-"1 2"}
REPS=${REPS:-3}
STEPS=${STEPS:-10000}
SCREE=${SCREE:-build/scree}
SCREE_SCRIPT=${SCREE_SCRIPT:-bench/linear.lua}
SCENE=${SCENE:-linear}   # linear (PEERS §2.4) or settle (§2.3: Hertz-Mindlin; Scree runs --set model=hertz_mindlin)
case $SCENE in linear) SCREE_EXTRA="";; settle) SCREE_EXTRA="--set model=hertz_mindlin";; *) echo "SCENE must be linear or settle" >&2; exit 2;; esac
SCREE_ONLY=${SCREE_ONLY:-0}
LIGGGHTS_ONLY=${LIGGGHTS_ONLY:-0}
RUN_TIMEOUT=${RUN_TIMEOUT:-0}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

[ -x /usr/bin/time ] || { echo "/usr/bin/time missing: apt-get install time" >&2; exit 1; }

DO_LIGGGHTS=1 DO_SCREE=1
[ "$SCREE_ONLY" = 1 ] && DO_LIGGGHTS=0
[ "$LIGGGHTS_ONLY" = 1 ] && DO_SCREE=0
if [ $DO_LIGGGHTS = 1 ] && ! command -v liggghts >/dev/null; then
  echo "liggghts not found (apt-get install liggghts openmpi-bin): skipping LIGGGHTS runs" >&2
  DO_LIGGGHTS=0
fi
# Scree paths are relative to the repo root (Scree runs from there)
if [ $DO_SCREE = 1 ]; then
  case $SCREE in /*) scree_abs=$SCREE;; *) scree_abs=$REPO/$SCREE;; esac
  case $SCREE_SCRIPT in /*) script_abs=$SCREE_SCRIPT;; *) script_abs=$REPO/$SCREE_SCRIPT;; esac
  if [ ! -x "$scree_abs" ]; then
    echo "Scree executable $SCREE not found (not built yet?): skipping Scree runs" >&2
    DO_SCREE=0
  elif [ ! -f "$script_abs" ]; then
    echo "Scree scene script $SCREE_SCRIPT not found: skipping Scree runs" >&2
    DO_SCREE=0
  fi
fi
if [ $DO_LIGGGHTS = 0 ] && [ $DO_SCREE = 0 ]; then
  echo "nothing to run" >&2
  exit 0
fi

WORK=$(mktemp -d -t scree-peers.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

box() {  # N -> "lx ly" (wall positions: nx*s, ny*s with s = 0.012, see gen_scene.py)
  case $1 in
    10000) echo "0.3 0.24";; 50000) echo "0.6 0.6";; 200000) echo "1.2 1.2";;
    *) echo "unsupported N=$1 (10000 50000 200000)" >&2; return 1;;
  esac
}
for n in $SIZES; do
  box "$n" >/dev/null || exit 1
  python3 "$PEERS_DIR/gen_scene.py" "$n" "$WORK/data.$n" >/dev/null || exit 1
done

# run CODE N CORES REP
run() {
  local code=$1 n=$2 np=$3 rep=$4
  local tag="${code}__${SCENE}__${n}__${np}__${rep}"
  local log="$OUT/$tag.log" tim="$OUT/$tag.time"
  local lx ly cmd dir
  read -r lx ly < <(box "$n")
  local data=$WORK/data.$n
  case $code in
    liggghts)
      cmd="liggghts -in $PEERS_DIR/liggghts/in.$SCENE -var data $data -var lx $lx -var ly $ly -var steps $STEPS -var incdir $PEERS_DIR/liggghts -log none -echo none"
      [ "$np" -gt 1 ] && cmd="mpirun -np $np --bind-to core $cmd"
      dir=$WORK          # LIGGGHTS may drop files (log.cite) into its working folder
      ;;
    scree)
      cmd="$SCREE run $SCREE_SCRIPT --threads $np --set data=$data --set lx=$lx --set ly=$ly --set steps=$STEPS $SCREE_EXTRA"
      dir=$REPO
      ;;
  esac
  {
    echo "# $(date -Is) load: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "# cmd: $cmd"
    [ "$code" = scree ] && echo "# git: $(git -C "$REPO" rev-parse --short HEAD 2>/dev/null || echo none)"
  } | sed "s#$WORK/#WORK/#g; s#$PEERS_DIR/#../shared/peers/#g" > "$log"
  printf '%-36s ' "$tag"
  local rc=0
  (cd "$dir" && /usr/bin/time -v -o "$tim" timeout "$RUN_TIMEOUT" $cmd) >> "$log" 2>&1 || rc=$?
  # keep machine-specific paths out of the saved logs
  sed -i "s#$WORK/#WORK/#g; s#$PEERS_DIR/#../shared/peers/#g" "$log" "$tim"
  local loop
  loop=$(grep -E '^Loop time of' "$log" | tail -1 | awk '{print $4}')
  if [ $rc = 0 ] && [ -n "$loop" ]; then
    awk -v s="$loop" -v n="$n" -v st="$STEPS" 'BEGIN{printf "%8.2f s  %6.2f Mparticle-steps/s\n", s, n*st/s/1e6}'
  else
    echo "FAILED rc=$rc (see $log)"
  fi
}

for rep in $(seq 1 "$REPS"); do
  for n in $SIZES; do
    for np in $CORES; do
      [ $DO_LIGGGHTS = 1 ] && run liggghts "$n" "$np" "$rep"
      [ $DO_SCREE = 1 ] && run scree "$n" "$np" "$rep"
    done
  done
done
python3 "$BENCH/summarize.py" "$OUT"
