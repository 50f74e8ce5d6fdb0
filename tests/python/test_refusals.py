# Bad input raises shellik.Error with the Status code and changes nothing:
# the instance's state, the caller's buffers and the files on disk stay as
# they were, and the next frame is what it would have been.
import os
import tempfile
import unittest

import numpy as np

import shellik
from support import asset, content

E = shellik.ErrorCode


def state(inst):
    p, n = inst.upsample()
    return inst.coarse_positions.copy(), inst.alpha.copy(), p, n


class RuntimeRefusalsTest(unittest.TestCase):
    def setUp(self):
        self.a = asset("creature.shk")
        self.n = self.a.render_vertex_count
        self.inst = shellik.Instance(self.a, level=1)
        self.twin = shellik.Instance(self.a, level=1)
        self.good = {"foot_fl": self.a.handle_rest_centroid("foot_fl", 1) + [0.0, 0.03, 0.0]}
        for i in (self.inst, self.twin):
            i.set_targets(self.good)
            i.solve(shellik.frame_settings(2))

    def refused(self, code, fn, *args, **kwargs):
        before = state(self.inst)
        with self.assertRaises(shellik.Error) as caught:
            fn(*args, **kwargs)
        self.assertEqual(caught.exception.code, code, str(caught.exception))
        after = state(self.inst)
        for x, y in zip(before, after):
            self.assertEqual(x.tobytes(), y.tobytes())
        return caught.exception

    def assert_next_frame_unchanged(self):
        step = {"foot_fl": self.a.handle_rest_centroid("foot_fl", 1) + [0.0, 0.035, 0.0]}
        for i in (self.inst, self.twin):
            i.set_targets(step)
            i.solve(shellik.frame_settings(2))
        for x, y in zip(state(self.inst), state(self.twin)):
            self.assertEqual(x.tobytes(), y.tobytes())

    def test_wrong_output_buffers(self):
        for bad in (np.zeros((self.n, 3), np.float64), np.zeros((self.n, 4), np.float32),
                    np.zeros((self.n - 1, 3), np.float32), np.zeros((3, self.n), np.float32).T,
                    bytearray(12 * self.n), [0.0] * (3 * self.n)):
            snapshot = bytes(memoryview(bad)) if not isinstance(bad, list) else None
            self.refused(E.INVALID_ARGUMENT, self.inst.upsample, bad)
            if snapshot is not None:
                self.assertEqual(bytes(memoryview(bad)), snapshot)  # not written
        frozen = np.zeros((self.n, 3), np.float32)
        frozen.flags.writeable = False
        self.refused(E.INVALID_ARGUMENT, self.inst.upsample, frozen)
        self.assert_next_frame_unchanged()

    def test_bad_targets(self):
        p = self.a.handle_rest_centroid("foot_fl", 1)
        self.refused(E.NON_FINITE_INPUT, self.inst.set_targets, {"foot_fl": [np.nan, 0.0, 0.0]})
        e = self.refused(E.INVALID_ARGUMENT, self.inst.set_targets, {"paw": p})
        self.assertIn("foot_fl", e.message)  # names the handles there are
        self.refused(E.INDEX_OUT_OF_RANGE, self.inst.set_targets, {99: p})
        self.refused(E.INVALID_ARGUMENT, self.inst.set_targets, {"torso": p})  # frozen
        self.refused(E.OUT_OF_REACH, self.inst.set_targets, {"foot_fl": p + 1e6})
        self.refused(E.INVALID_ARGUMENT, self.inst.set_targets, {"foot_fl": [1.0, 2.0]})
        self.refused(E.INVALID_ARGUMENT, self.inst.set_targets, {"foot_fl": ["a", "b", "c"]})
        # Half good, half bad: the good half is not applied either.
        self.refused(E.NON_FINITE_INPUT, self.inst.set_targets, {"foot_fr": p, "foot_fl": [0.0, np.inf, 0.0]})
        self.assert_next_frame_unchanged()

    def test_bad_settings_and_alpha(self):
        s = shellik.frame_settings()
        s.max_iterations = -3
        self.refused(E.INVALID_ARGUMENT, self.inst.solve, s)
        s = shellik.frame_settings()
        s.stretch_stiffness = float("nan")
        before = state(self.inst)
        with self.assertRaises(shellik.Error):
            self.inst.solve(s)
        for x, y in zip(before, state(self.inst)):
            self.assertEqual(x.tobytes(), y.tobytes())
        fixed = shellik.Instance(self.a, level=1, solve_alpha=False)
        with self.assertRaises(shellik.Error) as caught:
            fixed.solve(shellik.frame_settings(), alpha=[0.5])  # one weight per example
        self.assertEqual(caught.exception.code, E.INVALID_ARGUMENT)
        self.assert_next_frame_unchanged()

    def test_refused_frame_job_changes_nothing(self):
        targets = shellik.Targets(self.a, ["foot_fl"])
        targets.points[0] = self.good["foot_fl"]
        positions = np.full((self.n, 3), 7.0, np.float32)
        job = shellik.FrameJob(self.inst, targets=targets, positions=positions)
        targets.points[0, 1] = np.nan
        self.refused(E.NON_FINITE_INPUT, job.run)
        self.assertTrue((positions == 7.0).all())
        targets.weights[0] = 2.0  # a finite weight on a hard handle
        targets.points[0] = self.good["foot_fl"]
        self.refused(E.INVALID_ARGUMENT, job.run)
        self.assertTrue((positions == 7.0).all())
        with self.assertRaises(shellik.Error):
            shellik.FrameJob(self.inst, positions=np.zeros((self.n, 3), np.float64))
        self.assert_next_frame_unchanged()

    def test_bad_instances(self):
        with self.assertRaises(shellik.Error) as caught:
            shellik.Instance(self.a, level=5)
        self.assertEqual(caught.exception.code, E.INVALID_ARGUMENT)
        with self.assertRaises(shellik.Error):
            shellik.Instance(self.a, upsampler="gpu")
        with self.assertRaises(shellik.Error):
            shellik.Instance(self.a, soft_handles=["torso"])  # frozen handles cannot be soft


