"""The common-grid learning curve of a group of runs (no bags, no ROS)."""
import unittest

import numpy as np

import tools_testlib  # noqa: F401  (puts the package's src/ on sys.path)
from cemsac_analysis.curves import group_curve, run_on_grid


class Run(object):
    def __init__(self, steps, returns, finished):
        self.steps, self.returns, self.finished = np.array(steps), np.array(returns), finished


class CurvesTest(unittest.TestCase):
    # two seeds whose evaluation points fall at different steps
    A = ([100, 300, 600], [1.0, 3.0, 6.0])
    B = ([200, 400], [10.0, 20.0])

    def test_step_is_last_value_so_far(self):
        grid = [50, 100, 250, 300, 599, 600, 601]
        got = run_on_grid(self.A[0], self.A[1], grid, 'step')
        np.testing.assert_array_equal(got, [np.nan, 1.0, 1.0, 3.0, 3.0, 6.0, np.nan])

    def test_linear(self):
        got = run_on_grid(self.A[0], self.A[1], [100, 200, 450, 600], 'linear')
        np.testing.assert_allclose(got, [1.0, 2.0, 4.5, 6.0])

    def test_group_on_union_grid(self):
        c = group_curve([self.A, self.B])
        np.testing.assert_array_equal(c.steps, [100, 200, 300, 400, 600])
        np.testing.assert_array_equal(c.count, [1, 2, 2, 2, 1])
        self.assertEqual(c.n, 2)
        # at 300: A has 3 (its point at 300), B has 10 (its last value so far, from 200)
        self.assertAlmostEqual(c.mean[2], 6.5)
        self.assertAlmostEqual(c.std[2], np.std([3.0, 10.0], ddof=1))
        # at 100 and 600 only A has a value: its value, no SD
        self.assertEqual(c.mean[0], 1.0)
        self.assertTrue(np.isnan(c.std[0]))
        self.assertEqual(c.mean[4], 6.0)
        np.testing.assert_array_equal(c.full, [False, True, True, True, False])

    def test_common_only_and_x_max(self):
        c = group_curve([self.A, self.B], common_only=True)
        # from the largest first step (200) to the smallest last step (400)
        np.testing.assert_array_equal(c.steps, [200, 300, 400])
        self.assertTrue(np.all(c.full))
        c = group_curve([self.A, self.B], x_max=300)
        np.testing.assert_array_equal(c.steps, [100, 200, 300])

    def test_finished_runs_hold_their_final_value(self):
        # finished runs end a few steps apart past the budget: each keeps its final value up
        # to the last of them, so the curve ends at the mean of the final scores
        a = Run([100, 1003], [1.0, 10.0], True)
        b = Run([150, 1010], [2.0, 20.0], True)
        c = Run([120, 600], [3.0, 30.0], False)     # did not finish: ends at its last point
        curve = group_curve([a, b, c])
        np.testing.assert_array_equal(curve.steps, [100, 120, 150, 600, 1003, 1010])
        np.testing.assert_array_equal(curve.count, [1, 2, 3, 3, 2, 2])
        self.assertAlmostEqual(curve.mean[-1], 15.0)
        self.assertAlmostEqual(curve.mean[-2], 6.0)      # a's final 10, b still at 2
        self.assertEqual(list(group_curve([a, b]).full), [False, True, True, True])
        np.testing.assert_array_equal(group_curve([a, b], common_only=True).steps,
                                      [150, 1003, 1010])

    def test_single_run(self):
        c = group_curve([self.A])
        np.testing.assert_array_equal(c.mean, self.A[1])
        self.assertTrue(np.all(np.isnan(c.std)))


if __name__ == '__main__':
    unittest.main()
