#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) into build-fuzz/ and runs one reader
# or all of them, one after another, for SECONDS each (default 60).
#
#   tools/fuzz.sh [READER|all] [SECONDS]      READER: obj ply glb landmarks pts ibug68 subject
#
# Seeds come from fuzz/corpus/READER (read only); new interesting inputs go to the scratch
# corpus build-fuzz/fuzz/READER/corpus, crashes to build-fuzz/fuzz/READER/artifacts/.
# FUZZ_SAVE=1 also merges the scratch corpus into fuzz/corpus/READER (coverage-minimal, so
# only inputs that add coverage are copied; review them before committing).
# Extra libFuzzer flags: FUZZ_FLAGS="-jobs=1 -only_ascii=1" tools/fuzz.sh ply 300.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=$root/build-fuzz
readers=(obj ply glb landmarks pts ibug68 subject)

what=${1:-all}
seconds=${2:-60}
if [[ $what == -h || $what == --help ]]; then
  sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
if [[ $what == all ]]; then
  run=("${readers[@]}")
elif [[ " ${readers[*]} " == *" $what "* ]]; then
  run=("$what")
else
  echo "fuzz.sh: unknown reader '$what' (one of: ${readers[*]}, all)" >&2
  exit 2
fi
[[ $seconds =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number" >&2; exit 2; }

# Longest input per reader: a few times the seeds, small enough to stay fast.
max_len() {
  case $1 in
    glb) echo 16384 ;;
    obj | ply | landmarks) echo 8192 ;;
    *) echo 4096 ;;
  esac
}

# ---- build (only the fuzz targets: they need neither the CLI nor the sample generator)
if [[ ! -f $build/build.ninja ]]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DFACERIG_BUILD_FUZZ=ON -DFACERIG_BUILD_TESTS=OFF -DFACERIG_BUILD_BENCH=OFF >/dev/null
fi
targets=()
for r in "${run[@]}"; do targets+=("${r}_fuzz"); done
ninja -C "$build" -j "${FUZZ_BUILD_JOBS:-2}" "${targets[@]}"

# ---- run, one fuzzer at a time
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1}
status=0
for r in "${run[@]}"; do
  work=$build/fuzz/$r
  mkdir -p "$work/corpus" "$work/artifacts"
  dict=()
  [[ -f $root/fuzz/dict/$r.dict ]] && dict=(-dict="$root/fuzz/dict/$r.dict")
  echo "== $r: ${seconds}s, max_len $(max_len "$r"), scratch corpus $work/corpus"
  set +e
  # shellcheck disable=SC2086  # FUZZ_FLAGS is a list of flags
  "$build/fuzz/${r}_fuzz" -max_total_time="$seconds" -max_len="$(max_len "$r")" \
    -rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "${dict[@]}" ${FUZZ_FLAGS:-} \
    "$work/corpus" "$root/fuzz/corpus/$r" >"$work/last-run.log" 2>&1
  rc=$?
  set -e
  # The report and the final stats (progress lines and the recommended dictionary stay in the log).
  sed '/^###### Recommended dictionary/,/^###### End of recommended/d' "$work/last-run.log" |
    grep -vE '^(#[0-9]+|INFO|MERGE)' || true
  if [[ $rc -ne 0 ]]; then
    echo "== $r: FOUND SOMETHING (exit $rc): see $work/artifacts/ and $work/last-run.log" >&2
    status=1
  fi
  if grep -q 'runtime error' "$work/last-run.log"; then
    echo "== $r: undefined behaviour inside tinyobjloader/tinygltf (not fatal there):"
    grep -h 'runtime error' "$work/last-run.log" | sort -u | head -20
  fi
  grep -E '^#[0-9]+.*(DONE|pulse)' "$work/last-run.log" | tail -1 || true
  echo "== $r: scratch corpus now $(find "$work/corpus" -type f | wc -l) files"
  if [[ ${FUZZ_SAVE:-0} == 1 ]]; then
    "$build/fuzz/${r}_fuzz" -merge=1 -max_len="$(max_len "$r")" -rss_limit_mb=2048 -timeout=10 \
      "$root/fuzz/corpus/$r" "$work/corpus" 2>&1 | tail -2
  fi
done
exit $status
