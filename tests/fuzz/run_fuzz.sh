#!/usr/bin/env bash
# Builds tests/fuzz/import_fuzz.cpp with clang++ and libFuzzer (address and undefined-behaviour
# sanitizers on) against the geometry sources, then fuzzes the import path for a short budget
# from the seed corpus in tests/fuzz/corpus. GCC is the project compiler and has no libFuzzer,
# so this build lives beside the CMake one.
#
#   tests/fuzz/run_fuzz.sh BUILD_DIR --runs N     N inputs from a fresh corpus and a fixed seed,
#                                                 on any machine (the ctest entry)
#   tests/fuzz/run_fuzz.sh BUILD_DIR [SECONDS]    a campaign that keeps BUILD_DIR/work-corpus between
#                                                 runs (SECONDS defaults to $SLOSH_FUZZ_SECONDS or 20)
#
# Why two modes: a time budget explores as far as the machine's speed allows, so a slow CI machine
# and a fast desk one try different inputs, and CI once failed on an input no run here had reached.
# The ctest entry therefore runs a fixed count from a fixed seed and an empty work corpus. Runs
# still differ a little (coverage that depends on thread timing and addresses: Embree builds its
# tree on threads), so the count bounds the work, not the exact inputs. Campaigns look for new
# failures; each one found goes into tests/fuzz/corpus, which both modes start from.
#
# Exit 0: no crash, sanitizer report or hang in the budget. Non-zero: the crashing input is left
# in BUILD_DIR/artifacts; fix the bug and copy the input into tests/fuzz/corpus as a regression.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=${1:?usage: run_fuzz.sh BUILD_DIR [SECONDS]}
budget=(-max_total_time="${2:-${SLOSH_FUZZ_SECONDS:-20}}")
if [ "${2:-}" = --runs ]; then
  budget=(-runs="${3:?usage: run_fuzz.sh BUILD_DIR --runs N}")
  rm -rf "$out/work-corpus"  # a fresh corpus: the inputs follow from the seed corpus and -seed alone
fi
mkdir -p "$out/obj" "$out/work-corpus" "$out/artifacts"
rm -f "$out"/artifacts/*  # only this run's findings

cxx=${SLOSH_FUZZ_CXX:-clang++}
if ! command -v "$cxx" > /dev/null; then
  echo "run_fuzz: $cxx not found; install the Debian packages clang, libclang-rt-14-dev and libomp-14-dev (tools/install-deps.sh)" >&2
  exit 1
fi
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -fopenmp -fsanitize=address,undefined -fno-sanitize-recover=undefined
       -I"$root" $(pkg-config --cflags eigen3 assimp fmt))
libs=($(pkg-config --libs assimp fmt) -lembree3)

# The libFuzzer runtime and libomp come in packages of their own: say which one is missing.
probe="$out/probe.cpp"
printf '#include <omp.h>\n#include <cstdint>\n#include <cstddef>\nextern "C" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return omp_get_max_threads() > 0 ? 0 : 1; }\n' > "$probe"
if ! "$cxx" -fsanitize=fuzzer,address,undefined -fopenmp "$probe" -o "$out/probe" 2> "$out/probe.log"; then
  echo "run_fuzz: $cxx cannot build a libFuzzer target with OpenMP; install libclang-rt-14-dev (libFuzzer) and libomp-14-dev (OpenMP for clang):" >&2
  cat "$out/probe.log" >&2
  exit 1
fi

# Rebuild an object when its source or any project header is newer than it (a few seconds each).
sources=(geometry/isolate.cpp geometry/mesh.cpp geometry/mesh_import.cpp geometry/mesh_check.cpp geometry/wall_index.cpp geometry/winding_number.cpp)
newest_header=$(find "$root/core" "$root/geometry" -name '*.hpp' -printf '%T@\n' | sort -n | tail -1)
objects=()
for s in "${sources[@]}" tests/fuzz/import_fuzz.cpp; do
  o="$out/obj/$(basename "${s%.cpp}").o"
  objects+=("$o")
  src_time=$(stat -c %Y "$root/$s")
  if [ ! -e "$o" ] || [ "$(stat -c %Y "$o")" -lt "$src_time" ] || [ "$(stat -c %Y "$o")" -lt "${newest_header%.*}" ]; then
    extra=()
    [ "$s" = tests/fuzz/import_fuzz.cpp ] && extra=(-fsanitize=fuzzer)
    [ "$s" != tests/fuzz/import_fuzz.cpp ] && extra=(-fsanitize=fuzzer-no-link)
    echo "run_fuzz: compiling $s"
    "$cxx" "${flags[@]}" "${extra[@]}" -c "$root/$s" -o "$o"
  fi
done
"$cxx" -fsanitize=fuzzer,address,undefined -fopenmp "${objects[@]}" "${libs[@]}" -o "$out/import_fuzz"

# One thread: the fuzzer is the parallelism, and reports stay reproducible.
export OMP_NUM_THREADS=1 OMP_WAIT_POLICY=passive TMPDIR="$out"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions="$root/tests/fuzz/lsan.supp"
echo "run_fuzz: fuzzing (${budget[*]}) from $(ls "$root/tests/fuzz/corpus" | wc -l) seeds"
status=0
# -detect_leaks=0 turns off libFuzzer's leak scan after every new input (2 s each here, a hundred
# times the input itself); leaks are still checked once, at exit.
"$out/import_fuzz" -seed=1 "${budget[@]}" -max_len=4096 -timeout=10 -rss_limit_mb=2048 -detect_leaks=0 -print_final_stats=1 \
  -artifact_prefix="$out/artifacts/" "$out/work-corpus" "$root/tests/fuzz/corpus" > "$out/fuzz.log" 2>&1 || status=$?
grep -v -e ' NEW ' -e ' REDUCE ' -e ' pulse ' -e ' INITED ' "$out/fuzz.log" | tail -40
if [ "$status" -ne 0 ]; then
  echo "run_fuzz: FAIL (libFuzzer exit $status); crashing input: $(ls "$out"/artifacts/* 2>/dev/null | head -1)" >&2
  exit 1
fi
echo "run_fuzz: ok"
