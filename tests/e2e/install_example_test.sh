#!/usr/bin/env bash
# Installs plm into a scratch prefix, builds examples/metric_distance against
# the installed CMake package (find_package(plm), target plm::metric) and runs
# it on a metric file. Checks that the install holds only the runtime's public
# headers and libraries, and that neither the runtime libraries nor the example
# contain any offline code (BVH import, retargeting, baking, procedural
# walkers, fitting, figures, images).
set -euo pipefail
build_dir=$1; source_dir=$2
scratch="$build_dir/e2e-scratch/install-example"
rm -rf "$scratch"; mkdir -p "$scratch"
prefix="$scratch/prefix"
cmake --install "$build_dir" --prefix "$prefix" >/dev/null

# Only the runtime's public headers are installed.
expected="metric/clip_alignment.h metric/components.h metric/features.h metric/metric.h metric/shaping.h
plm/version.h stimuli/clip.h stimuli/forward_kinematics.h stimuli/mannequin.h stimuli/quaternion.h
stimuli/random.h stimuli/result.h stimuli/skeleton.h stimuli/stimulus_set.h"
for extra in metric/frame_features.h metric/frame_metric.h metric/frame_index.h metric/motion_map_arrays.h; do
  [ -f "$source_dir/${extra%.h}.cpp" ] && expected="$expected $extra"
done
got=$(cd "$prefix/include" && find . -type f | sed 's|^\./||' | sort | tr '\n' ' ')
want=$(echo $expected | tr ' ' '\n' | sort | tr '\n' ' ')
if [ "$got" != "$want" ]; then
  echo "installed headers differ from the runtime's public headers:"; echo " got:  $got"; echo " want: $want"; exit 1
fi
if grep -rlE '#include [<"](nlohmann/|stimuli/(bvh_import|bake|retarget|gait_loop|procedural_walker|json_reader|png)|metric/(fit|nnls|parallel|cell_tables|report))' "$prefix/include"; then
  echo "an installed header includes JSON or offline code"; exit 1
fi
libs=$(cd "$prefix" && find . -name '*.a' -o -name '*.so' | sed 's|.*/||' | sort | tr '\n' ' ')
want_libs="libplm_core.a libplm_metric_runtime.a "
# With the GUI: plm-experiment's window front end, a module in <libdir>/plm.
window_module=""
if [ -f "$build_dir/experiment/plm-experiment-window.so" ]; then
  want_libs="${want_libs}plm-experiment-window.so "
  window_module=$(find "$prefix" -path '*/plm/plm-experiment-window.so')
  [ -n "$window_module" ] || { echo "the window module is not in <libdir>/plm"; exit 1; }
fi
[ "$libs" = "$want_libs" ] || { echo "installed libraries: $libs (want $want_libs)"; exit 1; }

# No offline symbol defined in the runtime libraries or linked into the example.
offline='plm::(parse_bvh|import_bvh|retarget|make_gait_loop|bake|builtin_stimulus_set|generate_gait_loop|nnls|fit_|FitTable|write_png|encode_png|check_walk|open_stimulus_set)|stbi_|cairo_'
check_no_offline() {  # file
  local found
  found=$(nm -C --defined-only "$1" 2>/dev/null | grep -E "$offline" | head -5 || true)
  if [ -n "$found" ]; then echo "$1 holds offline code:"; echo "$found"; exit 1; fi
}
for lib in "$prefix"/lib*/libplm_*.a; do check_no_offline "$lib"; done

cmake -S "$source_dir/examples/metric_distance" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$scratch/build" >/dev/null
check_no_offline "$scratch/build/metric_distance"
# A negative control for the symbol check: the offline library has them.
# (Counted, not grep -q: with pipefail, nm's SIGPIPE would fail the pipeline.)
matches=$(nm -C --defined-only "$build_dir/stimuli/libplm_stimuli.a" 2>/dev/null | grep -cE "$offline" || true)
[ "$matches" -gt 0 ] || { echo "the offline-symbol pattern matches nothing in libplm_stimuli.a"; exit 1; }

"$prefix/bin/plm-stimuli" builtin default21 --out "$scratch/default21.json" >/dev/null
out=$("$scratch/build/metric_distance" "$source_dir/tests/e2e/data/truth-angles-manhattan-metric.json" "$scratch/default21.json" M1 F1)
echo "$out"
echo "$out" | grep -Eq '^distance M1 F1 = [0-9.]+$'
echo "$out" | grep -Eq '^nearest M1 = [MF][0-9]+ '
# Bad input: a metric file that is not one gives exit 2 and one line.
echo '{"format": "nope"}' > "$scratch/bad.json"
set +e
"$scratch/build/metric_distance" "$scratch/bad.json" "$scratch/default21.json" M1 F1 2>"$scratch/err"
code=$?
set -e
[ "$code" -eq 2 ] && [ "$(wc -l < "$scratch/err")" -eq 1 ]
# The installed plm-experiment finds its installed window module: a one-frame
# preview (with a display), or the display's error, not a missing module.
if [ -n "$window_module" ]; then
  set +e
  "$prefix/bin/plm-experiment" --preview "$scratch/default21.json" M1 --preview-frames 1 >/dev/null 2>"$scratch/err"
  code=$?
  set -e
  if grep -q "window front end" "$scratch/err"; then echo "installed plm-experiment: $(cat "$scratch/err")"; exit 1; fi
  if [ -n "${DISPLAY:-}" ] && [ "$code" -ne 0 ]; then echo "installed preview failed: $(cat "$scratch/err")"; exit 1; fi
fi
rm -rf "$scratch"
