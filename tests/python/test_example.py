# examples/python/bake_folder.py: a folder of glTF files becomes assets with
# shellik-bake's bytes; a bad file is reported and the others are baked.
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

from support import SOURCE, cli_bake, content

SCRIPT = os.path.join(SOURCE, "examples", "python", "bake_folder.py")


class BakeFolderTest(unittest.TestCase):
    def test_bakes_a_folder(self):
        with tempfile.TemporaryDirectory() as tmp:
            src, out = os.path.join(tmp, "in"), os.path.join(tmp, "out")
            os.mkdir(src)
            for name in ("bar", "helix"):
                shutil.copy(content(name + ".glb"), src)
                shutil.copy(content(name + ".bake.json"), src)
            with open(os.path.join(src, "broken.glb"), "wb") as f:
                f.write(b"glTF not really")
            run = subprocess.run([sys.executable, SCRIPT, src, out, "--jobs", "2"], capture_output=True, text=True,
                                 env=os.environ)
            self.assertEqual(run.returncode, 1, run.stderr)  # broken.glb failed
            self.assertIn("FAILED broken", run.stdout)
            self.assertIn("ok     bar", run.stdout)
            self.assertIn("3/3", run.stderr)  # the progress bar reached the end
            self.assertEqual(sorted(os.listdir(out)), ["bar.shk", "helix.shk"])
            for name in ("bar", "helix"):
                with open(os.path.join(out, name + ".shk"), "rb") as f:
                    self.assertEqual(f.read(), cli_bake([content(name + ".glb"), "-d", content(name + ".bake.json")]))


if __name__ == "__main__":
    unittest.main()
