#!/usr/bin/env bash
# The test command, in two sizes.
#
#   tools/run-tests.sh         the newcomer's: installs the missing Debian
#                              packages, configures and builds (Release, with
#                              warnings as errors; the benchmarks are left
#                              out), runs ctest over the whole suite but the
#                              nested CMake builds (label embedding).
#                              ~15 minutes on a fresh 2-core machine.
#   tools/run-tests.sh --all   CI's (.ci/run): the same with the benchmarks
#                              built too and the embedding tests run, then
#                              the whole suite again under
#                              ASan + UBSan, the threaded tests under TSan, and
#                              a fuzz smoke. ~50 minutes on 2 cores.
#
# Times: BENCHMARKS.md, "The test command".
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
matrix=0
case "${1:-}" in
  "") ;;
  --all) matrix=1 ;;
  *) echo "usage: $0 [--all]" >&2; exit 2 ;;
esac
# --all also installs Blender, for the add-on's tests (label blender).
"$root/tools/install-deps.sh" "$([ $matrix = 1 ] && echo blender || echo all)"
# Benchmarks are built (with -Werror) by --all only: ctest runs none of them.
# CHOLMOD (GPL, off in a plain build) is on here so that its path is tested.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_WITH_CHOLMOD=ON \
  -DSHELLIK_BUILD_BENCHMARKS=$([ $matrix = 1 ] && echo ON || echo OFF)
cmake --build "$build" -j"$(nproc)"
# The GPU tests run on lavapipe (Mesa's CPU Vulkan driver), with no window and
# no surface; the tests' own ENVIRONMENT property says the same.
lavapipe=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-$lavapipe} VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-$lavapipe}
# The quick command leaves out the `embedding` label: the package, the
# add_subdirectory and FetchContent consumers and the OGRE sample, each a
# CMake build of its own (500 of ctest's 810 test-seconds); --all runs them,
# and so does `ctest --test-dir build -L embedding`.
# The same for the Blender add-on's tests (label blender, headless Blender,
# ~10 s): --all runs them and fails if Blender is missing
# (SHELLIK_REQUIRE_BLENDER); the Python module's (label python, ~5 s) run in both.
excluded=()
[ $matrix = 1 ] || excluded=(--label-exclude 'embedding|blender')
[ $matrix = 0 ] || export SHELLIK_REQUIRE_BLENDER=1
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --output-junit "$build/ctest-junit.xml" "${excluded[@]}"
# CTest's "100% tests passed" counts skipped tests (GTEST_SKIP: no real data
# in SHELLIK_TEST_DATA_DIR, no AVX2) as passed; the last lines say how many.
data_summary=$("$root/tools/count-real-data-tests.sh" "$build/ctest-junit.xml")
if [ $matrix = 0 ]; then
  echo "$data_summary"
  echo "shellik: the quick test command passed; tools/run-tests.sh --all adds the sanitizers, TSan and the fuzzers"
  exit 0
fi

# The whole suite again under AddressSanitizer and UBSan (a separate build of
# everything but the benchmarks, GPU and demo tests included, on lavapipe);
# any finding is fatal: ASan and UBSan abort, LeakSanitizer fails the test.
# Left out here:
# - the `embedding` tests (Embedding.*): build tests, not memory tests; each
#   configures and builds the runtime in its own folder (nested CMake), which
#   the Release run above already does.
# - real third-party data (SHELLIK_TEST_DATA_DIR, ../shared/data): with it the
#   ASan ctest takes ~3,100 CPU-s (~26 min on 2 cores) instead of ~1,150, and
#   two of those tests pass ctest's 600 s timeout on a loaded machine. The
#   Release run above covers them, and the fuzzers the loaders; here they skip,
#   as on a machine without the data. SHELLIK_ASAN_REAL_DATA=1 runs them.
# Measured on 2 cores (BENCHMARKS.md, "Sanitizer runs of the test command"):
# the build ~13-16 min (1,500-1,900 CPU-s), the ctest ~9.5 min (1,150 CPU-s).
asan_build=${SHELLIK_ASAN_BUILD_DIR:-$build-asan}
# -O1 without debug info: the sanitizers need no more, and it compiles fast.
# Vulkan ON said outright: an older build-asan cached it OFF.
# -Wno-maybe-uninitialized: GCC 12 under -fsanitize=address reports false
# positives inside libstdc++'s <regex> (GCC bug 105616); Release keeps it.
cmake -S "$root" -B "$asan_build" -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -Wno-maybe-uninitialized" \
  -DSHELLIK_SANITIZE=ON -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=ON -DSHELLIK_BUILD_BENCHMARKS=OFF
