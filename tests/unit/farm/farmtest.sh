# farmtest.sh: what the farm tests share (sourced, not run). Call
# farm_test_start SOURCE_DIR BINARY_DIR: makes $work (kept when a check
# failed), starts a single-node cluster in $work/cluster that stops at the
# end (also when a check fails or the test is killed), and links the tools
# side by side into $tools as an installation has them.
# If slurmd cannot start here the test says why and fails (no silent skip).

farm_test_start() {
  src=$1
  bin=$2
  work=$(mktemp -d /tmp/shl-farm-test.XXXXXX)
  cluster=$work/cluster
  failed=0
  trap 'failed=1' ERR
  trap farm_test_cleanup EXIT
  trap 'failed=1; exit 1' TERM INT
  # --owner: if this script is killed (a CTest timeout), the cluster stops too.
  "$src/scripts/slurm-local" start "$cluster" --owner $$
  eval "$("$src/scripts/slurm-local" env "$cluster")"
  tools=$work/bin
  mkdir -p "$tools"
  for t in shbake shrender ptcmerge shfarm meshtoptc shpass; do ln -s "$bin/tools/$t/$t" "$tools/$t"; done
  shfarm=$tools/shfarm
  cd "$work"
}

farm_test_cleanup() {
  "$src/scripts/slurm-local" stop "$cluster" || true
  if [ "$failed" -eq 0 ]; then rm -rf "$work"; else echo "farm test: files kept in $work" >&2; fi
}

# Same pixels bit for bit, same header (channels, types, compression) but
# the time it was written.
same_image() {
  diff <(iinfo -v "$1" | sed '1s/^[^:]*://' | grep -v DateTime) <(iinfo -v "$2" | sed '1s/^[^:]*://' | grep -v DateTime) &&
    idiff -fail 0 -warn 0 "$1" "$2" >/dev/null
}

check() {  # check WHAT COMMAND...: runs it, fails the test with WHAT if it fails
  local what=$1
  shift
  if ! "$@"; then
    echo "FAIL: $what" >&2
    failed=1
    exit 1
  fi
  echo "ok: $what"
}

# The bake scene: a ground square and a box on it (OBJ), 3000 points.
write_bake_scene() {
  cat >scene.obj <<'OBJ'
v -2 0 -2
v 2 0 -2
v 2 0 2
v -2 0 2
v -0.5 0 -0.5
v 0.5 0 -0.5
v 0.5 0 0.5
v -0.5 0 0.5
v -0.5 1 -0.5
v 0.5 1 -0.5
v 0.5 1 0.5
v -0.5 1 0.5
f 1 4 3 2
f 9 12 11 10
f 5 6 10 9
f 6 7 11 10
f 7 8 12 11
f 8 5 9 12
OBJ
  "$tools/meshtoptc" -q scene.obj -o cloud.ptc --points 3000
  bakeargs=(--samples 64 --bands 3 --occluders "$work/scene.obj")
}
