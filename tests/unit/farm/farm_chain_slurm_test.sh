#!/usr/bin/env bash
# farm_chain_slurm_test.sh SOURCE_DIR BINARY_DIR
#
# shfarm against a real single-node Slurm (scripts/slurm-local), part two:
#   - a shpass pipeline (RenderSH -> BakeSHLighting -> MakeSH -> final, and
#     AO beside them) of 2 frames as one array per pass, a frame per element,
#     chained frame by frame (aftercorr): every file the same as one `shpass run` makes on
#     one machine (clouds and brick maps byte for byte, images pixel for
#     pixel), and shpass finds the farm's files up to date; relit (a
#     brighter light), only the passes the light reaches are submitted;
#   - node loss: while a bake task runs, the node's slurmd and the task's
#     slurmstepd with all its processes are killed (slurm-local kill-node);
#     Slurm takes the node for lost, the task runs again once the node is
#     back (slurm-local start-node), and the merged cloud is byte-identical.
set -euo pipefail
# The node-loss check waits for Slurm twice: it takes a node silent for
# SlurmdTimeout for lost (noticed about 30 s after the kill here; the default
# 30 s would make that a minute), and a task requeued from it waits
# cred_expire before it runs again (Slurm makes that at least ~30 s).
export SLURM_LOCAL_SLURMD_TIMEOUT=6
export SLURM_LOCAL_REQUEUE_DELAY=10
# shellcheck source=farmtest.sh
source "$(dirname "$0")/farmtest.sh"
farm_test_start "$1" "$2"

# ---- a shpass pipeline ------------------------------------------------------
# A ground and a square above it, seen by rays too (visibility), the
# square lower in frame 2 (so frames that were mixed up would show), lit by
# a spot from above.
mkdir -p local farm
for frame in 1 2; do
  h=$([ $frame = 1 ] && echo 1 || echo 0.5)
  cat >"local/tiny.000$frame.rib" <<RIB
Attribute "visibility" "int trace" [1] "int diffuse" [1] "int specular" [1] "int transmission" [1]
Polygon "P" [-2 0 -2  2 0 -2  2 0 2  -2 0 2] "N" [0 1 0  0 1 0  0 1 0  0 1 0]
Polygon "P" [-0.5 $h -0.5  0.5 $h -0.5  0.5 $h 0.5  -0.5 $h 0.5] "N" [0 1 0  0 1 0  0 1 0  0 1 0]
RIB
done
cat >local/tiny.toml <<'TOML'
[scene]
frames = [1, 2]
resolution = [32, 24]
name = "tiny"
output = "out"
geometry = "tiny.$FRAME.rib"
[scene.camera]
fov = 55
lookfrom = [0, 4, -5]
lookat = [0, 0, 0]
[[light]]
name = "sun"
coneangle = 40
from = [1, 8, 1]
to = [0, 0, 0]
[pass.RenderSH]
samples = 4
[pass.BakeSHLighting]
[pass.MakeSH]
[pass.final]
[pass.AO]
samples = 16
TOML
cp local/tiny.*.rib local/tiny.toml farm/
dry=$("$shfarm" pass farm/tiny.toml --dry-run --tool-dir "$tools")
for want in "--dependency=aftercorr:pass-RenderSH" "--dependency=aftercorr:pass-BakeSHLighting" \
  "--dependency=aftercorr:pass-MakeSH" "--pass 'final' --frames 2 --reuse 'BakeSHLighting' --reuse 'MakeSH' --reuse 'RenderSH'"; do
  case "$dry" in *"$want"*) ;; *) echo "FAIL: shfarm pass --dry-run lacks '$want'" >&2; exit 1 ;; esac
