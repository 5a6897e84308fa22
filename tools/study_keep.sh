#!/usr/bin/env bash
# Keep a study's results in a folder small enough to commit: for every finished run (a case or
# a bed folder with `done`) its report, series and log, and the merged table and plots; the
# checkpoints, run files and job lists (this machine's paths) stay behind. `scree run scenarios/dragline_study.lua --set
# runner=merge ... --out DEST` then remakes study.md and the plots from DEST alone.
#   tools/study_keep.sh STUDY_OUT DEST
set -eu
src=${1:?usage: tools/study_keep.sh STUDY_OUT DEST}
dst=${2:?usage: tools/study_keep.sh STUDY_OUT DEST}
[ -d "$src" ] || { echo "study_keep: no folder $src" >&2; exit 1; }
mkdir -p "$dst"
n=0
for d in "$src"/*/ "$src"/beds/*/; do
  [ -f "$d/done" ] || continue
  rel=${d#"$src"/}
  mkdir -p "$dst/$rel"
  for f in done dragline_report.txt dragline.csv log.txt; do
    [ -f "$d/$f" ] && cp "$d/$f" "$dst/$rel/"
  done
  n=$((n + 1))
done
for f in "$src"/study.md "$src"/*.png; do
  [ -f "$f" ] && cp "$f" "$dst/"
done
echo "study_keep: $n finished runs kept in $dst"
