"""Bad input: one clear `error: <file>: ...` line, exit code 2, no traceback.

Every case runs through both tools (summarize_runs and plot_runs).
"""
import os
import shutil
import tempfile
import unittest

import tools_testlib as lib

TOOLS = ('summarize_runs', 'plot_runs')


def testing_rewrite(test, path):
    from cemsac_analysis import testing
    return testing.rewrite_bag(path, os.path.join(test.dir, 'other_version.bag'),
                               testing.other_version_definitions())


class BadInputTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        if lib.MSGS_ERROR:
            return
        from cemsac_analysis import testing
        d = cls.dir = tempfile.mkdtemp(prefix='cemsac_bad_')
        cls.good = testing.write_run_bag(os.path.join(d, 'good.bag'), seed=1, budget=20000,
                                         returns=[10.0, 20.0, 30.0])['path']
        cls.good2 = testing.write_run_bag(os.path.join(d, 'good2.bag'), seed=2, budget=20000,
                                          returns=[10.0, 40.0])['path']
        cls.empty = testing.write_empty_bag(os.path.join(d, 'empty.bag'))
        cls.other = testing.write_other_bag(os.path.join(d, 'other_tool.bag'))
        cls.no_curve = testing.write_run_bag(os.path.join(d, 'no_curve.bag'), seed=3,
                                             with_learning_curve=False)['path']
        cls.truncated = testing.write_run_bag(os.path.join(d, 'truncated.bag'), seed=4,
                                              budget=20000, num_points=30,
                                              truncate=0.6)['path']
        # every chunk intact, the file cut inside the index records after them
        cls.cut_index = testing.write_run_bag(os.path.join(d, 'cut_index.bag'), seed=6,
                                              budget=20000, num_points=30,
                                              end='interrupted')
        cls.cut_index_offsets = {}
        for into in (0, 30, -1):
            p = os.path.join(d, 'cut_index_%d.bag' % into)
            shutil.copyfile(cls.cut_index['path'], p)
            testing.cut_in_index(p, into)
            cls.cut_index_offsets[into] = p
        cls.header_only = testing.write_run_bag(os.path.join(d, 'header_only.bag'), seed=5,
                                                truncate=0.01)['path']
        from cemsac_msgs.msg import LearningCurve
        cls.no_field = testing.rewrite_bag(cls.good, os.path.join(d, 'no_return_mean.bag'), {
            '/cemsac/learning_curve': ('cemsac_msgs/LearningCurve', testing.changed_definition(
                LearningCurve, drop=('return_mean',)))})
        cls.text = os.path.join(d, 'notes.bag')
        with open(cls.text, 'w') as f:
            f.write('this is not a bag\n' * 100)
        cls.zero = os.path.join(d, 'zero.bag')
        open(cls.zero, 'w').close()
        cls.missing = os.path.join(d, 'does_not_exist.bag')
        cls.folder = os.path.join(d, 'no_bags_here')
        os.mkdir(cls.folder)

    @classmethod
    def tearDownClass(cls):
        if getattr(cls, 'dir', None):
            shutil.rmtree(cls.dir, ignore_errors=True)

    def setUp(self):
        lib.require_msgs(self)

    def _run(self, tool, *args):
        extra = ('-o', os.path.join(self.dir, 'out.png')) if tool == 'plot_runs' else ()
        return lib.run_tool(tool, *(extra + args))

    def assertBad(self, path, *words, args=()):
        for tool in TOOLS:
            res = self._run(tool, path, *args)
            self.assertEqual(res.returncode, 2, '%s %s: %s' % (tool, path, res.stderr))
            self.assertNotIn('Traceback', res.stderr)
            lines = res.stderr.strip().splitlines()
            self.assertEqual(len(lines), 1, res.stderr)
            self.assertTrue(lines[0].startswith('error: %s: ' % path), lines[0])
            for w in words:
                self.assertIn(w, lines[0])
            self.assertEqual(res.stdout, '')

    def test_missing_file(self):
        self.assertBad(self.missing, 'no such file')

    def test_not_a_bag(self):
        self.assertBad(self.text, 'not a readable rosbag')

    def test_zero_bytes(self):
        self.assertBad(self.zero, '0 bytes')

    def test_folder_without_bags(self):
        self.assertBad(self.folder, 'directory')

    def test_empty_bag(self):
        self.assertBad(self.empty, 'empty bag', '0 messages')

    def test_other_tools_bag(self):
        self.assertBad(self.other, '/cemsac/config', 'not a cemsac run bag', '/chatter')

    def test_no_learning_curve(self):
        # the message says how the run ended (here: its run_end, as a crashed run's would)
        self.assertBad(self.no_curve, 'no /cemsac/learning_curve messages',
                       'before its first evaluation point (finished at', 'budget_reached')

    def test_missing_field(self):
        self.assertBad(self.no_field, 'no field `return_mean`', 'cemsac_msgs version')

    def test_other_msgs_version_reads(self):
        # fields the tools need are there, others dropped or added: the bag reads as usual
        other = testing_rewrite(self, self.good)
        res = lib.run_tool('summarize_runs', '--format', 'csv', other)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertEqual(res.stdout.splitlines()[1].split(',')[5], '30.0')   # the mean

    def test_truncated(self):
        self.assertBad(self.truncated, 'not indexed', 'run_outcome --repair', '--reindex')

    def test_truncated_beyond_repair(self):
        self.assertBad(self.header_only, 'reindex', args=('--reindex',))

    def test_truncated_with_reindex(self):
        # read through a reindexed copy: a killed run, listed apart; the file is untouched
        size = os.path.getsize(self.truncated)
        res = lib.run_tool('summarize_runs', '--reindex', '--format', 'markdown',
                           self.truncated, self.good)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertIn('warning: %s: the bag was not indexed' % self.truncated, res.stderr)
        section = res.stdout.split('### Runs that did not finish')[1]
        self.assertIn(self.truncated, section)
        self.assertIn('killed', section)
        self.assertEqual(os.path.getsize(self.truncated), size)
        self.assertFalse(os.path.exists(self.truncated.replace('.bag', '.orig.bag')))
        res = self._run('plot_runs', '--reindex', self.truncated, self.good)
        self.assertEqual(res.returncode, 0, res.stderr)

    def test_cut_inside_the_index_with_reindex(self):
        # the reindexed copy keeps every chunk: the whole curve, not "delete the file"
        for into, path in sorted(self.cut_index_offsets.items()):
            size = os.path.getsize(path)
            res = lib.run_tool('summarize_runs', '--reindex', '--format', 'markdown', path,
                               self.good)
            self.assertEqual(res.returncode, 0, '%d: %s' % (into, res.stderr))
            self.assertNotIn('delete', res.stderr)
            self.assertIn('warning: %s: the bag was not indexed' % path, res.stderr)
            section = res.stdout.split('### Runs that did not finish')[1]
            self.assertIn(path, section)
            self.assertIn('interrupted', section)
            from cemsac_analysis.runs import load_run
            run = load_run(path, reindex=True)
            self.assertEqual(list(run.steps), self.cut_index['steps'], into)
            self.assertEqual(os.path.getsize(path), size)   # the file is not modified

    def test_every_bad_file_is_named(self):
        bad = [self.missing, self.empty, self.other, self.no_curve]
        for tool in TOOLS:
            res = self._run(tool, self.good, *bad)
            self.assertEqual(res.returncode, 2, res.stderr)
            self.assertNotIn('Traceback', res.stderr)
            errors = [l for l in res.stderr.splitlines() if l.startswith('error: ')]
            for path in bad:
                self.assertEqual(len([l for l in errors if l.startswith('error: %s: ' % path)]),
                                 1, res.stderr)
            self.assertIn('--skip-bad', errors[-1])
            self.assertEqual(res.stdout, '')

    def test_skip_bad(self):
        res = lib.run_tool('summarize_runs', '--skip-bad', '--format', 'csv', self.good,
                           self.good2, self.empty, self.other, self.text)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertNotIn('Traceback', res.stderr)
        for path in (self.empty, self.other, self.text):
            self.assertIn('warning: skipping %s: ' % path, res.stderr)
        lines = res.stdout.strip().splitlines()
        self.assertEqual(len(lines), 2)          # header + the one group of good runs
        self.assertIn(',2,', lines[1])
        res = self._run('plot_runs', '--skip-bad', self.good, self.empty)
        self.assertEqual(res.returncode, 0, res.stderr)

    def test_skip_bad_with_nothing_left(self):
        for tool in TOOLS:
            res = self._run(tool, '--skip-bad', self.empty, self.other)
            self.assertEqual(res.returncode, 2, res.stderr)
            self.assertIn('error: no usable run bag', res.stderr)
            self.assertNotIn('Traceback', res.stderr)

    def test_bad_options(self):
        res = lib.run_tool('plot_runs', '--dpi', '-5', self.good)
        self.assertEqual(res.returncode, 2)
        self.assertIn('error: --dpi must be positive', res.stderr)
        res = lib.run_tool('summarize_runs', '--format', 'xml', self.good)
        self.assertEqual(res.returncode, 2)
        self.assertNotIn('Traceback', res.stderr)

    def test_unwritable_output(self):
        blocker = os.path.join(self.dir, 'a_file')
        open(blocker, 'w').close()
        res = lib.run_tool('plot_runs', '-o', os.path.join(blocker, 'x.png'), self.good)
        self.assertEqual(res.returncode, 1)
        self.assertNotIn('Traceback', res.stderr)
        self.assertTrue(res.stderr.startswith('error: '), res.stderr)


if __name__ == '__main__':
    unittest.main()
