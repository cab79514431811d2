"""The local engine on the tiny sweep (InvertedPendulum-v2, CEM and SAC x 2 seeds, K=2):
SIGKILL the sweep mid-way, run it again, and check that finished bags kept their bytes, partial
runs resumed, every bag holds each generation once, no run used the environment's ROS master,
that a changed spec is refused without touching anything, and that --only and --finished-from
run some runs now and take finished ones from another folder."""
import os
import shutil
import signal
import subprocess
import tempfile
import time
import unittest
from collections import Counter

import yaml

import sweep_testlib as lib
from cemsac_sweep import bagstate
from cemsac_sweep.runner import processes_of_run


class LocalSweepTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='cemsac_sweep_local_')
        cls.out = os.path.join(cls.tmp, 'out')
        cls.decoy = lib.DecoyMaster()
        # a run that used the environment's master would show up on the decoy
        cls.env = lib.tool_env({'ROS_MASTER_URI': cls.decoy.uri})

    @classmethod
    def tearDownClass(cls):
        cls.decoy.stop()
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def _bags(self):
        with open(lib.TINY_SPEC) as f:
            spec = yaml.safe_load(f)
        bags = []
        for arm in ('cem_paper', 'sac_paper'):
            for seed in range(spec['seeds']):
                bags.append(os.path.join(self.out, 'InvertedPendulum-v2', arm, 's%d.bag' % seed))
        return bags

    def test_kill_resume_refuse(self):
        bags = self._bags()
        self.assertEqual(len(bags), 4)
        # 1. start the sweep, SIGKILL it once a run finished and another has a checkpoint
        proc = subprocess.Popen(lib.tool_cmd('sweep', 'run', lib.TINY_SPEC, '--out', self.out,
                                             '--workers', 2),
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                env=self.env, start_new_session=True)
        states = {}

        def mid_way():
            for b in bags:
                states[b] = bagstate.read_state(b).state if os.path.exists(b) else 'missing'
            finished = [b for b in bags if states[b] == bagstate.FINISHED]
            # a partial run far from its budget: one close to it may finish its last episodes
            # while it stops after the kill, and then no run is left partial
            partial = [b for b in bags if states[b] != bagstate.FINISHED
                       and os.path.exists(b[:-4] + '.ckpt') and far_from_done(b)]
            return finished and partial

        def far_from_done(bag):
            st = bagstate.read_state(bag)
            return st.budget > 0 and st.total_steps < st.budget // 2
        try:
            ok = lib.wait_for(mid_way, 240, period=0.1)
            if not ok:
                self.fail('no moment with a finished and a partial run within 240 s: %s' % states)
            proc.kill()   # SIGKILL the sweep process only
            proc.wait(30)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(30)
        # the engine gave its runs a manifest of its own (DIR/manifest.json is rewritten by
        # every `sweep run` into DIR); killed, it left it behind
        import glob
        own = glob.glob(os.path.join(self.out, 'local', 'manifest-*.json'))
        self.assertEqual([os.path.basename(p).rsplit('-', 1)[1] for p in own],
                         ['%d.json' % proc.pid])
        # its runs notice (parent-death signal) and stop cleanly
        self.assertTrue(lib.wait_for(lambda: not any(processes_of_run(b) for b in bags), 120),
                        'processes of the runs still alive 120 s after the sweep was killed')
        after_kill = {b: bagstate.read_state(b) for b in bags}
        finished = [b for b in bags if after_kill[b].state == bagstate.FINISHED]
        partial = [b for b in bags if after_kill[b].state in (bagstate.INTERRUPTED,
                                                              bagstate.KILLED)
                   and os.path.exists(b[:-4] + '.ckpt')]
        self.assertTrue(finished, 'no finished run after the kill: %s' % after_kill)
        self.assertTrue(partial, 'no partial run with a checkpoint after the kill: %s'
                        % {b: s.state for b, s in after_kill.items()})
        hashes = {b: lib.sha256(b) for b in finished}
        mtimes = {b: os.stat(b).st_mtime_ns for b in finished}
        # a partial run's bag cut inside its index (every chunk intact): it reads as what it
        # holds, not as an empty bag to start afresh, and the rerun resumes it
        from cemsac_analysis.reindex import header_index_pos
        from cemsac_analysis.testing import cut_in_index
        cut = next(b for b in partial if header_index_pos(b))
        cut_in_index(cut, 30)
        cut_bytes = lib.sha256(cut)
        self.assertEqual(bagstate.read_state(cut).state, after_kill[cut].state)
        st = lib.run_tool('sweep', 'status', self.out, env=self.env)
        self.assertEqual(st.returncode, 1, st.stdout + st.stderr)  # not all finished
        self.assertIn('total: 4 runs', st.stdout)
        row = next(l for l in st.stdout.splitlines()
                   if l.startswith(os.path.relpath(cut, self.out)[:-4] + ' '))
        self.assertIn(after_kill[cut].state, row)

        # 2. the same command again completes the sweep
        again = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', self.out, '--workers', 2,
                             env=self.env, timeout=300)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        self.assertIn('%d finished' % len(finished), again.stdout)
        for b in finished:
            self.assertEqual(lib.sha256(b), hashes[b], '%s changed after the rerun' % b)
            self.assertEqual(os.stat(b).st_mtime_ns, mtimes[b])
        for b in bags:
            s = bagstate.read_state(b)
            self.assertEqual(s.state, bagstate.FINISHED, '%s: %s' % (b, s.describe()))
            fit, curve = lib.generations(b)
            dup = [k for k, n in Counter(fit).items() if n > 1]
            self.assertEqual(dup, [], '%s: fitness messages recorded twice: %s' % (b, dup[:5]))
            self.assertEqual(curve, list(range(len(curve))),
                             '%s: learning-curve generations not each once from 0: %s' % (b, curve))
            self.assertEqual(sorted({g for g, _ in fit}), list(range(max(g for g, _ in fit) + 1)))
        for b in partial:
            sess = lib.sessions(b)
            self.assertTrue(any(s['resume'] for s in sess), '%s did not resume: %s' % (b, sess))
            self.assertEqual(sess[-1]['state'], 'finished')
        # the rerun removed the killed engine's manifest and its own
        self.assertEqual(glob.glob(os.path.join(self.out, 'local', '*')), [])
        # run_one reindexed the cut bag in place before resuming, keeping the original
        self.assertEqual(lib.sha256(cut[:-4] + '.orig.bag'), cut_bytes)
        with open(cut[:-4] + '.run/runner.log') as f:
            self.assertIn('reindexed it in place', f.read())
        ports = [s['port'] for b in bags for s in lib.sessions(b)]
        self.assertNotIn(11311, ports)
        self.assertEqual(self.decoy.nodes(), set(),
                         'nodes registered on the environment\'s master')

        # 3. a third run does nothing and touches nothing
        hashes = {b: lib.sha256(b) for b in bags}
        third = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', self.out, env=self.env,
                             timeout=120)
        self.assertEqual(third.returncode, 0, third.stdout + third.stderr)
        self.assertIn('4 finished', third.stdout)
        self.assertEqual({b: lib.sha256(b) for b in bags}, hashes)

        # 4. a changed spec (another CEM population) is refused, naming the difference
        with open(lib.TINY_SPEC) as f:
            spec = yaml.safe_load(f)
        spec['overrides']['cem']['population'] = 6
        changed = os.path.join(self.tmp, 'changed.yaml')
        with open(changed, 'w') as f:
            yaml.safe_dump(spec, f)
        refused = lib.run_tool('sweep', 'run', changed, '--out', self.out, env=self.env)
        self.assertEqual(refused.returncode, bagstate.EXIT_REFUSED,
                         refused.stdout + refused.stderr)
        self.assertIn('population: the bag has 4, the spec asks for 6', refused.stderr)
        self.assertIn('InvertedPendulum-v2/cem_paper/s0', refused.stderr)
        self.assertNotIn('sac_paper', refused.stderr)
        self.assertEqual({b: lib.sha256(b) for b in bags}, hashes)

        # 5. status: every run finished, as a table and as JSON
        st = lib.run_tool('sweep', 'status', self.out, env=self.env)
        self.assertEqual(st.returncode, 0, st.stdout + st.stderr)
        self.assertIn('total: 4 runs: 4 finished', st.stdout)
        js = lib.run_tool('sweep', 'status', self.out, '--json', env=self.env)
        import json
        data = json.loads(js.stdout)
        self.assertTrue(data['total']['all_finished'])
        self.assertEqual(sorted(r['run'] for r in data['runs']),
                         sorted(os.path.relpath(b, self.out)[:-4] for b in bags))

    def test_ctrl_c_while_runs_start(self):
        # SIGINT to the sweep moments after it started its first runs, while run_one is still
        # importing its modules (its own signal handling not installed yet): the sweep reports
        # them interrupted, exit 3, not failed; and no run goes on after the sweep exits
        import glob
        for delay in (0.0, 0.15, 0.6):
            out = os.path.join(self.tmp, 'ctrl_c_%g' % delay)
            proc = subprocess.Popen(lib.tool_cmd('sweep', 'run', lib.TINY_SPEC, '--out', out,
                                                 '--workers', 2),
                                    stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                    env=self.env, start_new_session=True)
            try:
                started = lib.wait_for(lambda: glob.glob(os.path.join(out, '*', '*', '*.run',
                                                                      'runner.log')), 120,
                                       period=0.01)
                self.assertTrue(started, 'no run started within 120 s')
                time.sleep(delay)
                proc.send_signal(signal.SIGINT)
                output, _ = proc.communicate(timeout=240)
            finally:
                if proc.poll() is None:
                    os.killpg(proc.pid, signal.SIGKILL)
                    proc.wait(30)
            self.assertEqual(proc.returncode, bagstate.EXIT_INTERRUPTED,
                             'SIGINT %g s after the first start:\n%s' % (delay, output))
            self.assertNotIn('failed:', output)
            self.assertIn('0 failed', output)
            self.assertIn('sweep: stopped;', output)
            bags = self._bags_in(out)
            self.assertTrue(lib.wait_for(lambda: not any(processes_of_run(b) for b in bags), 60))
            for b in bags:
                self.assertNotEqual(bagstate.read_state(b).state, bagstate.FINISHED,
                                    '%s ran on after the stop:\n%s' % (b, output))

    def test_only_then_finished_from(self):
        # --only cem runs the CEM arm and leaves SAC for later; a second folder started with
        # --finished-from the first gets those bags copied byte for byte (not run again), while
        # a bag that another configuration made is refused by name
        first = os.path.join(self.tmp, 'only_first')
        res = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', first, '--workers', 2,
                           '--only', 'cem', env=self.env)
        self.assertEqual(res.returncode, 0, res.stdout + res.stderr)
        self.assertIn('2 run(s) of the spec were not selected (--only)', res.stdout)
        cem = [b for b in self._bags_in(first) if '/cem_paper/' in b]
        sac = [b for b in self._bags_in(first) if '/sac_paper/' in b]
        for b in cem:
            self.assertEqual(bagstate.read_state(b).state, bagstate.FINISHED, b)
        for b in sac:
            self.assertFalse(os.path.exists(b), b)
        bad = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', first, '--only', 'td3',
                           env=self.env)
        self.assertEqual(bad.returncode, bagstate.EXIT_USAGE, bad.stdout + bad.stderr)
        self.assertIn('--only td3: td3 names no run of the spec', bad.stderr)
        # a CEM bag where the SAC s0 run belongs: another configuration, never copied
        os.makedirs(os.path.dirname(sac[0]))
        shutil.copyfile(cem[0], sac[0])
        second = os.path.join(self.tmp, 'only_second')
        check = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', second, '--check',
                             '--finished-from', first, env=self.env)
        self.assertEqual(check.returncode, 0, check.stdout + check.stderr)
        self.assertIn('2 finished run(s) would be copied (--check)', check.stdout)
        self.assertFalse(os.path.exists(second), '--check wrote into %s' % second)
        res = lib.run_tool('sweep', 'run', lib.TINY_SPEC, '--out', second, '--only', 'cem_paper',
                           '--finished-from', first, env=self.env)
        self.assertEqual(res.returncode, 0, res.stdout + res.stderr)
        self.assertIn('sweep: 2 finished run(s) copied from', res.stdout)
        self.assertIn('0 run(s) to do', res.stdout)
        self.assertIn('sac_paper/s0.bag: not copied, made with another configuration (algo: the '
                      'bag has cem, the spec asks for sac', res.stdout)
        for src, dst in zip(cem, [b for b in self._bags_in(second) if '/cem_paper/' in b]):
            with open(src, 'rb') as a, open(dst, 'rb') as b:
                self.assertEqual(a.read(), b.read(), dst)
        for b in self._bags_in(second):
            if '/sac_paper/' in b:
                self.assertFalse(os.path.exists(b), b)

    def _bags_in(self, out):
        with open(lib.TINY_SPEC) as f:
            spec = yaml.safe_load(f)
        return [os.path.join(out, 'InvertedPendulum-v2', arm, 's%d.bag' % seed)
                for arm in ('cem_paper', 'sac_paper') for seed in range(spec['seeds'])]


