#!/usr/bin/env bash
# Fuzzes every parser with libFuzzer (clang-14, AddressSanitizer + UndefinedBehaviorSanitizer):
# builds the targets, writes the seed corpus from the real data, replays the committed
# regression inputs (fuzz/regressions/<target>/), then fuzzes each target for SECONDS.
# A crash stops the script with a non-zero status; the input is left in BUILD/fuzz/crashes/.
#
#   scripts/fuzz.sh                  25 s per target (CI runs 20)
#   scripts/fuzz.sh 600 dicom tiff   longer, some targets only (local hunting)
#
# BUILD is $VOLTEX_FUZZ_BUILD or build-fuzz; an existing VOLTEX_FUZZ=ON build is reused.
# Found a crash? Fix it, copy the input to fuzz/regressions/<target>/, rerun.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=${1:-25}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then targets=(nrrd nifti raw dicom tiff ktx2 scene tf suite); fi
build=${VOLTEX_FUZZ_BUILD:-build-fuzz}
jobs=${VOLTEX_JOBS:-2}

if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang-14 CXX=clang++-14 cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DVOLTEX_FUZZ=ON
fi
cmake --build "$build" -j"$jobs" --target fuzz_all

seeds="$build/fuzz/seeds"
rm -rf "$seeds"
"$build/fuzz/fuzz_make_seeds" "$seeds"
mkdir -p "$build/fuzz/crashes"

# Leaks are reported too (LSan is part of ASan): a parser that leaks on some input fails.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}

summary=()
for t in "${targets[@]}"; do
  fuzzer="$build/fuzz/fuzz_$t"
  regressions="fuzz/regressions/$t"
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    echo "fuzz: $t: replaying $(ls "$regressions" | wc -l) regression input(s)"
    "$fuzzer" -runs=0 "$regressions" > "$build/fuzz/$t-regressions.log" 2>&1 ||
      { cat "$build/fuzz/$t-regressions.log"; echo "fuzz: $t: a regression input fails again"; exit 1; }
  fi
  corpus="$build/fuzz/corpus/$t"
  mkdir -p "$corpus" "$seeds/$t"
  log="$build/fuzz/$t.log"
  echo "fuzz: $t: ${seconds} s"
  # -timeout: an input that takes 10 s is a hang. -malloc_limit_mb: no input of at most 64 KiB
  # justifies one allocation over 512 MiB (compressed pixels may expand 1000:1 into floats,
  # about 320 MiB at most), so a bigger one means a size was believed without checking.
  if ! "$fuzzer" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 \
       -max_len=65536 \
       -print_final_stats=1 -artifact_prefix="$build/fuzz/crashes/$t-" \
       "$corpus" "$seeds/$t" > "$log" 2>&1; then
    tail -n 60 "$log"
    echo "fuzz: $t: CRASH (input in $build/fuzz/crashes/)"
    exit 1
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  summary+=("$t: $runs inputs in ${seconds} s ($speed/s), corpus $(ls "$corpus" | wc -l) files")
done
echo "fuzz: no crashes"
printf '  %s\n' "${summary[@]}"
