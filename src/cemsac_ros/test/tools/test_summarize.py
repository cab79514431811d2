"""summarize_runs on generated bags: the table's numbers against the bags' messages.

The expected means, SDs and Welch p-values are computed here, independently, from the values
the test writes into the bags (numpy and scipy.stats.ttest_ind called directly).
"""
import csv
import io
import os
import shutil
import tempfile
import unittest

import numpy as np
from scipy import stats

import tools_testlib as lib

BUDGET = 20000

# (env, algo, profile) -> final scores of the finished runs, one run per value
FINISHED = {
    ('Hopper-v3', 'cem_sac', 'paper'): [3500.0, 3600.0, 3420.0, 3710.0, 3550.0],
    ('Hopper-v3', 'cem_td3', 'paper'): [3650.0, 3700.0, 3690.0],
    ('Hopper-v3', 'sac', 'paper'): [3300.0, 2900.0, 3550.0, 3100.0],
    ('Hopper-v3', 'sac', 'reference_code'): [3000.0, 3100.0],
    ('Hopper-v3', 'cem', 'paper'): [1000.0],
    ('Walker2d-v3', 'cem_sac', 'paper'): [4800.0, 4900.0, 5000.0],
    ('Walker2d-v3', 'sac', 'paper'): [4400.0, 4500.0, 4300.0],
}


def _misleading_name(env, algo, seed):
    """A file name that names another task and algorithm than the bag holds."""
    other_env = 'Walker2d-v3' if env == 'Hopper-v3' else 'Hopper-v3'
    other_algo = {'cem_sac': 'sac', 'sac': 'cem_sac', 'cem_td3': 'cem', 'cem': 'cem_td3'}[algo]
    return '%s_%s_seed%d.bag' % (other_env, other_algo, seed + 100)


def _curve(final, n, seed):
    rng = np.random.default_rng(seed)
    return list(np.linspace(0.1, 0.9, n - 1) * final * rng.uniform(0.9, 1.1, n - 1)) + [final]


class SummarizeTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        if lib.MSGS_ERROR:
            return
        from cemsac_analysis.testing import write_run_bag
        cls.dir = tempfile.mkdtemp(prefix='cemsac_summarize_')
        cls.infos = []
        seed_base = 0
        for (env, algo, profile), finals in sorted(FINISHED.items()):
            for i, final in enumerate(finals):
                seed = seed_base + i
                path = os.path.join(cls.dir, '%s_%s' % (profile, _misleading_name(env, algo,
                                                                                  seed)))
                cls.infos.append(write_run_bag(path, env_id=env, algo=algo, profile=profile,
                                               seed=seed, budget=BUDGET,
                                               returns=_curve(final, 4 + i % 3, seed)))
            seed_base += 10
        # runs that did not finish: their (high) scores must not enter the means
        cls.interrupted = write_run_bag(os.path.join(cls.dir, 'late_run_a.bag'),
                                        env_id='Hopper-v3', algo='cem_sac', seed=90,
                                        budget=BUDGET, returns=[500.0, 9000.0],
                                        end='interrupted', stop_fraction=0.4,
                                        reason='interrupted (SIGINT)')
        cls.killed = write_run_bag(os.path.join(cls.dir, 'late_run_b.bag'),
                                   env_id='Hopper-v3', algo='cem_sac', seed=91, budget=BUDGET,
                                   returns=[600.0, 800.0, 9500.0], end='killed',
                                   stop_fraction=0.6)
        cls.bags = [i['path'] for i in cls.infos] + [cls.interrupted['path'],
                                                     cls.killed['path']]

    @classmethod
    def tearDownClass(cls):
        if getattr(cls, 'dir', None):
            shutil.rmtree(cls.dir, ignore_errors=True)

    def setUp(self):
        lib.require_msgs(self)

    def _csv(self, *extra):
        res = lib.run_tool('summarize_runs', '--format', 'csv', *(self.bags + list(extra)))
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertNotIn('Traceback', res.stderr)
        rows = list(csv.DictReader(io.StringIO(res.stdout)))
        return {(r['env_id'], r['algo'], r['profile']): r for r in rows}, res

    def test_numbers_match_the_bags(self):
        rows, _ = self._csv()
        self.assertEqual(set(rows), set(FINISHED))
        for key, finals in FINISHED.items():
            row = rows[key]
            self.assertEqual(int(row['n']), len(finals), key)
            self.assertAlmostEqual(float(row['mean']), float(np.mean(finals)), places=6)
            if len(finals) >= 2:
                self.assertAlmostEqual(float(row['sd']), float(np.std(finals, ddof=1)),
                                       places=6)
            else:
                self.assertEqual(row['sd'], '')
            self.assertAlmostEqual(float(row['min']), min(finals))
            self.assertAlmostEqual(float(row['max']), max(finals))
            self.assertEqual(row['budget'], str(BUDGET))
            self.assertGreaterEqual(int(row['final_steps_min']), BUDGET)

    def test_welch_p_values_against_cem_sac(self):
        rows, _ = self._csv()
        for env in ('Hopper-v3', 'Walker2d-v3'):
            ref = FINISHED[(env, 'cem_sac', 'paper')]
            for key, finals in FINISHED.items():
                if key[0] != env or key[1] == 'cem_sac':
                    continue
                row = rows[key]
                if len(finals) < 2:
                    self.assertEqual(row['p_value'], '', key)
                    self.assertEqual(row['significant'], 'false')
                    continue
                p = stats.ttest_ind(finals, ref, equal_var=False).pvalue
                self.assertAlmostEqual(float(row['p_value']), p, places=10, msg=str(key))
                self.assertEqual(row['significant'], 'true' if p < 0.05 else 'false', key)
                self.assertEqual(row['reference'], 'CEM-SAC')
            self.assertEqual(rows[(env, 'cem_sac', 'paper')]['p_value'], '')
        # the data are built so that both outcomes occur
        self.assertEqual(rows[('Walker2d-v3', 'sac', 'paper')]['significant'], 'true')
        self.assertEqual(rows[('Hopper-v3', 'cem_td3', 'paper')]['significant'], 'false')

    def test_unfinished_runs_are_apart(self):
        rows, res = self._csv()
        self.assertEqual(rows[('Hopper-v3', 'cem_sac', 'paper')]['n_unfinished'], '2')
        self.assertIn('2 run(s) did not finish', res.stderr)
        md = lib.run_tool('summarize_runs', '--format', 'markdown', *self.bags)
        self.assertEqual(md.returncode, 0, md.stderr)
        section = md.stdout.split('### Runs that did not finish their budget')[1]
        for info, status in ((self.interrupted, 'interrupted'), (self.killed, 'killed')):
            line = [l for l in section.splitlines() if info['path'] in l]
            self.assertEqual(len(line), 1, section)
            self.assertIn(status, line[0])
            progress = '%d/%d (%.1f%%)' % (info['total_steps'], BUDGET,
                                           100.0 * info['total_steps'] / BUDGET)
            self.assertIn(progress, line[0])
            self.assertIn('%.3f' % info['final_score'], line[0])
        table = md.stdout.split('###')[0]
        self.assertNotIn('9000.000', table)
        self.assertNotIn('9500.000', table)

    def test_markdown_layout(self):
        res = lib.run_tool('summarize_runs', '--format', 'markdown', *self.bags)
        self.assertEqual(res.returncode, 0, res.stderr)
        lines = res.stdout.splitlines()
        header = [l for l in lines if l.startswith('| Environment')][0]
        cols = [c.strip() for c in header.strip('|').split('|')]
        # paper order; SAC has two profiles, so both are named
        self.assertEqual(cols, ['Environment', 'CEM-SAC', 'CEM-TD3', 'SAC (paper)',
                                'SAC (reference_code)', 'CEM', 'Budget'])
        rows = [l for l in lines if l.startswith('| Hopper-v3') or l.startswith('| Walker2d')]
        self.assertEqual([r.split('|')[1].strip() for r in rows], ['Hopper-v3', 'Walker2d-v3'])
        hopper = [c.strip() for c in rows[0].strip('|').split('|')]
        finals = FINISHED[('Hopper-v3', 'cem_sac', 'paper')]
        self.assertTrue(hopper[1].startswith('%.3f ± %.3f (n=%d)' % (
            np.mean(finals), np.std(finals, ddof=1), len(finals))), hopper[1])
        self.assertIn('+2 unfinished', hopper[1])
        self.assertEqual(hopper[5], '1000.000 ± n/a (n=1)')
        self.assertEqual(hopper[6], str(BUDGET))
        walker = [c.strip() for c in rows[1].strip('|').split('|')]
        self.assertEqual(walker[2], '–')                  # no CEM-TD3 runs on Walker2d
        p = stats.ttest_ind(FINISHED[('Walker2d-v3', 'sac', 'paper')],
                            FINISHED[('Walker2d-v3', 'cem_sac', 'paper')],
                            equal_var=False).pvalue
        self.assertIn('p=%.3g*' % p, walker[3])

    def test_grouped_by_config_not_file_name(self):
        # every file name names another task and algorithm than its bag holds
        rows, _ = self._csv()
        self.assertEqual(int(rows[('Walker2d-v3', 'cem_sac', 'paper')]['n']), 3)
        self.assertEqual(int(rows[('Hopper-v3', 'sac', 'paper')]['n']), 4)
        # a folder gives the same table as the files
        res = lib.run_tool('summarize_runs', '--format', 'csv', self.dir)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertEqual(sorted(csv.DictReader(io.StringIO(res.stdout)), key=str),
                         sorted(rows.values(), key=str))

    def test_fp32_backends_pool_and_bf16_stays_apart(self):
        # seeds of one configuration on OpenBLAS (a bag from before the backend keys existed),
        # on oneDNN fp32 by `auto` and by name: one cell of 3; bf16 runs: a cell of their own
        from cemsac_analysis.testing import write_run_bag
        d = tempfile.mkdtemp(prefix='cemsac_summarize_backends_')
        self.addCleanup(shutil.rmtree, d, True)
        onednn = {'gemm_backend_resolved': 'onednn', 'cpu_family': '26', 'onednn_isa': 'avx512_core_bf16'}
        kinds = [({}, 1000.0), (dict(onednn, gemm_backend='auto', precision='fp32'), 2000.0),
                 (dict(onednn, gemm_backend='onednn', precision='fp32'), 3000.0),
                 (dict(onednn, gemm_backend='onednn', precision='bf16'), 4000.0),
                 (dict(onednn, gemm_backend='onednn', precision='bf16'), 5000.0)]
        for i, (extra, final) in enumerate(kinds):
            write_run_bag(os.path.join(d, 'r%d.bag' % i), env_id='Hopper-v3', algo='sac',
                                  seed=i, budget=BUDGET, returns=[final / 2, final],
                                  extra_params=extra)
        res = lib.run_tool('summarize_runs', '--format', 'csv', d)
        self.assertEqual(res.returncode, 0, res.stderr)
        rows = list(csv.DictReader(io.StringIO(res.stdout)))
        by_n = sorted((int(r['n']), float(r['mean'])) for r in rows)
        self.assertEqual(by_n, [(2, 4500.0), (3, 2000.0)], res.stdout)
        labels = sorted(r['profile'] for r in rows)
        self.assertEqual(labels, ['paper [precision=bf16]', 'paper [precision=fp32]'], res.stdout)

    def test_published_figures_are_tested_with_welch(self):
        # five SAC seeds against a published mean +- SD (n): the t and p of
        # scipy.stats.ttest_ind_from_stats, one line per figure; a bad figure is a usage error
        from cemsac_analysis.testing import write_run_bag
        from scipy import stats
        d = tempfile.mkdtemp(prefix='cemsac_summarize_published_')
        self.addCleanup(shutil.rmtree, d, True)
        finals = [3000.0, 2500.0, 1000.0, 3300.0, 2900.0]
        for i, final in enumerate(finals):
            write_run_bag(os.path.join(d, 's%d.bag' % i), env_id='Hopper-v3', algo='sac', seed=i,
                          budget=BUDGET, returns=[final / 2, final])
        res = lib.run_tool('summarize_runs', '--format', 'markdown', d,
                           '--published', 'Hopper-v3:sac=2614,991,10,Tianshou',
                           '--published', 'Ant-v3:sac=1,1,10')
        self.assertEqual(res.returncode, 0, res.stderr)
        want = stats.ttest_ind_from_stats(np.mean(finals), np.std(finals, ddof=1), 5,
                                          2614, 991, 10, equal_var=False)
        line = next(l for l in res.stdout.splitlines() if l.startswith('Hopper-v3'))
        self.assertIn('(n=5) against Tianshou 2614.0 +- 991.0 (n=10)', line)
        self.assertIn('t=%.3f, p=%.3f' % (want.statistic, want.pvalue), line)
        self.assertIn('Ant-v3 sac: no runs to compare with published', res.stdout)
        self.assertNotIn('one run:', line)
        bad = lib.run_tool('summarize_runs', d, '--published', 'Hopper-v3=2614')
        self.assertEqual(bad.returncode, 2, bad.stdout + bad.stderr)
        self.assertIn('ENV:ALGO=MEAN,SD,N', bad.stderr)

    def test_one_run_is_placed_in_the_published_spread(self):
        # n=1 has no SD, so no Welch test: the line says where the run falls instead, in the
        # published figure's SDs, signed; a zero published SD gives no such figure
        from cemsac_analysis.testing import write_run_bag
        d = tempfile.mkdtemp(prefix='cemsac_summarize_one_run_')
        self.addCleanup(shutil.rmtree, d, True)
        write_run_bag(os.path.join(d, 's0.bag'), env_id='Humanoid-v3', algo='cem_sac', seed=0,
                      budget=BUDGET, returns=[300.0, 5369.6])
        res = lib.run_tool('summarize_runs', '--format', 'markdown', d,
                           '--published', 'Humanoid-v3:cem_sac=5779.8,163.1,30,TableIII',
                           '--published', 'Humanoid-v3:cem_sac=5000,0,30,flat')
        self.assertEqual(res.returncode, 0, res.stderr)
        lines = [l for l in res.stdout.splitlines() if l.startswith('Humanoid-v3')]
        self.assertEqual(len(lines), 2, res.stdout)
        self.assertIn('5369.6 (n=1) against TableIII 5779.8 +- 163.1 (n=30): Welch t=n/a, p=n/a',
                      lines[0])
        self.assertIn('one run: %+.2f published SDs from its mean' % ((5369.6 - 5779.8) / 163.1),
                      lines[0])
        self.assertNotIn('one run:', lines[1])

    def test_default_prints_markdown_then_csv(self):
        both = lib.run_tool('summarize_runs', *self.bags)
        self.assertEqual(both.returncode, 0, both.stderr)
        md = lib.run_tool('summarize_runs', '--format', 'markdown', *self.bags).stdout
        _, csv_res = self._csv()
        self.assertTrue(both.stdout.startswith(md))
        self.assertIn('```csv\n' + csv_res.stdout + '```\n', both.stdout)

    def test_csv_files(self):
        out = os.path.join(self.dir, 'out')
        table, runs = os.path.join(out, 'table.csv'), os.path.join(out, 'runs.csv')
        res = lib.run_tool('summarize_runs', '--format', 'markdown', '--csv', table,
                           '--runs-csv', runs, *self.bags)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertEqual(open(table).read(), self._csv()[1].stdout)
        by_file = {r['file']: r for r in csv.DictReader(open(runs))}
        self.assertEqual(len(by_file), len(self.bags))
        for info in self.infos + [self.interrupted, self.killed]:
            r = by_file[info['path']]
            self.assertAlmostEqual(float(r['final_score']), info['final_score'])
            self.assertEqual(int(r['total_steps']), info['total_steps'])
            self.assertEqual(r['status'], {'finished': 'finished',
                                           'interrupted': 'interrupted',
                                           'killed': 'killed'}[info['end']])
            self.assertEqual(r['in_table'], 'true' if info['end'] == 'finished' else 'false')
            self.assertEqual(int(r['seed']), info['seed'])

    def test_same_file_twice_counts_once(self):
        rows, res = self._csv(self.bags[0])
        self.assertIn('named more than once', res.stderr)
        self.assertEqual(int(rows[('Hopper-v3', 'cem', 'paper')]['n']) +
                         int(rows[('Hopper-v3', 'cem_sac', 'paper')]['n']) +
                         int(rows[('Hopper-v3', 'cem_td3', 'paper')]['n']) +
                         int(rows[('Hopper-v3', 'sac', 'paper')]['n']) +
                         int(rows[('Hopper-v3', 'sac', 'reference_code')]['n']), 15)


