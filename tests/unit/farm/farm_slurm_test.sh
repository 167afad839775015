#!/usr/bin/env bash
# farm_slurm_test.sh SOURCE_DIR BINARY_DIR
#
# shfarm against a real Slurm: starts a single-node cluster on localhost in a
# temporary folder (scripts/slurm-local), and stops it at the end, also when
# a check fails. Checks, byte for byte with cmp:
#   - shbake sharded 1, 3 and 7 ways and merged by ptcmerge = one shbake run;
#   - shrender in 2 and 4 row strips (and 3 strips balanced by the costs the
#     4-strip run measured) merged = the whole-frame render, for every display
#     (8-bit dithered TIFF, float EXR with depth, float TIFF of variables):
#     every pixel bit for bit (idiff with zero thresholds) and the same header
#     but for its DateTime;
#   - a sequence of 2 frames as 2 x 2 tasks (frame x strip) merged = the
#     frames rendered whole;
#   - a task that dies (SIGKILL) is retried inside its array task, a task
#     Slurm cancels (scancel) is resubmitted alone by `wait`, and the merge
#     result is still identical;
#   - status, --dry-run and the sbatch pass-through options.
# If slurmd cannot start here the test says why and fails (no silent skip).
set -euo pipefail
# shellcheck source=farmtest.sh
source "$(dirname "$0")/farmtest.sh"
farm_test_start "$1" "$2"

# ---- bake -----------------------------------------------------------------
write_bake_scene
"$tools/shbake" -q "${bakeargs[@]}" cloud.ptc whole.ptc

# Everything that does not depend on another result is submitted first, so
# the two slots stay busy (each shrender process spends most of its ~1 s
# loading OpenImageIO).
for n in 1 3 7; do
  "$shfarm" bake cloud.ptc "bake$n.ptc" --shards "$n" --tool-dir "$tools" -- "${bakeargs[@]}" >/dev/null
done
rib=$src/tests/unit/farm/scene.rib
for n in 2 4; do
  mkdir -p "strips$n"
  (cd "strips$n" && "$shfarm" render "$rib" --res 96x72 --tiles "$n" --tool-dir "$tools" >/dev/null)
done
seq=$src/tests/unit/farm/frames.rib
mkdir -p frames
(cd frames && "$shfarm" render "$seq" --res 48x36 --tiles 2 --frames 1-2 --tool-dir "$tools" >/dev/null)
for n in 1 3 7; do
  check "bake in $n shards finishes" "$shfarm" wait "bake$n.ptc.farm" --timeout 120
  check "bake in $n shards = one shbake run" cmp whole.ptc "bake$n.ptc"
done

# Faults: task 1's first attempt dies by SIGKILL (retried inside the array
# task); task 2's first attempt is cancelled by Slurm (resubmitted by wait).
faulty=$work/faulty
mkdir -p "$faulty"
for t in ptcmerge shfarm; do ln -s "$tools/$t" "$faulty/$t"; done
cat >"$faulty/shbake" <<EOF
#!/bin/bash
marker=$work/fault-\$SLURM_ARRAY_TASK_ID
if [ ! -e "\$marker" ]; then
  touch "\$marker"
  [ "\$SLURM_ARRAY_TASK_ID" = 1 ] && kill -KILL \$\$
  [ "\$SLURM_ARRAY_TASK_ID" = 2 ] && { scancel "\${SLURM_ARRAY_JOB_ID}_\$SLURM_ARRAY_TASK_ID"; sleep 60; }
fi
exec "$tools/shbake" "\$@"
EOF
chmod +x "$faulty/shbake"
check "faulty bake finishes" "$shfarm" bake cloud.ptc faulty.ptc --shards 4 --tool-dir "$faulty" --wait --timeout 120 \
  -- "${bakeargs[@]}"
check "faulty bake = one shbake run" cmp whole.ptc faulty.ptc
check "the killed task took 2 attempts" grep -q "attempts 2" faulty.ptc.farm/tasks/1.done
check "the cancelled task was resubmitted alone" grep -q "^array [0-9]* 2$" faulty.ptc.farm/jobs
check "status says merged" "$shfarm" status faulty.ptc.farm
"$shfarm" status faulty.ptc.farm | grep -q "4 of 4 tasks done, merged" || { echo "FAIL: status text" >&2; exit 1; }

# ---- render ---------------------------------------------------------------
mkdir -p whole
(cd whole && "$tools/shrender" -q --res 96x72 "$rib")
files=$(cd whole && ls)
[ "$(echo "$files" | wc -l)" -eq 3 ] || { echo "FAIL: the whole frame wrote: $files" >&2; exit 1; }
for n in 2 4; do
  check "render in $n strips finishes" "$shfarm" wait "strips$n/scene.farm" --timeout 120
  for f in $files; do check "$n strips: $f = whole frame" same_image "whole/$f" "strips$n/$f"; done
done
mkdir -p balanced
(cd balanced && check "render balanced by measured costs" "$shfarm" render "$rib" --res 96x72 --tiles 3 \
  --costs-from "$work/strips4/scene.farm" --tool-dir "$tools" --wait --timeout 120)
for f in $files; do check "balanced strips: $f = whole frame" same_image "whole/$f" "balanced/$f"; done
mkdir -p seqwhole
(cd seqwhole && "$tools/shrender" -q --res 48x36 "$seq")
check "a sequence in frames x strips finishes" "$shfarm" wait frames/frames.farm --timeout 120
check "one task per frame and strip" grep -q -- "--frames 2" frames/frames.farm/tasks/3.cmd
for f in seq.0001.exr seq.0002.exr; do check "sequence: $f = whole frame" same_image "seqwhole/$f" "frames/$f"; done
check "simulate replays the measured strips" "$shfarm" simulate strips4/scene.farm --nodes 1,2,4

# ---- dry run and pass-through ----------------------------------------------
out=$("$shfarm" bake cloud.ptc dry.ptc --shards 2 --dry-run --partition gpu --account lab --time 0:10:00 \
  --mem 2G --cpus-per-task 2 --sbatch=--qos=low --tool-dir "$tools" -- --samples 16)
for want in "#SBATCH --partition=gpu" "#SBATCH --account=lab" "#SBATCH --time=0:10:00" "#SBATCH --mem=2G" \
  "#SBATCH --cpus-per-task=2" "#SBATCH --qos=low" "--shard 1/2" "--threads 2" "afterok"; do
  case "$out" in *"$want"*) ;; *) echo "FAIL: --dry-run lacks '$want'" >&2; exit 1 ;; esac
done
check "--dry-run submits nothing" test ! -e dry.ptc.farm
echo "farm test: all checks passed"
