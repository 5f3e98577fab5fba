#!/usr/bin/env bash
# Builds examples/step_budget_stop against an *installed* qnav and loads it by `type:` alone.
# usage: out_of_tree_plugin.sh BUILD_DIR SOURCE_DIR SCRATCH_DIR
set -euo pipefail
build=$1 src=$2 scratch=$3
rm -rf "$scratch"
mkdir -p "$scratch"
prefix="$scratch/prefix"

echo "== install qnav into $prefix"
cmake --install "$build" --prefix "$prefix" >"$scratch/install.log"

echo "== configure and build the example against the installed package"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$src/examples/step_budget_stop" -B "$scratch/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" "${launcher[@]}" >"$scratch/configure.log"
cmake --build "$scratch/example" >"$scratch/build.log"
so="$scratch/example/plugins/qnav_step_budget_stop.so"
test -f "$so" || { echo "FAIL: $so was not built"; exit 1; }

qnav="$prefix/bin/qnav"
export QNAV_PLUGIN_PATH="$scratch/example/plugins"
fail() { echo "FAIL: $*"; exit 1; }

echo "== qnav plugins finds it"
out=$("$qnav" plugins --stage stop_criterion)
echo "$out"
grep -q "step_budget *qnav_step_budget_stop.so" <<<"$out" || fail "step_budget not listed"
grep -q "feature_match" <<<"$out" || fail "installed plugins not listed"

echo "== --describe prints its declared parameters"
out=$("$qnav" plugins --describe step_budget)
grep -q "max_decisions *int *100" <<<"$out" || fail "describe: $out"

echo "== loads by type: from YAML"
out=$("$qnav" pipeline "$src/examples/step_budget_stop/example.yaml")
echo "$out"
grep -q "pipeline.stop_criterion: step_budget  \[stop_criterion, qnav_step_budget_stop.so\]" <<<"$out" || fail "not loaded"
grep -q "max_decisions: 40" <<<"$out" || fail "parameters not applied"

echo "== its parameters are checked like any other plugin's"
set +e
out=$("$qnav" pipeline "$src/examples/step_budget_stop/example.yaml" pipeline.stop_criterion.patience=-1 2>&1)
rc=$?
set -e
[ $rc -eq 1 ] || fail "bad parameter exit code $rc"
grep -q "pipeline.stop_criterion.patience: value \"-1\" is out of range >= 0" <<<"$out" || fail "message: $out"

echo "== without QNAV_PLUGIN_PATH the type is unknown and the message says where it looked"
set +e
out=$(env -u QNAV_PLUGIN_PATH "$qnav" pipeline "$src/examples/step_budget_stop/example.yaml" 2>&1)
rc=$?
set -e
[ $rc -eq 1 ] || fail "exit code $rc"
grep -q "unknown stop_criterion type 'step_budget'" <<<"$out" || fail "message: $out"
grep -q "$prefix/lib/qnav/plugins" <<<"$out" || fail "folders not listed: $out"
echo "out-of-tree plugin: OK"