class AssetRefusalsTest(unittest.TestCase):
    def test_corrupt_assets(self):
        with open(content("bar.shk"), "rb") as f:
            good = bytearray(f.read())
        for bad, code in ((good[:100], E.CORRUPT_ASSET), (b"", E.CORRUPT_ASSET),
                          (good[:-16], E.CORRUPT_ASSET)):
            with self.assertRaises(shellik.Error) as caught:
                shellik.Asset(bytes(bad))
            self.assertEqual(caught.exception.code, code)
        flipped = bytearray(good)
        flipped[len(flipped) // 2] ^= 0x40
        with self.assertRaises(shellik.Error) as caught:
            shellik.Asset(flipped)
        self.assertEqual(caught.exception.code, E.CORRUPT_ASSET)
        with self.assertRaises(shellik.Error):
            shellik.Asset.load("/nonexistent/x.shk")


class BakeRefusalsTest(unittest.TestCase):
    def setUp(self):
        self.d = shellik.import_pose_set(content("bar.glb"))
        self.handles = {"top": [384, 385, 386]}

    def bake(self, rest=None, triangles=None, examples=None, **kw):
        kw.setdefault("handles", self.handles)
        kw.setdefault("levels", [150])
        return shellik.bake(self.d["rest"] if rest is None else rest,
                            self.d["triangles"] if triangles is None else triangles,
                            self.d["examples"] if examples is None else examples, **kw)

    def refused(self, code, **kw):
        with self.assertRaises(shellik.Error) as caught:
            self.bake(**kw)
        self.assertEqual(caught.exception.code, code, str(caught.exception))
        return caught.exception

    def test_bad_arrays(self):
        self.bake()  # the good input bakes
        rest = self.d["rest"].copy()
        rest[5, 1] = np.nan
        self.refused(E.NON_FINITE_INPUT, rest=rest)
        self.refused(E.INVALID_ARGUMENT, triangles=self.d["triangles"].astype(np.float64))
        self.refused(E.INVALID_ARGUMENT, rest=self.d["rest"][:, :2])
        self.refused(E.INVALID_ARGUMENT, examples=[self.d["examples"][0][:-1]])
        bad = self.d["triangles"].copy()
        bad[0, 0] = len(rest) + 5
        self.refused(E.INDEX_OUT_OF_RANGE, triangles=bad)
        self.refused(E.INDEX_OUT_OF_RANGE, handles={"top": [10 ** 6]})
        self.refused(E.INVALID_ARGUMENT, exclude_examples=["no_such_example"])
        self.refused(E.INVALID_ARGUMENT, stiffness=np.zeros(len(rest)))  # stiffness must be > 0
        self.refused(E.INVALID_ARGUMENT, regions=0)

    def test_a_non_manifold_mesh_the_shell_cannot_use(self):
        # A vertex no triangle uses: the shell needs every vertex on a face.
        rest = np.vstack([self.d["rest"], [[9.0, 9.0, 9.0]]])
        examples = [np.vstack([e, [[9.0, 9.0, 9.0]]]) for e in self.d["examples"]]
        e = self.refused(E.ISOLATED_VERTEX, rest=rest, examples=examples)
        self.assertIn(str(len(rest) - 1), e.message)

    def test_a_refused_bake_file_leaves_the_old_output(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "bar.shk")
            with open(out, "wb") as f:
                f.write(b"old")
            with self.assertRaises(shellik.Error):
                shellik.bake_file(content("bar.glb"), out, handles={"top": [10 ** 6]})
            with self.assertRaises(shellik.Error):
                shellik.bake_file(os.path.join(tmp, "missing.glb"), out)
            with open(out, "rb") as f:
                self.assertEqual(f.read(), b"old")
            self.assertEqual(os.listdir(tmp), ["bar.shk"])


if __name__ == "__main__":
    unittest.main()
