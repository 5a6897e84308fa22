#!/usr/bin/env bash
# Cost of each contact model: the settle scene's grains (../shared/peers/PEERS.md
# §2.3 lattice and box) run by Scree with linear, hertz_mindlin and walton_braun, and by
# LIGGGHTS and LAMMPS with their Hertz-Mindlin (the peers' in.settle), interleaved, REPS times.
# Writes OUT/models.csv and OUT/models.md (medians, ratios to Scree's linear and to the peers).
#   bash bench/models.sh            # N = 10000, 1 core, 3 reps, 10000 steps (the scene as PEERS defines it)
#   N=50000 CORES=2 REPS=5 bash bench/models.sh
# Needs: apt-get install liggghts lammps openmpi-bin ; python3. A missing peer is skipped.
set -u
REPO=$(cd "$(dirname "$0")/.." && pwd)
PEERS_DIR=${PEERS_DIR:-$REPO/../shared/peers}
OUT=${OUT:-$REPO/bench/results}
N=${N:-10000}
CORES=${CORES:-1}
REPS=${REPS:-3}
STEPS=${STEPS:-10000}
SCREE=${SCREE:-$REPO/build/scree}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mkdir -p "$OUT"
case $N in 10000) LX=0.3 LY=0.24;; 50000) LX=0.6 LY=0.6;; 200000) LX=1.2 LY=1.2;; *) echo "N must be 10000, 50000 or 200000" >&2; exit 2;; esac
WORK=$(mktemp -d -t scree-models.XXXXXX)
trap 'rm -rf "$WORK"' EXIT
python3 "$PEERS_DIR/gen_scene.py" "$N" "$WORK/data" >/dev/null || exit 1
CODES="scree:linear scree:hertz_mindlin scree:walton_braun"
command -v liggghts >/dev/null && CODES="$CODES liggghts" || echo "liggghts not found: skipped" >&2
command -v lmp >/dev/null && CODES="$CODES lammps" || echo "lmp (lammps) not found: skipped" >&2
CSV=$OUT/models.csv
echo "code,n,cores,rep,seconds,mps,load" > "$CSV"
for rep in $(seq 1 "$REPS"); do
  for code in $CODES; do
    case $code in
      scree:*) cmd="$SCREE run $REPO/bench/linear.lua --quiet --threads $CORES --set data=$WORK/data --set lx=$LX --set ly=$LY --set steps=$STEPS --set model=${code#scree:} --out $WORK/out";;
      liggghts|lammps)
        exe=liggghts; [ $code = lammps ] && exe="lmp -nocite"
        cmd="$exe -in $PEERS_DIR/$code/in.settle -var data $WORK/data -var lx $LX -var ly $LY -var steps $STEPS -var incdir $PEERS_DIR/$code -log none -echo none"
        [ "$CORES" -gt 1 ] && cmd="mpirun -np $CORES --bind-to core $cmd";;
    esac
    load=$(cut -d' ' -f1 /proc/loadavg)
    log=$OUT/models__${code/:/-}__${N}__${CORES}__${rep}.log
    (cd "$WORK" && $cmd) > "$log" 2>&1
    loop=$(grep -E '^Loop time of' "$log" | tail -1 | awk '{print $4}')
    if [ -n "$loop" ]; then
      mps=$(awk -v s="$loop" -v n="$N" -v st="$STEPS" 'BEGIN{printf "%.4f", n*st/s/1e6}')
      printf '%-22s rep %d  %8.2f s  %7.3f Mparticle-steps/s  (load %s)\n' "$code" "$rep" "$loop" "$mps" "$load"
      echo "$code,$N,$CORES,$rep,$loop,$mps,$load" >> "$CSV"
    else
      echo "$code rep $rep FAILED (see $log)"
    fi
  done
done
python3 "$REPO/bench/models.py" "$CSV" > "$OUT/models.md" && cat "$OUT/models.md"
