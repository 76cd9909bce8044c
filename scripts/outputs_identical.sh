#!/usr/bin/env bash
# Behaviour unchanged? Runs one fixed set of tamp commands with two builds — BASE (a git revision,
# default main) and the working tree — and compares every file they write, byte for byte, plus
# each command's exit code and messages. Wall-clock figures (planning_time, stage seconds) are
# masked; everything else must be identical.
#   scripts/outputs_identical.sh [BASE_REV]
# Cases: tamp plan (default cell, cells/hand_in_window.toml, tests/cells/blocked_1_3.toml with
# motion in the loop, 8 random layouts of tests/robustness.rs, each with --report), tamp reach
# --sweep (SVG + CSV, --cycle-time), tamp learn --json, tamp retime.
set -euo pipefail
cd "$(dirname "$0")/.."
base=$(git rev-parse --verify "${1:-main}^{commit}") # resolved here, not in the base worktree
work=target/outputs-identical
rm -rf "$work/out" "$work/cells"
mkdir -p "$work"
if [ ! -d "$work/base" ]; then git worktree add --detach "$work/base" "$base" >/dev/null; fi
git -C "$work/base" checkout --quiet --detach "$base"
echo "building $base and the working tree" >&2
# One target folder for both builds: the dependencies are compiled once. Cargo hashes a path
# package relative to its workspace root, so the base's workspace crates and the working tree's
# get the same artifacts and fingerprints: each build would find the other's and call itself
# fresh (comparing a build with itself). Forget the workspace crates' fingerprints before each.
forget() { rm -rf target/debug/.fingerprint/tamp-*; }
forget
trap forget EXIT # until the working tree's build is done: never leave the base's fingerprints
(cd "$work/base" && CARGO_TARGET_DIR="$OLDPWD/target" cargo build --quiet --bin tamp)
cp target/debug/tamp "$work/tamp-base"
forget
cargo build --quiet --bin tamp
trap - EXIT
if cmp -s target/debug/tamp "$work/tamp-base"; then
  echo "the working tree's tamp is the base's binary, byte for byte: nothing to compare" >&2
  exit 1
fi
TAMP_CELLS_DIR="$PWD/$work/cells" cargo test --quiet --test robustness \
  write_eight_random_cells -- --ignored >/dev/null 2>&1
cat > "$work/path.json" <<'JSON'
{"waypoints": [[0,0,0,0,0,0],[0.5,-0.4,0.6,0.2,0.3,-0.2],[1.0,-0.8,1.2,0.4,0.6,-0.4],[0.2,-0.2,0.3,-0.5,0.1,0.8],[-0.4,-1.0,1.5,0.0,-0.6,0.0],[0,0,0,0,0,0]]}
JSON
run_all() { # $1: binary, $2: output folder
  local bin=$1 out=$2 cell name
  mkdir -p "$out"
  run() { # name, args…
    local n=$1; shift
    set +e
    (cd "$out" && "$bin" "$@" >"$n.stdout" 2>"$n.stderr"; echo $? >"$n.code")
    set -e
  }
  run plan_default plan -o plan_default --report --json
  run plan_window plan --cell "$PWD/cells/hand_in_window.toml" -o plan_window --report
  run plan_window_time plan --cell "$PWD/cells/hand_in_window.toml" --task-costs time -o plan_window_time
  run plan_blocked plan --cell "$PWD/tests/cells/blocked_1_3.toml" --feasibility motion -o plan_blocked
  run plan_stops plan --timing stops --discs 2 -o plan_stops
  for cell in "$PWD/$work"/cells/*.json; do
    name=$(basename "$cell" .json)
    run "plan_$name" plan --cell "$cell" -o "plan_$name" --report
    run "reach_$name" reach "$cell" --json
  done
  run sweep reach --sweep x=0.4:0.6:0.1,y=-0.1:0.1:0.1 --svg sweep.svg --csv sweep.csv
  run sweep_cycle reach --sweep x=0.45:0.55:0.1,y=0:0:1 --cycle-time --svg c.svg --csv c.csv --cycle-svg cc.svg
  run learn learn --discs 4 --json
  run retime retime "$PWD/$work/path.json" -o retimed.json
  # mask the wall-clock figures
  find "$out" -type f \( -name '*.json' -o -name '*.html' -o -name '*.stdout' \) -print0 |
    xargs -0 sed -i -E -e 's/("(planning_time|seconds)": ?)[-0-9.eE+]+/\1T/g' \
      -e 's/^planning time: .*/planning time: T/' -e 's/\(timing took [0-9.]+ ms\)/(timing took T ms)/' -e 's/ in [0-9.]+ s on / in T s on /' \
      -e 's#<tr><th>(planning time|stages)</th><td>[^<]*</td></tr>#<tr><th>\1</th><td>T</td></tr>#'
}
run_all "$PWD/$work/tamp-base" "$work/out/base"
run_all "$PWD/target/debug/tamp" "$work/out/head"
if diff -r "$work/out/base" "$work/out/head" >"$work/diff.txt"; then
  echo "identical: $(find "$work/out/head" -type f | wc -l) files and outputs"
else
  echo "DIFFERENT (see $work/diff.txt):" >&2
  head -40 "$work/diff.txt" >&2
  exit 1
fi
