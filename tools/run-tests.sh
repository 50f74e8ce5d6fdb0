#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine (missing packages only), builds everything
# with warnings as errors, and runs the whole test suite.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SHELLIK_BUILD_DIR:-$root/build}
"$root/tools/install-deps.sh" all
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSHELLIK_WARNINGS_AS_ERRORS=ON
cmake --build "$build" -j"$(nproc)"
# The GPU tests run on lavapipe (Mesa's CPU Vulkan driver), with no window and
# no surface; the tests' own ENVIRONMENT property says the same.
lavapipe=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
export VK_DRIVER_FILES=${VK_DRIVER_FILES:-$lavapipe} VK_ICD_FILENAMES=${VK_ICD_FILENAMES:-$lavapipe}
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --output-junit "$build/ctest-junit.xml"
# CTest's "100% tests passed" counts skipped tests (GTEST_SKIP: no real data
# in SHELLIK_TEST_DATA_DIR, no AVX2) as passed; the last lines say how many.
data_summary=$("$root/tools/count-real-data-tests.sh" "$build/ctest-junit.xml")

# Untrusted input under AddressSanitizer and UBSan: the asset loader and the
# importers fed truncated and corrupted bytes (a separate, sanitized build of
# the baker tests only).
asan_build=${SHELLIK_ASAN_BUILD_DIR:-$build-asan}
# -O1 without debug info: the sanitizers need no more, and it compiles fast.
cmake -S "$root" -B "$asan_build" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DSHELLIK_SANITIZE=ON \
  -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF
cmake --build "$asan_build" -j"$(nproc)" --target baker_tests
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$asan_build/tests/baker_tests" \
  --gtest_filter='*Corrupt*:*Truncat*:*RandomByteFlips*:AssetContainer.*:BakeCli.BadInput*'

# Threads under ThreadSanitizer: instances sharing an asset on several
# threads, and the baker's threaded binding (a separate build of the baker
# tests only; TSan cannot share a build with ASan).
tsan_build=${SHELLIK_TSAN_BUILD_DIR:-$build-tsan}
cmake -S "$root" -B "$tsan_build" -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -fsanitize=thread" \
  -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=OFF \
  -DSHELLIK_BUILD_BENCHMARKS=OFF
cmake --build "$tsan_build" -j"$(nproc)" --target baker_tests
TSAN_OPTIONS=halt_on_error=1 "$tsan_build/tests/baker_tests" \
  --gtest_filter='Threads.*:ManyRhsCholesky.*:Bake.SameInputGivesIdenticalBytesWhateverTheThreadCount'

# Fuzzers (fuzz/, libFuzzer with ASan + UBSan, clang): a smoke run of every
# target from the seed corpora the build makes from the project's content
# (the main build's baked assets, so the fuzz build bakes nothing). 20 s each
# by default, not 60: the instrumented build already adds ~10 minutes on two
# cores and CI must stay under 30; SHELLIK_FUZZ_SECONDS=60 for the full
# smoke, tools/run-fuzzers.sh for longer runs (BENCHMARKS.md).
fuzz_build=${SHELLIK_FUZZ_BUILD_DIR:-$build-fuzz}
if [ "${SHELLIK_SKIP_FUZZ:-0}" != 1 ]; then
  cmake -S "$root" -B "$fuzz_build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_CXX_FLAGS=-O1 -DSHELLIK_BUILD_FUZZERS=ON -DSHELLIK_WARNINGS_AS_ERRORS=ON -DSHELLIK_BUILD_VULKAN=OFF \
    -DSHELLIK_BUILD_DEMO=OFF -DSHELLIK_BUILD_TESTS=OFF -DSHELLIK_BUILD_BENCHMARKS=OFF -DSHELLIK_INSTALL=OFF \
    "-DSHELLIK_FUZZ_CONTENT_DIR=$build/content"
  cmake --build "$fuzz_build" -j"$(nproc)" --target shellik_fuzzers
  "$root/tools/run-fuzzers.sh" "$fuzz_build" "${SHELLIK_FUZZ_SECONDS:-20}"
fi

echo "$data_summary"
