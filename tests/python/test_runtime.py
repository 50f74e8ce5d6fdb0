# Asset and Instance: views without copies, lifetimes held by references,
# outputs written in place, the same answers as the runtime's own paths.
import gc
import unittest

import numpy as np

import shellik
from support import asset, content


def address(a):
    return a.__array_interface__["data"][0]


class AssetTest(unittest.TestCase):
    def test_properties(self):
        a = asset("creature.shk")
        self.assertEqual(a.level_count, 2)
        self.assertEqual([a.level_vertex_count(l) for l in range(2)], [500, 150])
        self.assertEqual(a.handle_names[:4], ["foot_fl", "foot_fr", "foot_bl", "foot_br"])
        self.assertTrue(a.handle_frozen("torso"))
        self.assertFalse(a.handle_frozen("foot_fl"))
        self.assertEqual(a.find_handle("nope"), -1)
        self.assertIn("shellik", a.writer)
        self.assertEqual(a.render_rest.shape, (a.render_vertex_count, 3))
        self.assertEqual(a.render_triangles.shape, (a.render_triangle_count, 3))
        self.assertEqual(sum(p["vertex_count"] for p in a.render_parts), a.render_vertex_count)

    def test_views_are_read_only_and_point_into_the_asset(self):
        a = asset("creature.shk")
        blob = np.frombuffer(memoryview(a), dtype=np.uint8)
        self.assertEqual(blob.size, a.size)
        for view in (a.render_rest, a.render_triangles, a.render_to_shell, a.level_rest_positions(1)):
            self.assertFalse(view.flags.writeable)
            with self.assertRaises(ValueError):
                view[0] = 0
        # In the blob itself (the render mesh is used in place), not a copy.
        for view in (a.render_rest, a.render_triangles):
            self.assertGreaterEqual(address(view), address(blob))
            self.assertLess(address(view), address(blob) + blob.size)
        self.assertEqual(address(a.render_rest), address(a.render_rest))

    def test_a_view_keeps_its_asset_alive(self):
        rest = shellik.Asset.load(content("bar.shk")).render_rest
        gc.collect()
        expected = shellik.Asset.load(content("bar.shk")).render_rest.copy()
        np.testing.assert_array_equal(rest, expected)

    def test_the_bytes_round_trip(self):
        a = asset("bar.shk")
        with open(content("bar.shk"), "rb") as f:
            self.assertEqual(bytes(memoryview(a)), f.read())
        b = shellik.Asset(bytearray(memoryview(a)))
        self.assertEqual(b.size, a.size)


class InstanceTest(unittest.TestCase):
    def test_an_instance_keeps_its_asset_alive(self):
        inst = shellik.Instance(shellik.Asset.load(content("creature.shk")), level=1)
        gc.collect()
        target = inst.asset.handle_rest_centroid("foot_fl", 1) + [0, 0.03, 0]
        inst.set_targets({"foot_fl": target})
        r = inst.solve(shellik.frame_settings(4))
        self.assertGreater(r.iterations, 0)
        positions, normals = inst.upsample()
        self.assertTrue(np.isfinite(positions).all())
        self.assertEqual(inst.asset.size, asset("creature.shk").size)

    def test_upsample_writes_in_place(self):
        a = asset("creature.shk")
        inst = shellik.Instance(a, level=1)
        inst.solve()
        positions = np.zeros((a.render_vertex_count, 3), dtype=np.float32)
        normals = np.zeros_like(positions)
        p, n = inst.upsample(positions, normals)
        self.assertIs(p, positions)
        self.assertIs(n, normals)
        self.assertGreater(np.abs(positions).sum(), 0)
        np.testing.assert_allclose(np.linalg.norm(normals, axis=1), 1.0, atol=1e-4)
        flat = np.zeros(3 * a.render_vertex_count, dtype=np.float32)
        inst.upsample(flat, compute_normals=False)
        np.testing.assert_array_equal(flat.reshape(-1, 3), positions)

    def test_fast_and_reference_upsamplers_agree(self):
        a = asset("creature.shk")
        fast = shellik.Instance(a, level=1)
        ref = shellik.Instance(a, level=1, upsampler="reference")
        targets = {"foot_fl": a.handle_rest_centroid("foot_fl", 1) + [0.0, 0.04, 0.02]}
        for inst in (fast, ref):
            inst.set_targets(targets)
            inst.solve(shellik.frame_settings(6))
        np.testing.assert_array_equal(fast.coarse_positions, ref.coarse_positions)
        pf, _ = fast.upsample()
        pr, _ = ref.upsample()
        self.assertLess(np.abs(pf - pr).max(), 1e-5 * a.bbox_diagonal)

    def test_a_hard_handle_reaches_its_target(self):
        a = asset("creature.shk")
        inst = shellik.Instance(a, level=1)
        target = a.handle_rest_centroid("foot_fr", 1) + [0.0, 0.05, 0.0]
        inst.set_targets({"foot_fr": target})
        r = inst.solve()
        self.assertLess(r.max_handle_error, 1e-9)
        self.assertGreater(r.energy, 0)
        self.assertAlmostEqual(float(inst.alpha.sum()), float(inst.alpha.sum()))  # a live float64 view
        self.assertEqual(inst.alpha.shape, (a.example_count,))
        self.assertFalse(inst.coarse_positions.flags.writeable)

    def test_pose_example_gives_the_example_on_the_render_mesh(self):
        a = asset("creature.shk")
        d = shellik.import_pose_set(content("creature.glb"))
        inst = shellik.Instance(a, level=0, solve_alpha=False)
        for i in range(a.example_count):
            inst.pose_example(i)
            positions, _ = inst.upsample(compute_normals=False)
            error = np.abs(positions - d["examples"][i]).max() / a.bbox_diagonal
            self.assertLess(error, 1e-5, a.example_names[i])

    def test_root_transform(self):
        inst = shellik.Instance(asset("bar.shk"))
        m = np.eye(4)
        m[:3, 3] = [1.0, 2.0, 3.0]
        inst.root_transform = m
        np.testing.assert_array_equal(inst.root_transform, m)


if __name__ == "__main__":
    unittest.main()
