"""The live plot's state and rendering, without ROS (fake messages)."""
import os
import shutil
import tempfile
import unittest
from types import SimpleNamespace as Msg

import tools_testlib as lib
from cemsac_analysis.live import LivePlot


def config(run_id='run-1', budget=10000):
    return Msg(run_id=run_id, env_id='Hopper-v3', algo='cem_sac', profile='paper', seed=3,
               budget=budget)


class LiveRenderTest(unittest.TestCase):

    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix='cemsac_live_')
        self.out = os.path.join(self.dir, 'sub', 'live.png')
        self.plot = LivePlot(self.out, dpi=60, figsize=(8.0, 5.0))

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def feed(self, n=10):
        self.plot.on_config(config())
        for g in range(n):
            for i in range(5):
                self.plot.on_fitness(Msg(total_steps=1000 * g + 200 * i, fitness=100.0 * g + i,
                                         origin='cem' if i < 3 else 'rl'))
            self.plot.on_curve(Msg(total_steps=1000 * (g + 1), return_mean=120.0 * g,
                                   return_std=10.0))

    def test_renders_a_non_blank_png(self):
        self.assertTrue(self.plot.render())              # the "waiting" plot
        self.feed()
        self.plot.on_end(Msg(finished=True, reason='budget_reached', total_steps=10000))
        self.assertTrue(self.plot.render())
        w, h, nonwhite, distinct = lib.png_stats(self.out)
        self.assertEqual((w, h), (480, 300))
        self.assertGreater(nonwhite, 0.02)
        self.assertGreater(distinct, 50)
        self.assertGreater(lib.colour_pixels(self.out, '#d62728'), 50)   # CEM-SAC's colour
        self.assertEqual(os.listdir(os.path.dirname(self.out)), ['live.png'])

    def test_renders_only_when_something_changed(self):
        self.feed(2)
        self.assertTrue(self.plot.render())
        self.assertFalse(self.plot.render())
        self.plot.on_curve(Msg(total_steps=5000, return_mean=1.0, return_std=0.0))
        self.assertTrue(self.plot.render())
        self.assertTrue(self.plot.render(force=True))
        self.assertEqual(self.plot.renders, 3)

    def test_a_new_run_clears_the_plot(self):
        self.feed(3)
        self.plot.on_config(config())                    # same run (resumed): kept
        self.assertEqual(len(self.plot.curve), 3)
        self.plot.on_config(config(run_id='run-2'))      # another run: cleared
        self.assertEqual(self.plot.curve, [])
        self.assertEqual(self.plot.fitness, [])

    def test_keeps_at_most_max_fitness(self):
        plot = LivePlot(self.out, max_fitness=7)
        for i in range(20):
            plot.on_fitness(Msg(total_steps=i, fitness=float(i), origin='cem'))
        self.assertEqual([f[0] for f in plot.fitness], list(range(13, 20)))


if __name__ == '__main__':
    unittest.main()
