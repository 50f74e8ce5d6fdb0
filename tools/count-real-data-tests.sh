#!/usr/bin/env bash
# Reads CTest's JUnit file (ctest --output-junit FILE) and says how many tests
# ran on real third-party data and how many skipped because it was missing.
# A test that looks for such data prints "shellik-test-data: used|missing
# PATH" (tests/support/test_files.h); GoogleTest skips show as status="notrun"
# or "skipped" with a "Skipped" line in the output.
set -euo pipefail
junit=${1:?usage: count-real-data-tests.sh CTEST_JUNIT.xml}
awk '
  /<testcase / {
    used = 0; missing = 0; skipped = 0; total++
    if ($0 ~ /status="(notrun|skipped|disabled)"/) skipped = 1
  }
  /shellik-test-data: used / { used = 1 }
  /shellik-test-data: missing / { missing = 1 }
  /^\[  SKIPPED \]/ { skipped = 1 }
  /<\/testcase>/ {
    if (used || missing) {
      data++
      if (skipped && missing) data_skipped++
      else if (!skipped) data_ran++
    }
    if (skipped) all_skipped++
  }
  END {
    printf "shellik: %d of %d tests use real data (SHELLIK_TEST_DATA_DIR): %d ran, %d skipped because it is missing; %d tests skipped in all\n",
      data, total, data_ran, data_skipped, all_skipped
    if (total > 0) printf "shellik: %d of %d tests (%.0f%%) need no real data\n", total - data, total, 100.0 * (total - data) / total
  }' "$junit"
