"""plot_runs on generated bags: the PNG exists, has the expected size and is not blank."""
import os
import shutil
import tempfile
import unittest

import tools_testlib as lib

ALGOS = ('cem_sac', 'sac', 'cem')
COLOURS = {'cem_sac': '#d62728', 'cem_td3': '#1f77b4', 'sac': '#2ca02c', 'cem': '#ff7f0e'}


class PlotTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        if lib.MSGS_ERROR:
            return
        from cemsac_analysis.testing import write_run_bag
        cls.dir = tempfile.mkdtemp(prefix='cemsac_plot_')
        cls.bags = []
        finals = {'cem_sac': 3500.0, 'sac': 3000.0, 'cem': 1000.0}
        for env, scale in (('Hopper-v3', 1.0), ('Walker2d-v3', 1.4)):
            for algo in ALGOS:
                for seed in range(3):
                    path = os.path.join(cls.dir, 'run_%s_%s_%d.bag' % (env, algo, seed))
                    write_run_bag(path, env_id=env, algo=algo, seed=seed, budget=30000,
                                  num_points=12 + 3 * seed, final_return=finals[algo] * scale,
                                  noise=0.08)
                    cls.bags.append(path)

    @classmethod
    def tearDownClass(cls):
        if getattr(cls, 'dir', None):
            shutil.rmtree(cls.dir, ignore_errors=True)

    def setUp(self):
        lib.require_msgs(self)

    def _plot(self, name, *args):
        out = os.path.join(self.dir, name)
        res = lib.run_tool('plot_runs', '-o', out, *args)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertNotIn('Traceback', res.stderr)
        self.assertTrue(os.path.isfile(out), out)
        return out, res

    def assertNotBlank(self, path):
        w, h, nonwhite, distinct = lib.png_stats(path)
        self.assertGreater(nonwhite, 0.02, 'almost all white: %s' % path)
        self.assertLess(nonwhite, 0.9, 'almost no background: %s' % path)
        self.assertGreater(distinct, 100, 'too few colours for curves with bands: %s' % path)

    def test_size_and_content(self):
        out, res = self._plot('curves.png', '--dpi', '80', '--figsize', '9', '3.5',
                              *self.bags)
        self.assertIn('2 panel(s), 6 line(s), 18 run(s)', res.stdout)
        w, h, _, _ = lib.png_stats(out)
        self.assertEqual((w, h), (9 * 80, int(3.5 * 80)))
        self.assertNotBlank(out)
        # every algorithm's fixed colour is drawn
        for algo in ALGOS:
            self.assertGreater(lib.colour_pixels(out, COLOURS[algo]), 50, algo)
        self.assertLess(lib.colour_pixels(out, COLOURS['cem_td3']), 5)   # no CEM-TD3 runs

    def test_default_size(self):
        # two tasks: two panels of 5 x 3.75 inches at 100 dpi
        out, _ = self._plot('default.png', *self.bags)
        w, h, _, _ = lib.png_stats(out)
        self.assertEqual((w, h), (1000, 375))
        self.assertNotBlank(out)

    def test_options(self):
        out, _ = self._plot(os.path.join('nested', 'folder', 'opts.png'), '--title', 'Test runs',
                            '--x-max', '20000', '--interp', 'linear', '--common-only',
                            '--ncols', '1', '--dpi', '50', *self.bags)
        w, h, _, _ = lib.png_stats(out)
        self.assertEqual((w, h), (250, 375))    # one column: 5 x (2 * 3.75) inches
        self.assertNotBlank(out)

    def test_one_task_and_pdf(self):
        out, res = self._plot('hopper.pdf', '--env', 'Hopper-v3', *self.bags)
        self.assertIn('1 panel(s), 3 line(s), 9 run(s)', res.stdout)
        with open(out, 'rb') as f:
            self.assertEqual(f.read(5), b'%PDF-')

    def test_no_temporary_files_left(self):
        sub = tempfile.mkdtemp(dir=self.dir)
        self._plot(os.path.join(sub, 'a.png'), *self.bags[:3])
        self.assertEqual(os.listdir(sub), ['a.png'])

    def test_unfinished_runs(self):
        from cemsac_analysis.testing import write_run_bag
        bag = write_run_bag(os.path.join(self.dir, 'unfinished.bag'), algo='cem_sac', seed=9,
                            budget=30000, end='killed', stop_fraction=0.5)['path']
        _, res = self._plot('with_unfinished.png', bag, *self.bags)
        self.assertIn('did not finish their budget', res.stderr)
        self.assertIn('unfinished.bag', res.stderr)
        _, res = self._plot('finished_only.png', '--finished-only', bag, *self.bags)
        self.assertIn('18 run(s)', res.stdout)

    def test_curve_ends_at_the_table_mean(self):
        from cemsac_analysis.curves import group_curve
        from cemsac_analysis.runs import group_runs, load_runs
        from cemsac_analysis.stats import summarize
        runs, errors, _ = load_runs(self.bags)
        self.assertEqual(errors, [])
        cells = summarize(runs).cells
        for key, members in group_runs(runs).items():
            curve = group_curve(members)
            self.assertTrue(curve.full[-1], key)
            self.assertAlmostEqual(curve.mean[-1], cells[key].mean, places=9, msg=str(key))
            self.assertAlmostEqual(curve.std[-1], cells[key].sd, places=9, msg=str(key))

    def test_six_tasks_paper_layout(self):
        from cemsac_analysis.testing import write_run_bag
        d = tempfile.mkdtemp(dir=self.dir)
        envs = ('Hopper-v3', 'Walker2d-v3', 'HalfCheetah-v3', 'Ant-v3', 'Humanoid-v3',
                'HumanoidStandup-v2')
        bags = [write_run_bag(os.path.join(d, '%s_%s.bag' % (e, a)), env_id=e, algo=a,
                              seed=1, budget=10000, num_points=5)['path']
                for e in envs for a in ('cem_sac', 'cem_td3', 'sac', 'cem')]
        out, res = self._plot('six.png', '--dpi', '40', *bags)
        self.assertIn('6 panel(s), 24 line(s)', res.stdout)
        w, h, _, _ = lib.png_stats(out)
        self.assertEqual((w, h), (3 * 5 * 40, 2 * 150))    # 2 x 3 panels of 5 x 3.75 in
        for algo in COLOURS:
            self.assertGreater(lib.colour_pixels(out, COLOURS[algo]), 20, algo)


if __name__ == '__main__':
    unittest.main()
