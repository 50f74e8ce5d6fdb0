# The module itself: version, the error type, the documented constants.
import unittest

import shellik


class ModuleTest(unittest.TestCase):
    def test_version_and_format(self):
        self.assertRegex(shellik.__version__, r"^\d+\.\d+\.\d+$")
        self.assertGreaterEqual(shellik.ASSET_FORMAT_VERSION, 1)

    def test_error_is_a_value_error_with_code_and_message(self):
        self.assertTrue(issubclass(shellik.Error, ValueError))
        with self.assertRaises(shellik.Error) as caught:
            shellik.Asset(b"not an asset")
        e = caught.exception
        self.assertEqual(e.code, shellik.ErrorCode.CORRUPT_ASSET)
        self.assertTrue(e.message)
        self.assertIn(e.message, str(e))
        self.assertIn("corrupt asset", str(e))

    def test_error_codes_keep_their_numbers(self):
        # shellik/status.h: values are part of the API, never renumbered.
        self.assertEqual(int(shellik.ErrorCode.OK), 0)
        self.assertEqual(int(shellik.ErrorCode.INVALID_ARGUMENT), 1)
        self.assertEqual(int(shellik.ErrorCode.NON_FINITE_INPUT), 8)
        self.assertEqual(int(shellik.ErrorCode.CORRUPT_ASSET), 12)
        self.assertEqual(int(shellik.ErrorCode.OUT_OF_REACH), 16)

    def test_settings(self):
        s = shellik.frame_settings(3)
        self.assertEqual(s.max_iterations, 3)
        s.dynamics.mass = 2.0
        self.assertEqual(s.dynamics.mass, 2.0)
        copy = shellik.SolveSettings(s)
        copy.max_iterations = 7
        self.assertEqual(s.max_iterations, 3)
        s.validate()
        s.max_iterations = -1
        with self.assertRaises(shellik.Error) as caught:
            s.validate()
        self.assertEqual(caught.exception.code, shellik.ErrorCode.INVALID_ARGUMENT)
        self.assertEqual(shellik.HARD, float("inf"))


if __name__ == "__main__":
    unittest.main()