cmake --build "$asan_build" -j"$(nproc)"
# The Vulkan loader unloads lavapipe and the validation layer before
# LeakSanitizer looks at exit; this keeps them loaded so that their leaks are
# named and suppressed (tools/sanitizers/, where each file says why). With it
# in LD_PRELOAD, ASan no longer comes first: verify_asan_link_order=0.
"${CC:-cc}" -shared -fPIC -O2 -Wall -Wextra -Werror -o "$asan_build/keep_libraries_loaded.so" \
  "$root/tools/sanitizers/keep_libraries_loaded.c"
asan_data=()
[ "${SHELLIK_ASAN_REAL_DATA:-0}" = 1 ] || asan_data=(SHELLIK_TEST_DATA_DIR=/nonexistent)
env "${asan_data[@]}" LD_PRELOAD="$asan_build/keep_libraries_loaded.so" \
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:verify_asan_link_order=0 \
  LSAN_OPTIONS="suppressions=$root/tools/sanitizers/lsan.supp" \
  UBSAN_OPTIONS=halt_on_error=1:abort_on_error=1:print_stacktrace=1 \
  ctest --test-dir "$asan_build" --output-on-failure -j"$(nproc)" --label-exclude embedding

# Threads under ThreadSanitizer: instances sharing an asset on several
# threads, and the baker's threaded binding (a separate build of the baker
# tests only; TSan cannot share a build with ASan). ~4.5 min on 2 cores (484
# CPU-s to build, 7 s to run). The whole suite is green under TSan too, but
# takes ~18 min more (BENCHMARKS.md), so this stays a filter.
tsan_build=${SHELLIK_TSAN_BUILD_DIR:-$build-tsan}
cmake -S "$root" -B "$tsan_build" -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -fsanitize=thread" \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=OFF \
  -DSHELLIK_BUILD_BENCHMARKS=OFF
cmake --build "$tsan_build" -j"$(nproc)" --target baker_tests playback_tests
TSAN_OPTIONS=halt_on_error=1 "$tsan_build/tests/baker_tests" \
  --gtest_filter='Threads.*:ManyRhsCholesky.*:Bake.SameInputGivesIdenticalBytesWhateverTheThreadCount'
# A crowd's ranges on two threads (CrowdJob, issue 24).
TSAN_OPTIONS=halt_on_error=1 "$tsan_build/tests/playback_tests" --gtest_filter='Crowd.*'

# Fuzzers (fuzz/, libFuzzer with ASan + UBSan, clang): a smoke run of every
# target from the seed corpora the build makes from the project's content
# (the main build's baked assets, so the fuzz build bakes nothing). 60 s each
# (issue 14), 8 targets with fuzz_assimp (which runs ~20 s over: one of its
# units can take 10 s), ~8.5 minutes in all; SHELLIK_FUZZ_SECONDS sets another
# length, tools/run-fuzzers.sh runs longer ones (BENCHMARKS.md).
fuzz_build=${SHELLIK_FUZZ_BUILD_DIR:-$build-fuzz}
if [ "${SHELLIK_SKIP_FUZZ:-0}" != 1 ]; then
  cmake -S "$root" -B "$fuzz_build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_CXX_FLAGS=-O1 -DSHELLIK_BUILD_FUZZERS=ON -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=OFF \
    -DSHELLIK_BUILD_DEMO=OFF -DSHELLIK_BUILD_TESTS=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF -DSHELLIK_INSTALL=OFF \
    "-DSHELLIK_FUZZ_CONTENT_DIR=$build/content"
  cmake --build "$fuzz_build" -j"$(nproc)" --target shellik_fuzzers
  "$root/tools/run-fuzzers.sh" "$fuzz_build" "${SHELLIK_FUZZ_SECONDS:-60}"
fi

echo "$data_summary"
