#!/usr/bin/env bash
# Scree against LIGGGHTS and LAMMPS on the scenes of ../shared/peers/PEERS.md, interleaved:
#   SCENE=linear (default)  §2.2 + §2.4: linear spring-dashpot, box walls, 10 000 steps
#   SCENE=settle            §2.2 + §2.3: Hertz-Mindlin (Scree runs --set model=hertz_mindlin)
#   SCENE=drum              §2.5: Hertz-Mindlin in a rotating drum, N = 9720, 25 000 steps
# (LIGGGHTS: an STL mesh turned by move/mesh; LAMMPS: a rotating cylinder region; Scree: the
# same STL as a spinning w:mesh, bench/drum.lua).  All steps are dt = 4e-5 s.
#
#   bash bench/peers_linear.sh                          # N = 10000 50000, 1 and 2 cores, 3 reps
#   SCENE=settle bash bench/peers_linear.sh
#   SCENE=drum bash bench/peers_linear.sh               # N = 9720 (SIZES is ignored)
#   REPS=1 SIZES=10000 CORES=1 STEPS=2000 bash bench/peers_linear.sh   # quick look
#   PEERS=lammps bash bench/peers_linear.sh             # Scree against LAMMPS only
#   SCREE_ONLY=1 bash bench/peers_linear.sh             # skip the peers
#   PEERS_ONLY=1 bash bench/peers_linear.sh             # skip Scree
#
# Environment:
#   SCENE      linear, settle or drum                             default linear
#   SIZES      particle counts (10000 50000 200000 are defined)  default "10000 50000" (drum: 9720)
#   CORES      core / thread / rank counts                        default "1 2"
#   REPS       repetitions                                        default 3
#   STEPS      time steps per run                                 default 10000 (drum: 25000)
#   PEERS      peer codes to run, in this order                   default "liggghts lammps"
#   OUT        folder for the logs and SCENE.md / SCENE.csv       default bench/results
#   PEERS_DIR  the shared peers folder                            default ../shared/peers (from the repo root)
#   SCREE      the Scree executable                               default build/scree
#   SCREE_SCRIPT  the Lua scene script              default bench/linear.lua (drum: bench/drum.lua)
#   LIGGGHTS, LMP, MPIRUN   the peer executables                  default liggghts, lmp, mpirun
#   SCREE_ONLY=1 / PEERS_ONLY=1   run only Scree / only the peers (LIGGGHTS_ONLY=1: LIGGGHTS alone)
#   RUN_TIMEOUT   seconds before one run is killed (0 = never)   default 0
#
# Loop order is rep -> N -> cores -> code (liggghts, lammps, scree), so machine noise spreads over
# all the codes.  Every run writes OUT/CODE__SCENE__N__CORES__REP.log (command line, date, load,
# machine, then the code's stdout/stderr) and OUT/CODE__SCENE__N__CORES__REP.time (/usr/bin/time -v
# of the whole command).  Under mpirun, /usr/bin/time sees the largest single process (the
# largest rank), not the sum, so each rank also runs under its own /usr/bin/time:
# OUT/CODE__SCENE__N__CORES__REP.rankR.time.  bench/summarize.py then writes OUT/SCENE.md.
#
# Scree prints, like LIGGGHTS and LAMMPS, one "Loop time of <s> on <P> procs for <steps> steps
# with <N> atoms" line and a thermo line "step atoms ke rke zcom zmax coord cpu" every 1000 steps
# (the drum: x_com in place of z_max, as in the peers' in.drum).  The peers run under
# mpirun -np P --bind-to core for P > 1 (they have no threads); Scree runs as one process with
# --threads P.
#
# Needs: apt-get install liggghts lammps openmpi-bin time ; python3.
set -uo pipefail
set -f                                   # no globbing of the command strings below

BENCH=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
REPO=$(cd "$BENCH/.." && pwd)
PEERS_DIR=${PEERS_DIR:-$REPO/../shared/peers}
PEERS_DIR=$(cd "$PEERS_DIR" 2>/dev/null && pwd) || { echo "peers folder not found: ${PEERS_DIR}" >&2; exit 1; }
OUT=${OUT:-$REPO/bench/results}
mkdir -p "$OUT" && OUT=$(cd "$OUT" && pwd)
SCENE=${SCENE:-linear}
case $SCENE in
  linear) SCREE_EXTRA=""; DEF_STEPS=10000; DEF_SCRIPT=bench/linear.lua;;
  settle) SCREE_EXTRA="--set model=hertz_mindlin"; DEF_STEPS=10000; DEF_SCRIPT=bench/linear.lua;;
  drum)   SCREE_EXTRA=""; DEF_STEPS=25000; DEF_SCRIPT=bench/drum.lua;;
  *) echo "SCENE must be linear, settle or drum" >&2; exit 2;;