class ProgressLineTest(unittest.TestCase):
    """The engine's progress line while a resumed run rebuilds its bag to its checkpoint."""

    def test_rate_never_negative_after_a_resume(self):
        import re
        import types
        from cemsac_sweep.engine import LocalEngine
        spec = types.SimpleNamespace(threads=1, path='tiny.yaml', name='tiny')
        runs = [{'id': 'T/a/s0', 'budget': 1000, 'plan': 'to resume'}]
        eng = LocalEngine(spec, tempfile.gettempdir(), runs, runs, 1)
        eng.already = 0
        eng.steps['T/a/s0'] = 800          # the bag before the resume: past the checkpoint
        eng.t0, eng.steps0 = time.time() - 10, 800
        eng.steps['T/a/s0'] = 600          # rebuilt to the checkpoint
        line = eng._line()
        rate = float(re.search(r'\| (-?[0-9.]+) steps/s', line).group(1))
        self.assertGreaterEqual(rate, 0, line)
        eng.t0 -= 10                       # 10 s later, 100 steps on
        eng.steps['T/a/s0'] = 700
        rate = float(re.search(r'\| (-?[0-9.]+) steps/s', eng._line()).group(1))
        self.assertAlmostEqual(rate, 10.0, delta=1.0)


if __name__ == '__main__':
    unittest.main()
