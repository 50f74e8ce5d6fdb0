# The baker from Python: the same bytes as shellik-bake for the same input,
# whether from the file (bake_file) or from arrays (bake).
import json
import os
import tempfile
import unittest

import numpy as np

import shellik
from support import cli_bake, content


class BakeFileTest(unittest.TestCase):
    def test_bake_file_with_a_description_gives_the_cli_bytes(self):
        glb, desc = content("bar.glb"), content("bar.bake.json")
        result = shellik.bake_file(glb, description=desc)
        self.assertEqual(result.data, cli_bake([glb, "-d", desc]))
        self.assertEqual(result.report["render"]["vertices"], shellik.Asset(result.data).render_vertex_count)

    def test_keywords_are_the_cli_flags(self):
        glb = content("bar.glb")
        with open(content("bar.bake.json")) as f:
            desc = json.load(f)
        top = next(h["vertices"] for h in desc["handles"] if h["name"] == "top")
        bottom = next(h["vertices"] for h in desc["handles"] if h["name"] == "bottom")
        flags = [glb, "--levels", "100,60", "--handle", "top=" + ",".join(map(str, top)),
                 "--frozen", "bottom=" + ",".join(map(str, bottom)), "--regions", "2", "--bend-drop-margin", "0.25"]
        result = shellik.bake_file(glb, levels=[100, 60], handles={"top": top}, frozen={"bottom": bottom},
                                   regions=2, bend_drop_margin=0.25)
        self.assertEqual(result.data, cli_bake(flags))
        # A different option gives other bytes (the comparison can fail).
        other = shellik.bake_file(glb, levels=[100, 60], handles={"top": top}, frozen={"bottom": bottom})
        self.assertNotEqual(other.data, result.data)

    def test_a_description_dict_and_file_are_the_same(self):
        path = content("helix.bake.json")
        with open(path) as f:
            desc = json.load(f)
        a = shellik.bake_file(content("helix.glb"), description=path)
        b = shellik.bake_file(content("helix.glb"), description=desc)
        self.assertEqual(a.data, b.data)

    def test_output_and_report_are_written(self):
        with tempfile.TemporaryDirectory() as tmp:
            out, report = os.path.join(tmp, "bar.shk"), os.path.join(tmp, "bar.json")
            r = shellik.bake_file(content("bar.glb"), out, description=content("bar.bake.json"), report=report)
            with open(out, "rb") as f:
                self.assertEqual(f.read(), r.data)
            with open(report) as f:
                self.assertEqual(json.load(f)["examples"], r.report["examples"])
            self.assertEqual(sorted(os.listdir(tmp)), ["bar.json", "bar.shk"])  # no temporary left behind


class BakeArraysTest(unittest.TestCase):
    def test_arrays_of_the_importer_give_the_cli_bytes(self):
        glb, desc = content("helix.glb"), content("helix.bake.json")
        d = shellik.import_pose_set(glb)
        self.assertEqual(d["rest"].dtype, np.float64)
        self.assertEqual(d["triangles"].shape[1], 3)
        result = shellik.bake(d["rest"], d["triangles"], d["examples"], example_names=d["names"], parts=d["parts"],
                              description=desc)
        self.assertEqual(result.data, cli_bake([glb, "-d", desc]))

    def test_painted_inertia_array_gives_the_cli_bytes(self):
        glb, desc = content("creature.glb"), content("creature.bake.json")
        d = shellik.import_pose_set(glb)
        with open(desc) as f:
            description = json.load(f)
        self.assertEqual(description["inertia_attribute"], "_INERTIA")
        del description["inertia_attribute"]  # the array below paints it
        result = shellik.bake(d["rest"], d["triangles"], np.stack(d["examples"]), example_names=d["names"],
                              inertia=d["attributes"]["_INERTIA"], parts=d["parts"], description=description)
        self.assertEqual(result.data, cli_bake([glb, "-d", desc]))

    def test_export_glb_then_cli_is_bake_of_the_quantized_arrays(self):
        d = shellik.import_pose_set(content("bar.glb"))
        rng = np.random.default_rng(7)
        rest = d["rest"] + rng.normal(scale=1e-3, size=d["rest"].shape)
        examples = [e + rng.normal(scale=1e-3, size=e.shape) for e in d["examples"]]
        with open(content("bar.bake.json")) as f:
            desc = json.load(f)
        with tempfile.TemporaryDirectory() as tmp:
            glb = os.path.join(tmp, "noisy.glb")
            shellik.export_glb(glb, rest, d["triangles"], examples, example_names=d["names"])
            cli = cli_bake([glb, "-d", content("bar.bake.json")])
        q_rest, q_examples = shellik.quantize_for_gltf(rest, examples)
        self.assertEqual(shellik.bake(q_rest, d["triangles"], q_examples, example_names=d["names"],
                                      parts=d["parts"], description=desc).data, cli)
        # Unquantized arrays are another input: other bytes.
        self.assertNotEqual(shellik.bake(rest, d["triangles"], examples, example_names=d["names"],
                                         parts=d["parts"], description=desc).data, cli)


class ProgressTest(unittest.TestCase):
    def test_progress_reports_every_step(self):
        steps = []
        shellik.bake_file(content("bar.glb"), description=content("bar.bake.json"),
                          progress=lambda step, fraction: steps.append((step, fraction)))
        names = [s for s, _ in steps]
        self.assertEqual(names[0], "weld")
        self.assertEqual(steps[-1], ("done", 1.0))
        self.assertTrue(any(n.startswith("binding") for n in names))

    def test_an_exception_in_progress_is_raised_and_nothing_is_written(self):
        def stop(step, fraction):
            if step.startswith("binding"):
                raise KeyboardInterrupt("stop")
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bar.shk")
            with self.assertRaises(KeyboardInterrupt):
                shellik.bake_file(content("bar.glb"), out, description=content("bar.bake.json"), progress=stop)
            self.assertEqual(os.listdir(tmp), [])


if __name__ == "__main__":
    unittest.main()