esac
SIZES=${SIZES:-"10000 50000"}
if [ "$SCENE" = drum ]; then
  [ "$SIZES" = 9720 ] || echo "drum: N = 9720 (gen_scene.py drum); SIZES=\"$SIZES\" ignored" >&2
  SIZES=9720
fi
CORES=${CORES:-"1 2"}
REPS=${REPS:-3}
STEPS=${STEPS:-$DEF_STEPS}
SCREE=${SCREE:-build/scree}
SCREE_SCRIPT=${SCREE_SCRIPT:-$DEF_SCRIPT}
LIGGGHTS=${LIGGGHTS:-liggghts}
LMP=${LMP:-lmp}
MPIRUN=${MPIRUN:-mpirun}
SCREE_ONLY=${SCREE_ONLY:-0}
PEERS_ONLY=${PEERS_ONLY:-0}
LIGGGHTS_ONLY=${LIGGGHTS_ONLY:-0}
RUN_TIMEOUT=${RUN_TIMEOUT:-0}
if [ "$LIGGGHTS_ONLY" = 1 ]; then PEERS=liggghts PEERS_ONLY=1; fi
PEERS=${PEERS-"liggghts lammps"}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1

[ -x /usr/bin/time ] || { echo "/usr/bin/time missing: apt-get install time" >&2; exit 1; }

# which codes run, in the interleaving order: the peers (as listed), then Scree
CODES=""
if [ "$SCREE_ONLY" != 1 ]; then
  for p in $PEERS; do
    case $p in
      liggghts) exe=$LIGGGHTS pkg=liggghts;;
      lammps)   exe=$LMP pkg=lammps;;
      *) echo "unknown peer '$p' in PEERS (liggghts, lammps)" >&2; exit 2;;
    esac
    if ! command -v "$exe" >/dev/null; then
      echo "$p: '$exe' not found (apt-get install $pkg openmpi-bin): skipping $p runs" >&2
      continue
    fi
    CODES="$CODES $p"
  done
fi
# Scree paths are relative to the repo root (Scree runs from there)
if [ "$PEERS_ONLY" != 1 ]; then
  case $SCREE in /*) scree_abs=$SCREE;; *) scree_abs=$REPO/$SCREE;; esac
  case $SCREE_SCRIPT in /*) script_abs=$SCREE_SCRIPT;; *) script_abs=$REPO/$SCREE_SCRIPT;; esac
  if [ ! -x "$scree_abs" ]; then
    echo "Scree executable $SCREE not found (not built yet?): skipping Scree runs" >&2
  elif [ ! -f "$script_abs" ]; then
    echo "Scree scene script $SCREE_SCRIPT not found: skipping Scree runs" >&2
  else
    CODES="$CODES scree"
  fi
fi
if [ -z "$CODES" ]; then
  echo "nothing to run" >&2
  exit 0
fi
HAVE_MPIRUN=1
command -v "$MPIRUN" >/dev/null || HAVE_MPIRUN=0
for np in $CORES; do
  if [ "$np" -gt 1 ] && [ $HAVE_MPIRUN = 0 ]; then
    echo "'$MPIRUN' not found (apt-get install openmpi-bin): skipping the peers' runs on $np cores" >&2
  fi
done

WORK=$(mktemp -d -t scree-peers.XXXXXX)
trap 'rm -rf "$WORK"' EXIT

# one /usr/bin/time per MPI rank: mpirun's own /usr/bin/time reports only its largest descendant
cat > "$WORK/rank_time" <<'EOF'
#!/bin/sh
prefix=$1; shift
exec /usr/bin/time -v -o "$prefix.rank${OMPI_COMM_WORLD_RANK:-${PMI_RANK:-0}}.time" "$@"
EOF
chmod +x "$WORK/rank_time"

box() {  # N -> "lx ly" (wall positions: nx*s, ny*s with s = 0.012, see gen_scene.py)
  case $1 in
    10000) echo "0.3 0.24";; 50000) echo "0.6 0.6";; 200000) echo "1.2 1.2";;
    *) echo "unsupported N=$1 (10000 50000 200000)" >&2; return 1;;
  esac
}
if [ "$SCENE" = drum ]; then
  python3 "$PEERS_DIR/gen_scene.py" drum "$WORK/data.9720" "$WORK/drum.stl" >/dev/null || exit 1
else
  for n in $SIZES; do
    box "$n" >/dev/null || exit 1
    python3 "$PEERS_DIR/gen_scene.py" "$n" "$WORK/data.$n" >/dev/null || exit 1
  done
fi

CPU_MODEL=$(sed -n 's/^model name[[:space:]]*:[[:space:]]*//p' /proc/cpuinfo 2>/dev/null | head -1)
HOST_LINE="# host: nproc $(nproc), cpu ${CPU_MODEL:-unknown}"
SCREE_LINE=""
if [ "${scree_abs:-}" ] && [ -x "$scree_abs" ]; then
  SCREE_LINE="# scree: $("$scree_abs" --version 2>/dev/null | head -1), binary's tree at $(git -C "$(dirname "$scree_abs")" rev-parse --short HEAD 2>/dev/null || echo unknown), script's tree at $(git -C "$REPO" rev-parse --short HEAD 2>/dev/null || echo unknown)"