class ResumedRunTest(unittest.TestCase):
    """Bags with one run_id are copies of one run (cemsac_trainer resumes a run by rebuilding
    its bag and keeps the old one as <bag>.before-resume): one run, the furthest copy."""

    def setUp(self):
        lib.require_msgs(self)
        from cemsac_analysis.testing import write_run_bag
        self.dir = tempfile.mkdtemp(prefix='cemsac_resumed_')
        # the backup: killed at 30% (with points after the checkpoint that the resumed run
        # dropped); the rebuilt bag: the same run, resumed and finished
        self.backup = write_run_bag(os.path.join(self.dir, 'run.bag.before-resume'),
                                    run_id='run-42', seed=4, budget=BUDGET,
                                    returns=[100.0, 200.0, 9999.0], end='killed',
                                    stop_fraction=0.3)
        self.bag = write_run_bag(os.path.join(self.dir, 'run.bag'), run_id='run-42', seed=4,
                                 budget=BUDGET, returns=[100.0, 200.0, 300.0, 4321.0])

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def test_one_run_the_furthest_copy(self):
        for order in ((self.backup, self.bag), (self.bag, self.backup)):
            res = lib.run_tool('summarize_runs', '--format', 'csv', *[i['path'] for i in order])
            self.assertEqual(res.returncode, 0, res.stderr)
            self.assertIn('2 bags hold run run-42', res.stderr)
            self.assertIn('ignoring %s' % self.backup['path'], res.stderr)
            rows = list(csv.DictReader(io.StringIO(res.stdout)))
            self.assertEqual(len(rows), 1)
            self.assertEqual(rows[0]['n'], '1')
            self.assertEqual(rows[0]['n_unfinished'], '0')
            self.assertAlmostEqual(float(rows[0]['mean']), 4321.0)

    def test_folder_skips_the_backup(self):
        # a folder is searched for *.bag only: run.bag.before-resume is not read
        res = lib.run_tool('summarize_runs', '--format', 'csv', self.dir)
        self.assertEqual(res.returncode, 0, res.stderr)
        self.assertNotIn('before-resume', res.stderr)
        self.assertEqual(list(csv.DictReader(io.StringIO(res.stdout)))[0]['n'], '1')


