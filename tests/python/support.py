# Shared by the Python tests: where the build's content, shellik-bake and the
# real test data are (CTest's environment, python/CMakeLists.txt).
import os
import subprocess
import tempfile
import unittest

import shellik

CONTENT = os.environ.get("SHELLIK_CONTENT_DIR", "")
BAKE = os.environ.get("SHELLIK_BAKE", "")
DATA = os.environ.get("SHELLIK_TEST_DATA_DIR", "")
SOURCE = os.environ.get("SHELLIK_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))


def content(name):
    path = os.path.join(CONTENT, name)
    if not os.path.exists(path):
        raise unittest.SkipTest("the build's content %s is missing (SHELLIK_CONTENT_DIR=%r)" % (name, CONTENT))
    return path


def cli_bake(args):
    """Runs shellik-bake; returns the asset bytes it wrote."""
    if not BAKE or not os.path.exists(BAKE):
        raise unittest.SkipTest("no shellik-bake (SHELLIK_BAKE=%r)" % BAKE)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "cli.shk")
        subprocess.run([BAKE, *args, "-o", out, "-q"], check=True)
        with open(out, "rb") as f:
            return f.read()


_assets = {}


def asset(name):
    """The build's own baked asset (opened once per test process)."""
    if name not in _assets:
        _assets[name] = shellik.Asset.load(content(name))
    return _assets[name]
