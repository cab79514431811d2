"""Sweep specs: validation before anything starts (errors name the key), the cross product,
arms, the shipped specs, and the analysis tools telling arms apart."""
import os
import shutil
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import yaml

import sweep_testlib as lib
from cemsac_sweep import spec as specmod
from cemsac_sweep.spec import Spec, SpecError

SWEEPS_DIR = os.path.join(lib.PKG_DIR, 'config', 'sweeps')


class SpecTest(unittest.TestCase):

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='cemsac_spec_')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _spec(self, data, name='s.yaml'):
        path = os.path.join(self.tmp, name)
        with open(path, 'w') as f:
            yaml.safe_dump(data, f)
        return Spec.load(path)

    def _refused(self, data, *texts):
        with self.assertRaises(SpecError) as ctx:
            self._spec(data)
        for t in texts:
            self.assertIn(t, str(ctx.exception))
        return str(ctx.exception)

    def base(self, **kw):
        d = {'tasks': ['Hopper-v3'], 'algorithms': ['sac'], 'seeds': 2, 'budget': 1000}
        d.update(kw)
        return d

    def test_cross_product_and_paths(self):
        s = self._spec(self.base(tasks=['Hopper-v3', 'HalfCheetah-v3'],
                                 algorithms=['cem_sac', 'sac'],
                                 profiles=['paper', 'reference_code'], seeds=[3, 7]))
        runs = s.runs(os.path.join(self.tmp, 'out'))
        self.assertEqual(len(runs), 2 * 4 * 2)
        ids = [r['id'] for r in runs]
        self.assertEqual(len(set(ids)), len(ids))
        self.assertIn('HalfCheetah-v3/cem_sac_reference_code/s7', ids)
        self.assertEqual(runs[0]['bag'], os.path.join(self.tmp, 'out', 'Hopper-v3',
                                                      'cem_sac_paper', 's3.bag'))
        # the resolved configuration: profile defaults, the spec's budget and seed
        r = next(r for r in runs if r['id'] == 'Hopper-v3/cem_sac_reference_code/s7')
        self.assertEqual(r['expected']['alpha'], 0.2)
        self.assertEqual(r['expected']['budget'], 1000)
        self.assertEqual(r['expected']['seed'], 7)

    def test_task_file_applies_without_a_budget(self):
        s = self._spec({'tasks': ['InvertedPendulum-v2'], 'algorithms': ['cem'], 'seeds': 1})
        self.assertEqual(s.runs(self.tmp)[0]['budget'], 25000)  # config/tasks/...yaml

    def test_task_files_are_tasks(self):
        # a task file relative to the spec, beside a built-in task: runs under the file's id,
        # launched with the file's absolute path, and without per-task trainer overrides
        robot = os.path.join(self.tmp, 'robots', 'cart.yaml')
        os.makedirs(os.path.dirname(robot))
        with open(robot, 'w') as f:
            f.write('id: MyCart-v1\nmodel: cart.xml\nreward: {ctrl_cost: {weight: 1}}\n')
        s = self._spec(self.base(tasks=['InvertedPendulum-v2', 'robots/cart.yaml'], budget=None))
        runs = s.runs(os.path.join(self.tmp, 'out'))
        cart = [r for r in runs if r['env'] == 'MyCart-v1']
        self.assertEqual(len(cart), 2)
        self.assertEqual(cart[0]['env_arg'], robot)
        self.assertEqual(cart[0]['expected']['budget'], 1000000)
        self.assertTrue(cart[0]['bag'].endswith('/out/MyCart-v1/sac_reference_code/s0.bag'))
        pendulum = next(r for r in runs if r['env'] == 'InvertedPendulum-v2')
        self.assertEqual((pendulum['env_arg'], pendulum['expected']['budget']), ('InvertedPendulum-v2', 25000))
        # an arm may name it too, as written or by id
        s = self._spec({'tasks': ['Hopper-v3', 'robots/cart.yaml'], 'seeds': 1,
                        'arms': [{'name': 'a', 'algo': 'sac', 'tasks': ['robots/cart.yaml']}]})
        self.assertEqual([r['env'] for r in s.runs(self.tmp)], ['MyCart-v1'])
        # a file without an id runs under its file name; a missing one is named
        with open(os.path.join(self.tmp, 'walker.yml'), 'w') as f:
            f.write('model: w.xml\nreward: {ctrl_cost: {weight: 1}}\n')
        self.assertEqual(self._spec(self.base(tasks=['walker.yml'])).runs(self.tmp)[0]['env'], 'walker')
        self._refused(self.base(tasks=['Hopper-v3', 'gone.yaml']), 'tasks[1]: task file', 'gone.yaml')
        self._refused(self.base(tasks=['robots/cart.yaml', robot]), 'two entries name the same task id')

    def test_arms_and_overrides(self):
        override = os.path.join(self.tmp, 'warm.yaml')
        with open(override, 'w') as f:
            f.write('warmup_steps: 10000\nwarmup_counted: false\n')
        s = self._spec({'tasks': ['Hopper-v3'], 'seeds': 1, 'overrides': {'cem_sac': {
            'eval_episodes': 3}}, 'arms': [
                {'name': 'base', 'algo': 'cem_sac'},
                {'name': 'alpha02', 'algo': 'cem_sac', 'profile': 'paper', 'overrides': {'alpha': 0.2}},
                {'name': 'paper', 'algo': 'cem_sac', 'profile': 'paper'},
                {'name': 'warm', 'algo': 'cem_sac', 'config': 'warm.yaml'}]})
        runs = {r['arm']: r for r in s.runs(self.tmp)}
        self.assertEqual(runs['alpha02']['expected']['alpha'], 0.2)
        self.assertEqual(runs['paper']['expected']['alpha'], 0.05)
        # an arm without a profile gets the default one, reference_code
        self.assertEqual(runs['base']['profile'], 'reference_code')
        self.assertEqual(runs['base']['expected']['alpha'], 0.2)
        self.assertEqual(runs['base']['expected']['stop_rule'], 'blocks')
        self.assertEqual(runs['warm']['overrides'], {'eval_episodes': 3, 'warmup_steps': 10000,
                                                     'warmup_counted': False})
        self.assertTrue(runs['alpha02']['bag'].endswith('/Hopper-v3/alpha02/s0.bag'))

    def test_errors_name_the_key(self):
        self._refused(self.base(seed=3), 'seed: unknown key', "did you mean 'seeds'")
        self._refused(self.base(tasks=['Hoper-v3']), 'tasks[0]', "did you mean 'Hopper-v3'")
        self._refused(self.base(algorithms=['cem_sac', 'sacc']), 'algorithms[1]')
        self._refused(self.base(seeds=0), 'seeds')
        self._refused(self.base(seeds=[1, 1]), 'seeds: lists a seed twice')
        self._refused(self.base(budget=-5), 'budget: must be an integer >= 1')
        self._refused(self.base(overrides={'sac': {'alpha': -1}}),
                      "overrides.sac.alpha: parameter 'alpha' = -1 is not allowed: it must be "
                      "[1e-09, 1e+06]")
        self._refused(self.base(overrides={'sac': {'alpah': 0.1}}),
                      'overrides.sac.alpah: unknown trainer parameter', "'alpha'")
        self._refused(self.base(overrides={'sac': {'budget': 5}}),
                      "overrides.sac.budget: `budget` is set by the spec's `budget`")
        self._refused(self.base(overrides={'sac': {'hidden': [0, 3]}}), 'hidden')
        self._refused(self.base(overrides={'sac': {'checkpoint_replay': 'yes'}}),
                      'true or false')
        self._refused(self.base(overrides={'sac': {'late_trigger': 'sometimes'}}),
                      'one of buffer_fraction, counted_steps, never')
        self._refused({'tasks': ['Hopper-v3'], 'seeds': 1, 'arms': [
            {'algo': 'sac'}, {'algo': 'sac'}]}, "the arm name 'sac_reference_code' is used twice")
        self._refused({'tasks': ['Hopper-v3'], 'seeds': 1, 'arms': [
            {'algo': 'sac', 'overrides': {'alpha': 0}}]}, 'arms[0].overrides.alpha')
        self._refused({'tasks': ['Hopper-v3'], 'seeds': 1, 'arms': [
            {'algo': 'cem_sac', 'config': 'missing.yaml'}]}, 'arms[0].config', 'missing.yaml')
        self._refused({'tasks': ['Hopper-v3'], 'seeds': 1, 'arms': [
            {'name': 'a/b', 'algo': 'sac'}]}, 'arms[0].name')
        self._refused(self.base(slurm={'partiton': 'x'}), 'slurm.partiton', "'partition'")
        self._refused(self.base(slurm={'time': 'soon'}), 'slurm.time')
        self._refused(self.base(slurm={'extra_args': ['--array=1-3']}), 'set by the sweep tool')
        # an override of an algorithm no arm uses is still checked
        self._refused(self.base(overrides={'sac': {'alpha': 0}}, algorithms=['cem_sac']),
                      'overrides.sac.alpha')
        self._refused({'tasks': ['Hopper-v3'], 'seeds': 1}, 'no arms')

    def test_cli_refuses_before_anything(self):
        path = os.path.join(self.tmp, 'bad.yaml')
        with open(path, 'w') as f:
            yaml.safe_dump(self.base(threads=0), f)
        out = os.path.join(self.tmp, 'out')
        r = lib.run_tool('sweep', 'run', path, '--out', out)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn('threads: must be an integer >= 1', r.stderr)
        self.assertFalse(os.path.exists(out))

    def test_duplicate_keys_are_refused(self):
        # yaml.safe_load keeps the last of two equal keys without a word: refused, with the key
        # and both lines, in the spec, nested in it, in an override file and in run_one --config
        path = os.path.join(self.tmp, 'dup.yaml')
        with open(path, 'w') as f:
            f.write('tasks: [Hopper-v3]\nalgorithms: [sac]\nseeds: 1\nbudget: 3000\n'
                    'budget: 4000\n')
        with self.assertRaises(SpecError) as ctx:
            Spec.load(path)
        self.assertIn("%s: line 5: the key 'budget' is given twice (first on line 4)" % path,
                      str(ctx.exception))
        with open(path, 'w') as f:
            f.write('tasks: [Hopper-v3]\nalgorithms: [sac]\nseeds: 1\noverrides:\n'
                    '  sac:\n    alpha: 0.1\n    batch_size: 64\n    alpha: 0.2\n')
        with self.assertRaises(SpecError) as ctx:
            Spec.load(path)
        self.assertIn("line 8: the key 'alpha' is given twice (first on line 6)",
                      str(ctx.exception))
        override = os.path.join(self.tmp, 'o.yaml')
        with open(override, 'w') as f:
            f.write('alpha: 0.1\nalpha: 0.3\n')
        with self.assertRaises(SpecError) as ctx:
            self._spec({'tasks': ['Hopper-v3'], 'seeds': 1, 'arms': [
                {'algo': 'sac', 'config': 'o.yaml'}]})
        self.assertIn("%s: line 2: the key 'alpha' is given twice" % override,
                      str(ctx.exception))
        # anchors and merge keys stay legal: a key given here overrides the merged one
        with open(path, 'w') as f:
            f.write('tasks: [Hopper-v3]\nseeds: 1\narms:\n'
                    '  - &b {algo: sac, overrides: {alpha: 0.1}}\n'
                    '  - <<: *b\n    name: other\n    overrides: {alpha: 0.3}\n')
        arms = {r['arm']: r for r in Spec.load(path).runs(self.tmp)}
        self.assertEqual(arms['other']['expected']['alpha'], 0.3)
        self.assertEqual(arms['sac_reference_code']['expected']['alpha'], 0.1)
        # the command-line tools: exit 2 naming the key, nothing started
        r = lib.run_tool('run_one', '--env', 'Hopper-v3', '--algo', 'sac', '--config', override,
                         '--bag', os.path.join(self.tmp, 'r.bag'))
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("line 2: the key 'alpha' is given twice", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, 'r.bag')))
        with open(path, 'w') as f:
            f.write('tasks: [Hopper-v3]\nalgorithms: [sac]\nseeds: 1\nseeds: 2\n')
        out = os.path.join(self.tmp, 'out')
        r = lib.run_tool('sweep', 'run', path, '--out', out)
        self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
        self.assertIn("line 4: the key 'seeds' is given twice (first on line 3)", r.stderr)
        self.assertNotIn('Traceback', r.stderr)
        self.assertFalse(os.path.exists(out))

    def _read_only(self, folder, cmd):
        """Run cmd with folder read-only: a read-only bind mount in a private mount namespace as
        root (permission bits do not stop root), chmod 555 otherwise."""
        env = lib.tool_env()
        if os.geteuid() == 0:
            probe = subprocess.run(['unshare', '-m', 'true'], capture_output=True)
            if probe.returncode != 0:
                self.skipTest('root without unshare -m: cannot make a read-only folder')
            script = 'mount --bind -o ro "$0" "$0" && exec "$@"'
            return subprocess.run(['unshare', '-m', 'sh', '-c', script, folder] + cmd,
                                  capture_output=True, text=True, env=env, timeout=120)
        os.chmod(folder, 0o555)
        try:
            return subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=120)
        finally:
            os.chmod(folder, 0o755)

    def test_unusable_out_folder(self):
        # --out a regular file, a path below one, a read-only folder: one error line naming
        # the path and the fix, exit 2, no traceback; the same for run_one's bag folder
        afile = os.path.join(self.tmp, 'afile')
        open(afile, 'w').close()
        ro = os.path.join(self.tmp, 'ro')
        os.mkdir(ro)

        def check(r, *texts):
            self.assertEqual(r.returncode, 2, r.stdout + r.stderr)
            self.assertNotIn('Traceback', r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            for t in texts:
                self.assertIn(t, r.stderr)
        fix = 'give --out a folder you can write in'
        check(lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', afile),
              '--out: %s is a file, not a folder' % afile, fix)
        check(lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', afile, '--check'),
              '%s is a file, not a folder' % afile)
        check(lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', os.path.join(afile, 'x')),
              '%s is a file' % afile, fix)
        check(self._read_only(ro, lib.tool_cmd('sweep', 'run', lib.TINY_SPEC, '--out', ro)),
              '--out: cannot write in %s (Read-only file system' % ro, fix)
        check(self._read_only(ro, lib.tool_cmd('sweep', 'run', lib.TINY_SPEC, '--out',
                                               os.path.join(ro, 'new'))),
              'cannot create the folder %s' % os.path.join(ro, 'new'), fix)
        self.assertEqual(os.listdir(ro), [])
        one = ('run_one', '--env', 'InvertedPendulum-v2', '--algo', 'cem', '--bag')
        bag = os.path.join(afile, 's0.bag')
        check(lib.run_tool(*(one + (bag,))), '--bag %s: %s is a file, not a folder' % (bag, afile),
              'name a bag in a folder you can write in')
        bag = os.path.join(ro, 'x', 's0.bag')
        check(self._read_only(ro, lib.tool_cmd(*(one + (bag,)))),
              '--bag %s: cannot create the folder %s' % (bag, os.path.dirname(bag)))
        bag = os.path.join(ro, 's0.bag')
        check(self._read_only(ro, lib.tool_cmd(*(one + (bag,)))),
              '--bag %s: cannot write in %s' % (bag, ro))

    def test_bags_from_before_the_gemm_backends(self):
        # a finished run recorded before gemm_backend/precision existed (committed results):
        # a spec asking for OpenBLAS fp32 accepts it, the default (auto) is a different run
        from cemsac_sweep import bagstate
        bag = os.path.join(lib.PKG_DIR, '..', '..', 'docs', 'results', 'table3_reduced',
                           'HalfCheetah-v3', 'cem_sac_paper', 's0.bag')
        stored = bagstate.read_state(bag)
        self.assertNotIn('gemm_backend', stored.config)

        def run(overrides):
            return specmod.single_run('HalfCheetah-v3', 'cem_sac', 'paper', 0, 100000, 1, 5, 60.0,
                                      'benchmark', overrides, bag)
        self.assertEqual(specmod.config_differences(
            run({'gemm_backend': 'openblas', 'precision': 'fp32'}), stored), [])
        diffs = specmod.config_differences(run({}), stored)
        self.assertEqual(len(diffs), 1, diffs)
        self.assertIn('gemm_backend', diffs[0])
        diffs = specmod.config_differences(run({'gemm_backend': 'openblas', 'alpha': 0.2}), stored)
        self.assertEqual(len(diffs), 1, diffs)
        self.assertIn('alpha', diffs[0])

    def test_bags_from_before_the_budget_rule(self):
        # bags recorded before budget_rule existed: CEM-SAC and SAC checked the budget inside a
        # generation, CEM and CEM-TD3 finished theirs (cemsac_analysis.runs.LEGACY_VALUES); so
        # a paper CEM-SAC bag continues a paper spec, and a reference_code CEM-SAC bag of that
        # time is not a run of today's reference_code (it cut its last generation)
        from cemsac_analysis import runs
        from cemsac_sweep import bagstate
        for algo in ('cem', 'cem_td3'):
            for profile in specmod.PROFILES:
                self.assertEqual(specmod.trainer_defaults(algo, profile)['budget_rule'].parse_stored(
                    runs.legacy_value('budget_rule', algo)), 'finish_generation')
        self.assertEqual(runs.legacy_value('budget_rule', 'cem_sac'), 'cut_generation')
        self.assertIsNone(runs.legacy_value('alpha', 'sac'))
        results = os.path.join(lib.PKG_DIR, '..', '..', 'docs', 'results', 'table3_reduced', 'Hopper-v3')
        for arm, profile, want in (('cem_sac_paper', 'paper', []),
                                   ('cem_sac_reference_code', 'reference_code',
                                    ['budget_rule', 'late_trigger', 'late_trigger_value'])):
            bag = os.path.join(results, arm, 's0.bag')
            stored = bagstate.read_state(bag)
            self.assertNotIn('budget_rule', stored.config)
            run = specmod.single_run('Hopper-v3', 'cem_sac', profile, 0, 100000, 1, 5, 60.0,
                                     'benchmark', {'gemm_backend': 'openblas', 'precision': 'fp32'}, bag)
            diffs = specmod.config_differences(run, stored)
            self.assertEqual(sorted(d.split(':')[0] for d in diffs), want, diffs)

    def test_one_default_profile(self):
        # the sweep's implicit profile, the trainer's (no ~profile, --print-defaults without
        # one), train.launch's and run_one's are the same profile
        out = subprocess.run([specmod._trainer_executable(), '--print-defaults', 'sac'],
                             stdout=subprocess.PIPE, universal_newlines=True, check=True).stdout
        self.assertIn('profile: "%s"' % specmod.DEFAULT_PROFILE, out)
        launch = ET.parse(os.path.join(lib.PKG_DIR, 'launch', 'train.launch')).getroot()
        arg = next(a for a in launch.iter('arg') if a.get('name') == 'profile')
        self.assertEqual(arg.get('default'), specmod.DEFAULT_PROFILE)
        from cemsac_sweep import cli
        self.assertEqual(cli.run_one_parser().get_default('profile'), specmod.DEFAULT_PROFILE)
        s = self._spec(self.base(algorithms=['cem']))
        self.assertEqual([a['profile'] for a in s.arms], [specmod.DEFAULT_PROFILE])

    def test_six_tasks_order_and_priority(self):
        # the experiment's spec: every task x algorithm once, CEM-SAC and SAC on every task
        # (Humanoid-v3 and Ant-v3 first) before any CEM-TD3 or CEM run
        six = Spec.load(os.path.join(SWEEPS_DIR, 'six_tasks.yaml'))
        runs = six.runs(self.tmp)
        self.assertEqual(len(runs), 24)
        self.assertEqual({r['budget'] for r in runs}, {1000000})
        self.assertEqual({r['profile'] for r in runs}, {specmod.DEFAULT_PROFILE})
        order = [(r['env'], r['algo']) for r in runs]
        self.assertEqual(order[:4], [('Humanoid-v3', 'cem_sac'), ('Humanoid-v3', 'sac'),
                                     ('Ant-v3', 'cem_sac'), ('Ant-v3', 'sac')])
        self.assertEqual({a for _, a in order[:12]}, {'cem_sac', 'sac'})
        self.assertEqual({a for _, a in order[12:]}, {'cem_td3', 'cem'})
        with self.assertRaises(specmod.SpecError) as e:
            self._spec({'tasks': ['Hopper-v3'], 'arms': [{'algo': 'sac', 'priority': 'high'}],
                        'seeds': 1, 'budget': 1000})
        self.assertIn('priority', str(e.exception))

    def test_shipped_specs(self):
        t3 = Spec.load(os.path.join(SWEEPS_DIR, 'table3.yaml'))
        self.assertEqual((len(t3.tasks), len(t3.arms), len(t3.seeds)), (6, 4, 30))
        self.assertEqual(len(t3.runs(self.tmp)), 720)
        self.assertEqual({r['budget'] for r in t3.runs(self.tmp)}, {1000000})
        self.assertEqual({a['profile'] for a in t3.arms}, {specmod.DEFAULT_PROFILE})
        red = Spec.load(os.path.join(SWEEPS_DIR, 'table3_reduced.yaml'))
        self.assertEqual(sorted(red.tasks), ['HalfCheetah-v3', 'Hopper-v3'])
        self.assertEqual(sorted(a['name'] for a in red.arms),
                         ['cem_paper', 'cem_sac_paper', 'cem_sac_reference_code', 'cem_td3_paper',
                          'sac_paper'])
        self.assertEqual({r['budget'] for r in red.runs(self.tmp)}, {100000})
        self.assertEqual(len(red.runs(self.tmp)), 2 * 5 * 3)
        abl = Spec.load(os.path.join(SWEEPS_DIR, 'ablation.yaml'))
        runs = abl.runs(self.tmp)
        base = next(r['expected'] for r in runs if r['arm'] == 'paper')
        ref = specmod.resolved_config('cem_sac', 'reference_code', 'Hopper-v3', {}, 0, 100000,
                                      1, 60)
        for arm in abl.arms:
            self.assertEqual((arm['algo'], arm['profile']), ('cem_sac', 'paper'))
            exp = next(r['expected'] for r in runs if r['arm'] == arm['name']
                       and r['env'] == 'Hopper-v3' and r['seed'] == 0)
            changed = {k for k in exp if exp[k] != base[k] and k != 'seed'}
            # one change from paper, each towards the published code's values (except the
            # variance rule, where the code differs from both profiles)
            if arm['name'] == 'paper':
                self.assertEqual(changed, set())
                continue
            self.assertTrue(changed, arm['name'])
            # the schedule arm ran (docs/results/ablation) with the code's switch read as 100k
            # counted steps; reference_code now reads it as the code does (budget_fraction 0.1,
            # 10k of a 100k budget), and the arm stays what its bags hold
            kept = {'late_trigger', 'late_trigger_value'} if arm['name'] == 'schedule_reference_code' else set()
            for k in changed - {'variance_rule', 'block_episodes', 'block_factor'} - kept:
                self.assertEqual(exp[k], ref[k], '%s: %s' % (arm['name'], k))


def finished_sweep(spec_path, out):
    """Fill out with finished synthetic bags of every run of the spec, each recorded with the
    configuration the spec asks for (so `sweep run` finds nothing to do)."""
    from cemsac_analysis.testing import write_run_bag
    spec = Spec.load(spec_path)
    runs = spec.runs(out)
    for run in runs:
        params = {k: specmod._show(v) for k, v in run['expected'].items()}
        params['env_slots'] = str(run['env_slots'])
        os.makedirs(os.path.dirname(run['bag']), exist_ok=True)
        write_run_bag(run['bag'], env_id=run['env'], algo=run['algo'], profile=run['profile'],
                      seed=run['seed'], budget=run['budget'], num_points=3, end='finished',
                      extra_params=params)
    return runs


class SweepFolderTest(unittest.TestCase):
    """A sweep folder owns its files: paths in it are relative to it (a copied or moved folder
    reads its own bags), and it holds the runs of one spec."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='cemsac_folder_')
        self.out = os.path.join(self.tmp, 'out')
        self.runs = finished_sweep(lib.TINY_SPEC, self.out)
        r = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', self.out)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn('4 finished', r.stdout)

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _status(self, folder):
        import json
        r = lib.run_tool('sweep', 'status', folder, '--json')
        self.assertNotIn('Traceback', r.stderr)
        return r.returncode, {row['run']: row for row in json.loads(r.stdout)['runs']}

    def test_copied_folder_reads_its_own_bags(self):
        import json
        from cemsac_sweep.cli import load_manifest_entry
        with open(os.path.join(self.out, 'manifest.json')) as f:
            doc = json.load(f)
        self.assertEqual(doc['root'], '.')
        self.assertEqual(sorted(r['bag'] for r in doc['runs']),
                         sorted(r['id'] + '.bag' for r in self.runs))
        # a copy in which one run's bag is gone: the copy's status says so, the original's not
        copy = os.path.join(self.tmp, 'elsewhere', 'copy')
        shutil.copytree(self.out, copy)
        gone = self.runs[1]
        os.remove(os.path.join(copy, gone['id'] + '.bag'))
        code, rows = self._status(copy)
        self.assertEqual(code, 1)
        self.assertEqual(rows[gone['id']]['state'], 'pending')
        self.assertEqual(rows[gone['id']]['bag'], os.path.join(copy, gone['id'] + '.bag'))
        self.assertEqual(sorted(r['state'] for r in rows.values()), ['finished'] * 3 + ['pending'])
        self.assertEqual(self._status(self.out)[0], 0)
        # run_one --manifest resolves the entry's bag in the folder as it is now
        self.assertEqual(load_manifest_entry(os.path.join(copy, 'manifest.json'),
                                             gone['index'])['bag'],
                         os.path.join(copy, gone['id'] + '.bag'))
        # a manifest written before relative paths (absolute bags under the original folder)
        for run in doc['runs']:
            run['bag'] = os.path.join(self.out, run['bag'])
        del doc['root']
        with open(os.path.join(copy, 'manifest.json'), 'w') as f:
            json.dump(doc, f)
        code, rows = self._status(copy)
        self.assertEqual(rows[gone['id']]['state'], 'pending')
        self.assertEqual(rows[gone['id']]['bag'], os.path.join(copy, gone['id'] + '.bag'))

    def test_one_spec_per_folder(self):
        with open(lib.TINY_SPEC) as f:
            tiny = yaml.safe_load(f)
        manifest = os.path.join(self.out, 'manifest.json')
        before = (lib.sha256(manifest), lib.sha256(os.path.join(self.out, 'spec.yaml')))
        # another spec into the folder: refused, naming both specs and the fix
        other = dict(tiny, name='other', seeds=[5, 6])
        other_path = os.path.join(self.tmp, 'other.yaml')
        with open(other_path, 'w') as f:
            yaml.safe_dump(other, f)
        for extra in (('--check',), ()):
            r = lib.run_tool('sweep', 'run', other_path, '--out', self.out, *extra)
            self.assertEqual(r.returncode, 6, r.stdout + r.stderr)
            self.assertNotIn('Traceback', r.stderr)
            for text in ("the sweep folder of the spec 'tiny' (%s)" % lib.TINY_SPEC,
                         "%s is another spec, 'other'" % other_path, 'another folder (--out)',
                         'delete %s' % self.out, 'Nothing was started'):
                self.assertIn(text, r.stderr)
            self.assertEqual((lib.sha256(manifest),
                              lib.sha256(os.path.join(self.out, 'spec.yaml'))), before)
            self.assertFalse(os.path.exists(os.path.join(self.out, 'InvertedPendulum-v2',
                                                         'cem_paper', 's5.run')))
        # the same spec from another file, with a seed added: continues the folder
        grown = dict(tiny, seeds=[0, 1, 2])
        grown_path = os.path.join(self.tmp, 'elsewhere.yaml')
        with open(grown_path, 'w') as f:
            yaml.safe_dump(grown, f)
        r = lib.run_tool('sweep', 'run', grown_path, '--out', self.out, '--check')
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn('4 finished, 2 to start', r.stdout)


class ArmAnalysisTest(unittest.TestCase):
    """summarize_runs/plot_runs on a sweep folder: arms with other overrides of one algorithm and
    profile are separate groups, labelled by arm."""

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='cemsac_arms_')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _write(self, folder, arm_params, with_manifest):
        import json
        from cemsac_analysis.testing import write_run_bag
        runs = []
        for arm, params, final in arm_params:
            for seed in range(2):
                bag = os.path.join(folder, 'Hopper-v3', arm, 's%d.bag' % seed)
                os.makedirs(os.path.dirname(bag), exist_ok=True)
                write_run_bag(bag, env_id='Hopper-v3', algo='cem_sac', seed=seed, budget=5000,
                              final_return=final, extra_params=params)
                runs.append({'bag': bag, 'arm': arm, 'id': 'Hopper-v3/%s/s%d' % (arm, seed)})
        if with_manifest:
            with open(os.path.join(folder, 'manifest.json'), 'w') as f:
                json.dump({'runs': runs}, f)

    def test_arms_are_separate_groups(self):
        arms = [('paper', {'alpha': '0.05'}, 3000.0), ('alpha_0.2', {'alpha': '0.2'}, 1000.0)]
        named = os.path.join(self.tmp, 'named')
        self._write(named, arms, with_manifest=True)
        r = lib.run_tool('summarize_runs', named)
        self.assertEqual(r.returncode, 0, r.stderr)
        header = next(l for l in r.stdout.splitlines() if l.startswith('| Environment'))
        self.assertIn('CEM-SAC (alpha_0.2)', header)
        self.assertIn('CEM-SAC (paper)', header)
        self.assertEqual(r.stdout.count('(n=2)'), 2, r.stdout)
        # the folder moved with its manifest (results committed elsewhere): the manifest's
        # absolute bag paths no longer exist, the ENV/ARM/sSEED.bag tails still name the arms
        moved = os.path.join(self.tmp, 'moved', 'named')
        shutil.copytree(named, moved)
        r = lib.run_tool('summarize_runs', moved)
        header = next(l for l in r.stdout.splitlines() if l.startswith('| Environment'))
        self.assertIn('CEM-SAC (alpha_0.2)', header)
        self.assertIn('CEM-SAC (paper)', header)
        # without a manifest (bags copied elsewhere): still apart, labelled by the difference
        bare = os.path.join(self.tmp, 'bare')
        self._write(bare, arms, with_manifest=False)
        r = lib.run_tool('summarize_runs', bare)
        header = next(l for l in r.stdout.splitlines() if l.startswith('| Environment'))
        self.assertIn('alpha=0.2', header)
        self.assertIn('alpha=0.05', header)
        self.assertEqual(r.stdout.count('(n=2)'), 2, r.stdout)
        # the negative control: the same configuration under two folder names is one group
        same = os.path.join(self.tmp, 'same')
        self._write(same, [('a', {'alpha': '0.05'}, 3000.0), ('b', {'alpha': '0.05'}, 3000.0)],
                    with_manifest=False)
        r = lib.run_tool('summarize_runs', same)
        self.assertEqual(r.stdout.count('(n=4)'), 1, r.stdout)
        png = os.path.join(self.tmp, 'arms.png')
        r = lib.run_tool('plot_runs', named, '-o', png,
                         env=lib.tool_env({'MPLBACKEND': 'Agg',
                                           'MPLCONFIGDIR': os.path.join(self.tmp, 'mpl')}))
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn('2 line(s), 4 run(s)', r.stdout)


if __name__ == '__main__':
    unittest.main()