fi

# keep machine-specific paths out of the saved logs
SCRUB="s#$WORK/#WORK/#g; s#$PEERS_DIR/#../shared/peers/#g; s#$OUT/#OUT/#g"
scrub() { sed -i "$SCRUB" "$@"; }

# run CODE N CORES REP
run() {
  local code=$1 n=$2 np=$3 rep=$4
  local tag="${code}__${SCENE}__${n}__${np}__${rep}"
  local log="$OUT/$tag.log" tim="$OUT/$tag.time"
  local lx ly cmd dir vars
  local data=$WORK/data.$n
  if [ "$SCENE" != drum ]; then read -r lx ly < <(box "$n"); fi
  case $code in
    liggghts|lammps)
      if [ "$np" -gt 1 ] && [ $HAVE_MPIRUN = 0 ]; then return 0; fi
      local exe=$LIGGGHTS; [ "$code" = lammps ] && exe="$LMP -nocite"
      # -var names as the inputs read them: in.linear / in.settle: data lx ly steps incdir;
      # LIGGGHTS in.drum: data stl steps incdir; LAMMPS in.drum (a region, no STL): data steps incdir
      case $SCENE:$code in
        drum:liggghts) vars="-var data $data -var stl $WORK/drum.stl";;
        drum:lammps)   vars="-var data $data";;
        *)             vars="-var data $data -var lx $lx -var ly $ly";;
      esac
      cmd="$exe -in $PEERS_DIR/$code/in.$SCENE $vars -var steps $STEPS -var incdir $PEERS_DIR/$code -log none -echo none"
      [ "$np" -gt 1 ] && cmd="$MPIRUN -np $np --bind-to core $WORK/rank_time $OUT/$tag $cmd"
      dir=$WORK          # the peers may drop files (log.cite, log.lammps) into their working folder
      ;;
    scree)
      if [ "$SCENE" = drum ]; then
        vars="--set data=$data --set stl=$WORK/drum.stl"
      else
        vars="--set data=$data --set lx=$lx --set ly=$ly"
      fi
      cmd="$SCREE run $SCREE_SCRIPT --threads $np --out $WORK/out $vars --set steps=$STEPS $SCREE_EXTRA"
      dir=$REPO
      ;;
  esac
  rm -f "$log" "$tim"
  find "$OUT" -maxdepth 1 -name "$tag.rank*.time" -delete
  {
    echo "# $(date -Is) load: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "$HOST_LINE"
    echo "# cmd: $cmd"
    [ "$code" = scree ] && [ -n "$SCREE_LINE" ] && echo "$SCREE_LINE"
  } > "$log"
  scrub "$log"
  printf '%-36s ' "$tag"
  local rc=0
  (cd "$dir" && /usr/bin/time -v -o "$tim" timeout "$RUN_TIMEOUT" $cmd) >> "$log" 2>&1 || rc=$?
  scrub "$log" "$tim"
  find "$OUT" -maxdepth 1 -name "$tag.rank*.time" -exec sed -i "$SCRUB" {} +
  local loop
  loop=$(grep -E '^Loop time of' "$log" | tail -1 | awk '{print $4}')
  if [ $rc = 0 ] && [ -n "$loop" ]; then
    awk -v s="$loop" -v n="$n" -v st="$STEPS" 'BEGIN{printf "%8.2f s  %6.2f Mparticle-steps/s\n", s, n*st/s/1e6}'
  else
    echo "FAILED rc=$rc (see $log)"
  fi
}

echo "scene $SCENE: codes$CODES; N = $SIZES; cores $CORES; $REPS rep(s) of $STEPS steps; logs in $OUT"
for rep in $(seq 1 "$REPS"); do
  for n in $SIZES; do
    for np in $CORES; do
      for code in $CODES; do
        run "$code" "$n" "$np" "$rep"
      done
    done
  done
done
SCENE=$SCENE python3 "$BENCH/summarize.py" "$OUT"
