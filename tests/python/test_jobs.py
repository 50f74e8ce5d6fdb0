# FrameJob, CrowdJob and the upsampler's ranges: the bits of the runtime's
# own one-call paths, with Targets views written in place each frame.
import threading
import unittest

import numpy as np

import shellik
from support import asset

FEET = ["foot_fl", "foot_fr", "foot_bl", "foot_br"]


def feet_path(a, level, frame):
    """The feet circle around their rest positions (bench_frame's motion)."""
    r = 0.02 * a.bbox_diagonal
    out = []
    for f, name in enumerate(FEET):
        phase = 2 * np.pi * frame / 120.0 + f * np.pi / 2
        out.append(a.handle_rest_centroid(name, level) + [0.0, r * (1 + np.sin(phase)), r * np.cos(phase)])
    return np.array(out)


class FrameJobTest(unittest.TestCase):
    def test_frame_job_is_set_targets_solve_upsample(self):
        a = asset("creature.shk")
        n = a.render_vertex_count
        job_instance, plain = shellik.Instance(a, level=1), shellik.Instance(a, level=1)
        targets = shellik.Targets(a, FEET)
        positions = np.zeros((n, 3), dtype=np.float32)
        normals = np.zeros((n, 3), dtype=np.float32)
        job = shellik.FrameJob(job_instance, targets=targets, positions=positions, normals=normals)
        self.assertIs(job.positions, positions)
        for frame in range(12):
            points = feet_path(a, 1, frame)
            targets.points[:] = points  # a view into the targets: no copy, no call
            r = job.run()
            plain.set_targets(dict(zip(FEET, points)))
            expected = plain.solve(shellik.frame_settings())
            p, q = plain.upsample()
            self.assertEqual(r.energy, expected.energy)
            self.assertEqual(positions.tobytes(), p.tobytes())
            self.assertEqual(normals.tobytes(), q.tobytes())
        np.testing.assert_array_equal(job_instance.alpha, plain.alpha)
        self.assertEqual(job.result.iterations, r.iterations)

    def test_targets_views_are_the_targets(self):
        a = asset("creature.shk")
        t = shellik.Targets(a, ["foot_fl", 1])
        self.assertEqual(t.handles, [0, 1])
        np.testing.assert_array_equal(t.points[0], a.handle_rest_centroid("foot_fl", 0))
        self.assertTrue(np.isinf(t.weights).all())
        t.points[1] = [1.0, 2.0, 3.0]
        np.testing.assert_array_equal(t.points[1], [1.0, 2.0, 3.0])  # a fresh view sees the write
        np.testing.assert_array_equal(t.transforms[0], np.eye(3, 4))
        t.kinds = ["transform", "point"]
        self.assertEqual(t.kinds, ["transform", "point"])

    def test_the_job_keeps_its_buffers_and_instance_alive(self):
        a = asset("bar.shk")
        job = shellik.FrameJob(shellik.Instance(a), targets=shellik.Targets(a, ["top"]),
                               positions=np.zeros((a.render_vertex_count, 3), dtype=np.float32))
        job.targets.points[0] += [0.0, 0.0, 0.01]
        job.run()
        self.assertGreater(np.abs(job.positions).sum(), 0)
        self.assertEqual(job.instance.asset.size, a.size)


class CrowdTest(unittest.TestCase):
    def test_ranges_on_threads_are_frame_jobs(self):
        a = asset("creature.shk")
        n = a.render_vertex_count
        members, twins = [], []
        for k in range(4):
            t = shellik.Targets(a, FEET)
            members.append(shellik.CrowdMember(shellik.Instance(a, level=1), targets=t,
                                               positions=np.zeros((n, 3), np.float32),
                                               normals=np.zeros((n, 3), np.float32)))
            twin_t = shellik.Targets(a, FEET)
            twins.append(shellik.FrameJob(shellik.Instance(a, level=1), targets=twin_t,
                                          positions=np.zeros((n, 3), np.float32),
                                          normals=np.zeros((n, 3), np.float32)))
        crowd = shellik.CrowdJob(members, members_per_range=1)
        for frame in range(6):
            for k, (m, twin) in enumerate(zip(members, twins)):
                m.targets.points[:] = feet_path(a, 1, frame + 10 * k)
                twin.targets.points[:] = feet_path(a, 1, frame + 10 * k)
                twin.run()
            crowd.frame = frame
            crowd.validate()
            threads = [threading.Thread(target=crowd.run_range, args=(r,)) for r in range(crowd.range_count)]
            for th in threads:
                th.start()
            for th in threads:
                th.join()
            for m, twin in zip(members, twins):
                self.assertTrue(m.solved)
                self.assertEqual(m.positions.tobytes(), twin.positions.tobytes())
                self.assertEqual(m.normals.tobytes(), twin.normals.tobytes())

    def test_upsample_ranges_are_upsample(self):
        a = asset("creature.shk")
        inst = shellik.Instance(a, level=1)
        inst.set_targets(dict(zip(FEET, feet_path(a, 1, 3))))
        inst.solve(shellik.frame_settings(3))
        whole_p, whole_n = inst.upsample()
        n = a.render_vertex_count
        p = np.zeros((n, 3), np.float32)
        q = np.zeros((n, 3), np.float32)
        shellik.prepare_upsample(inst)
        cuts = [0, n // 3, n // 2, n]
        for b, e in zip(cuts, cuts[1:]):
            shellik.upsample_positions_range(inst, b, e, p)
        for b, e in zip(cuts, cuts[1:]):
            shellik.upsample_normals_range(inst, b, e, q)
        self.assertEqual(p.tobytes(), whole_p.tobytes())
        self.assertEqual(q.tobytes(), whole_n.tobytes())


if __name__ == "__main__":
    unittest.main()