class ReachTest(unittest.TestCase):
    """summarize_runs --reach: how early each column gets near the task's best."""

    def setUp(self):
        lib.require_msgs(self)

    def test_reach_steps(self):
        # --reach: the first step of each column's curve at or above a fraction of the task's
        # best final score, read here from the points written into the bags; a task whose best
        # final score is negative has no target and is left out
        from cemsac_analysis.testing import write_run_bag
        d = tempfile.mkdtemp(prefix='cemsac_summarize_reach_')
        self.addCleanup(shutil.rmtree, d, True)
        curves = {('Hopper-v3', 'cem_sac'): [100.0, 1000.0, 2500.0, 3000.0],
                  ('Hopper-v3', 'sac'): [500.0, 1600.0, 1400.0, 2000.0],
                  ('HalfCheetah-v3', 'cem'): [-300.0, -200.0]}
        info = {key: write_run_bag(os.path.join(d, '%s_%s.bag' % key), env_id=key[0],
                                   algo=key[1], profile='reference_code', seed=0,
                                   budget=BUDGET, returns=returns)
                for key, returns in curves.items()}
        best = 3000.0

        def first(key, f):
            hits = [s for s, r in zip(info[key]['steps'], info[key]['returns']) if r >= f * best]
            return '{:,}'.format(int(hits[0])) if hits else 'not reached'

        res = lib.run_tool('summarize_runs', '--format', 'markdown', '--reach', '0.5,0.8', d)
        self.assertEqual(res.returncode, 0, res.stderr)
        table = res.stdout[res.stdout.index('| task | best final score'):]
        # task, best, column (the algorithm's name, then its profile) -> the line
        rows = {tuple(c.strip().split(' ')[0] for c in l.strip('|').split('|'))[:3]: l
                for l in table.splitlines()[2:]}
        self.assertEqual(len(rows), 2, table)
        for algo, label in (('cem_sac', 'CEM-SAC'), ('sac', 'SAC')):
            line = rows[('Hopper-v3', '3000.0', label)]
            cells = [c.strip() for c in line.strip('|').split('|')][3:]
            self.assertEqual(cells, [first(('Hopper-v3', algo), 0.5),
                                     first(('Hopper-v3', algo), 0.8)], line)
        self.assertIn('not reached', rows[('Hopper-v3', '3000.0', 'SAC')])
        self.assertNotIn('HalfCheetah-v3', table)
        bad = lib.run_tool('summarize_runs', d, '--reach', '1.5')
        self.assertEqual(bad.returncode, 2, bad.stdout + bad.stderr)
        self.assertIn('fractions in (0, 1]', bad.stderr)


class LibraryTest(unittest.TestCase):
    """The library behind the tool: load_runs + summarize."""

    def test_summarize_api(self):
        lib.require_msgs(self)
        from cemsac_analysis.runs import load_runs
        from cemsac_analysis.stats import summarize
        from cemsac_analysis.testing import write_run_bag
        d = tempfile.mkdtemp(prefix='cemsac_api_')
        try:
            paths = [write_run_bag(os.path.join(d, '%d.bag' % s), algo='sac', seed=s,
                                   budget=5000, returns=[1.0, 10.0 + s])['path']
                     for s in range(3)]
            runs, errors, _ = load_runs(paths)
            self.assertEqual(errors, [])
            s = summarize(runs)
            cell = s.cells[('Hopper-v3', 'sac', 'paper')]
            self.assertEqual(cell.n, 3)
            self.assertAlmostEqual(cell.mean, 11.0)
            self.assertAlmostEqual(cell.sd, 1.0)
            self.assertIsNone(cell.p_value)        # no CEM-SAC runs to test against
        finally:
            shutil.rmtree(d, ignore_errors=True)


if __name__ == '__main__':
    unittest.main()
