#!/usr/bin/env bash
# Runs one add-on test in headless Blender: blender -b --factory-startup
# --python TEST, with a user folder of its own (the add-on is installed from
# its zip there, never into the user's Blender). Exit 77 (CTest: skipped)
# where no blender is installed, unless SHELLIK_REQUIRE_BLENDER=1 (the
# matrix, tools/run-tests.sh --all, installs it and must run these).
set -euo pipefail
test_script=$1
blender=${SHELLIK_BLENDER:-$(command -v blender || true)}
if [ -z "$blender" ]; then
  if [ "${SHELLIK_REQUIRE_BLENDER:-0}" = 1 ]; then
    echo "FAILED: no blender, and SHELLIK_REQUIRE_BLENDER=1 (tools/install-deps.sh blender installs it)" >&2
    exit 1
  fi
  echo "SKIPPED: no blender executable (tools/install-deps.sh blender installs it)"
  exit 77
fi
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
export BLENDER_USER_CONFIG=$home/config BLENDER_USER_SCRIPTS=$home/scripts SHELLIK_TEST_TMP=$home
# --python-exit-code: an exception in the script fails the test.
"$blender" -b --factory-startup --python-exit-code 1 --python "$test_script" -- 2>&1