done
"$shfarm" pass farm/tiny.toml --tool-dir "$tools" >/dev/null
# The same pipeline on this machine, while the farm runs.
(cd local && "$tools/shpass" -q --threads 1 run tiny.toml)
check "the pipeline on the farm finishes" "$shfarm" wait tiny.farm --timeout 240
check "one array per pass" test "$(grep -c '^array' tiny.farm/pass-*/jobs | grep -c ':1$')" -eq 5
files=$(cd local/out && ls ./*.ptc ./*.bkm ./*.tif)
[ "$(echo "$files" | wc -l)" -eq 10 ] || { echo "FAIL: shpass wrote: $files" >&2; exit 1; }
for f in $files; do
  case "$f" in
    *.tif) check "pipeline: $f = one machine's" same_image "local/out/$f" "farm/out/$f" ;;
    *) check "pipeline: $f = one machine's" cmp "local/out/$f" "farm/out/$f" ;;
  esac
done
plan=$(cd farm && "$tools/shpass" plan tiny.toml)
check "shpass finds the farm's files up to date" test "$(echo "$plan" | grep -c '^skip .*up to date')" -eq 10
"$shfarm" status tiny.farm | grep -q "^final frame 2: done" || { echo "FAIL: status per pass and frame" >&2; exit 1; }
# Relighting on the farm: a brighter light reaches final and AO only, so only
# their arrays are submitted; the rest is marked up to date, never run.
for d in local farm; do sed -i 's/^coneangle = 40$/coneangle = 40\nintensity = 2/' "$d/tiny.toml"; done
"$shfarm" pass farm/tiny.toml --dir relight.farm --tool-dir "$tools" --wait --timeout 120 >/dev/null
(cd local && "$tools/shpass" -q --threads 1 run tiny.toml)
submitted=$(cd relight.farm && ls pass-*/jobs | tr '\n' ' ')
check "relit: only final and AO submitted ($submitted)" test "$submitted" = "pass-AO/jobs pass-final/jobs "
"$shfarm" status relight.farm | grep -q "^RenderSH frame 1: up to date, not run" || { echo "FAIL: status of an up-to-date task" >&2; exit 1; }
for f in tiny.final.0001.tif tiny.final.0002.tif tiny.AO.0002.tif; do
  check "relit: $f = one machine's" same_image "local/out/$f" "farm/out/$f"
done

# ---- node loss --------------------------------------------------------------
write_bake_scene
"$tools/shbake" -q "${bakeargs[@]}" cloud.ptc whole.ptc
# Task 1's first run stops to be lost with its node; later runs bake.
slow=$work/slow
mkdir -p "$slow"
ln -s "$tools/ptcmerge" "$slow/ptcmerge"
cat >"$slow/shbake" <<EOF2
#!/bin/bash
if [ "\$SLURM_ARRAY_TASK_ID" = 1 ] && [ ! -e "$work/lost-started" ]; then
  echo \$\$ >"$work/lost-started"
  sleep 300
fi
exec "$tools/shbake" "\$@"
EOF2
chmod +x "$slow/shbake"
"$shfarm" bake cloud.ptc lost.ptc --shards 3 --tool-dir "$slow" -- "${bakeargs[@]}" >/dev/null
for _ in $(seq 600); do [ -e lost-started ] && break; sleep 0.1; done
check "task 1 started" test -e lost-started
lost_at=$(date +%s)
"$src/scripts/slurm-local" kill-node "$cluster"
gone() {  # gone PID: the process ended (or is a zombie) within 5 s
  local st
  for _ in $(seq 50); do
    st=$(ps -o stat= -p "$1" || true)
    case "$st" in "" | Z*) return 0 ;; esac
    sleep 0.1
  done
  return 1
}
check "no process of the lost task is left" gone "$(cat lost-started)"
# Slurm notices the silent node (SlurmdTimeout) and requeues its tasks.
lost=""
for _ in $(seq 120); do
  lost=$(sinfo -h -N -o '%T' 2>/dev/null || true)
  case "$lost" in down*) break ;; esac
  sleep 0.5
done
check "Slurm took the node for lost (state '$lost')" test "${lost#down}" != "$lost"
"$src/scripts/slurm-local" start-node "$cluster"
check "the bake finishes after the node came back" "$shfarm" wait lost.ptc.farm --timeout 120
check "node loss: merged cloud = one shbake run" cmp whole.ptc lost.ptc
check "Slurm requeued the task itself (one submission)" test "$(grep -c '^array' lost.ptc.farm/jobs)" -eq 1
echo "node loss: merged $(($(date +%s) - lost_at)) s after the node was killed; submissions:" $(cat lost.ptc.farm/jobs)
"$shfarm" status lost.ptc.farm | grep -q "3 of 3 tasks done, merged" || { echo "FAIL: status after node loss" >&2; exit 1; }
echo "farm chain test: all checks passed"
