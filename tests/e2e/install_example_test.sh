#!/usr/bin/env bash
# Installs plm into a scratch prefix, builds examples/metric_distance against
# the installed CMake package (find_package(plm)) and runs it on a metric file.
set -euo pipefail
build_dir=$1; source_dir=$2
scratch="$build_dir/e2e-scratch/install-example"
rm -rf "$scratch"; mkdir -p "$scratch"
cmake --install "$build_dir" --prefix "$scratch/prefix" >/dev/null
cmake -S "$source_dir/examples/metric_distance" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
cmake --build "$scratch/build" >/dev/null
out=$("$scratch/build/metric_distance" "$source_dir/tests/e2e/data/truth-angles-manhattan-metric.json" default21 M1 F1)
echo "$out"
echo "$out" | grep -Eq '^distance M1 F1 = [0-9.]+$'
echo "$out" | grep -Eq '^nearest M1 = [MF][0-9]+ '
# Bad input: a metric file that is not one gives exit 2.
echo '{"format": "nope"}' > "$scratch/bad.json"
set +e
"$scratch/build/metric_distance" "$scratch/bad.json" default21 M1 F1 2>"$scratch/err"
code=$?
set -e
[ "$code" -eq 2 ] && [ "$(wc -l < "$scratch/err")" -eq 1 ]
rm -rf "$scratch"
