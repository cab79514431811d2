"""run_outcome and run_one report the trainer's real outcome, where roslaunch says 0.

- run_outcome: the exit status of synthetic bags of every kind of ending;
- run_one: a good tiny run exits 0; a run whose trainer refuses a parameter exits 1 and names
  the parameter, while plain roslaunch of the same run exits 0 (the negative control: why the
  wrapper is needed); a bad parameter on run_one's own command line is refused before anything
  starts.
"""
import json
import os
import shutil
import subprocess
import tempfile
import unittest

import sweep_testlib as lib
from cemsac_sweep import bagstate
from cemsac_analysis.testing import write_empty_bag, write_run_bag


class RunOutcomeTest(unittest.TestCase):

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix='cemsac_run_outcome_')

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def _bag(self, name, **kw):
        path = os.path.join(self.tmp, name + '.bag')
        write_run_bag(path, env_id='InvertedPendulum-v2', algo='cem', budget=2000,
                      num_points=5, **kw)
        return path

    def test_exit_status_per_ending(self):
        cases = [
            (self._bag('finished'), 0, 'finished (budget_reached)'),
            (self._bag('interrupted', end='interrupted'), 3, 'interrupted (interrupted)'),
            (self._bag('error', end='interrupted', reason='error: env server gone'), 1,
             'failed (error: env server gone)'),
            (self._bag('killed', end='killed'), 4, 'killed'),
            (self._bag('truncated', end='killed', truncate=0.6), 4, 'killed'),
            (os.path.join(self.tmp, 'nothing.bag'), 5, 'missing'),
        ]
        empty = os.path.join(self.tmp, 'empty.bag')
        write_empty_bag(empty)
        cases.append((empty, 4, 'empty'))
        garbage = os.path.join(self.tmp, 'garbage.bag')
        with open(garbage, 'w') as f:
            f.write('not a bag\n' * 10)
        cases.append((garbage, 5, 'unreadable'))
        for path, code, text in cases:
            r = lib.run_tool('run_outcome', path)
            self.assertEqual(r.returncode, code, '%s: %s%s' % (path, r.stdout, r.stderr))
            self.assertIn(text, r.stdout)
        # several bags: the first one that did not finish decides
        r = lib.run_tool('run_outcome', '-q', cases[0][0], cases[2][0], cases[1][0])
        self.assertEqual((r.returncode, r.stdout), (1, ''))
        r = lib.run_tool('run_outcome', '--json', cases[1][0])
        self.assertEqual(json.loads(r.stdout)['state'], 'interrupted')

    def test_finished_short_of_budget_is_failure(self):
        # run_end finished=true but fewer steps than the budget: not a finished run
        path = self._bag('short', end='finished')
        st = bagstate.read_state(path)
        self.assertEqual(st.state, bagstate.FINISHED)
        import rosbag
        short = os.path.join(self.tmp, 'short2.bag')
        with rosbag.Bag(path) as src, rosbag.Bag(short, 'w') as dst:
            for topic, msg, t in src.read_messages():
                if topic == '/cemsac/run_end':
                    msg.total_steps = 100
                dst.write(topic, msg, t)
        r = lib.run_tool('run_outcome', short)
        self.assertEqual(r.returncode, 1, r.stdout)
        self.assertIn('short of the budget', r.stdout)

    def test_cut_inside_the_index(self):
        # every chunk intact, the file cut in the index records after them: the bag reads as
        # what it holds (here: interrupted at half the budget), never as empty / pending
        from cemsac_analysis import reindex
        from cemsac_analysis.testing import cut_in_index
        whole = self._bag('whole', end='interrupted')
        full = bagstate.read_state(whole)
        self.assertEqual(full.state, bagstate.INTERRUPTED)
        size = os.path.getsize(whole)
        pos = reindex.header_index_pos(whole)
        for into in (0, 5, 30, (size - pos) // 2, -40, -1):
            path = os.path.join(self.tmp, 'cut_%d.bag' % into)
            shutil.copyfile(whole, path)
            cut_in_index(path, into)
            original = lib.sha256(path)
            st = bagstate.read_state(path)
            self.assertEqual((st.state, st.total_steps, st.generation),
                             (full.state, full.total_steps, full.generation),
                             'cut %d bytes into the index: %s' % (into, st.describe()))
            self.assertTrue(st.reindexed)
            self.assertEqual(lib.sha256(path), original)     # reading leaves the file alone
            r = lib.run_tool('run_outcome', path)
            self.assertEqual(r.returncode, bagstate.EXIT_INTERRUPTED, r.stdout + r.stderr)
            # the repair: a verified copy replaces the file, the original kept as .orig.bag
            backup, count = reindex.repair_in_place(path)
            self.assertEqual(backup, path[:-4] + '.orig.bag')
            self.assertEqual(lib.sha256(backup), original)
            self.assertEqual(count, reindex.count_messages(whole))
            st = bagstate.read_state(path)
            self.assertFalse(st.reindexed)
            self.assertEqual(st.state, bagstate.INTERRUPTED)
            self.assertEqual([n for n in os.listdir(self.tmp) if 'reindex' in n], [])
        # run_outcome --repair: the same repair from the command line
        path = os.path.join(self.tmp, 'cut_cli.bag')
        shutil.copyfile(whole, path)
        cut_in_index(path, 30)
        original = lib.sha256(path)
        r = lib.run_tool('run_outcome', '--repair', path)
        self.assertEqual(r.returncode, bagstate.EXIT_INTERRUPTED, r.stdout + r.stderr)
        self.assertIn('%s: reindexed in place' % path, r.stderr)
        self.assertEqual(lib.sha256(path[:-4] + '.orig.bag'), original)
        self.assertFalse(bagstate.read_state(path).reindexed)
        # a bag without one complete chunk is not "repaired" into an empty one
        stub = os.path.join(self.tmp, 'stub.bag')
        shutil.copyfile(whole, stub)
        with open(stub, 'r+b') as f:
            f.truncate(200)
        with self.assertRaises(reindex.ReindexError):
            reindex.repair_in_place(stub)
        self.assertEqual(os.path.getsize(stub), 200)
        self.assertFalse(os.path.exists(stub[:-4] + '.orig.bag'))
        self.assertEqual(bagstate.read_state(stub).state, bagstate.EMPTY)

    def test_resumed_with_a_smaller_budget(self):
        # a run recorded with budget 4000, resumed with budget:=3000 (the trainer keeps the
        # first session's /cemsac/config; its status messages carry the session's budget) and
        # stopped with budget_reached past 3000: finished
        import rosbag
        src = self._bag('budget_src', end='finished')   # budget 2000, steps just past it
        path = os.path.join(self.tmp, 'smaller_budget.bag')
        with rosbag.Bag(src) as inbag, rosbag.Bag(path, 'w') as out:
            msgs = list(inbag.read_messages())
            last_gen = max(m.generation for t, m, _ in msgs if t == '/cemsac/status')
            for topic, msg, t in msgs:
                if topic == '/cemsac/config':
                    msg.budget = 4000
                    msg.values = ['4000' if k == 'budget' else v
                                  for k, v in zip(msg.keys, msg.values)]
                elif topic == '/cemsac/status' and msg.generation < last_gen // 2:
                    msg.budget = 4000    # the first session's status messages
                out.write(topic, msg, t)
        st = bagstate.read_state(path)
        self.assertEqual(st.state, bagstate.FINISHED, st.describe())
        self.assertEqual((st.budget, st.config_budget), (2000, 4000))
        r = lib.run_tool('run_outcome', path)
        self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
        self.assertIn('finished (budget_reached) at', r.stdout)
        self.assertIn('/2000 steps', r.stdout)

    def test_run_one_good_and_bad(self):
        decoy = lib.DecoyMaster()
        env = lib.tool_env({'ROS_MASTER_URI': decoy.uri})
        try:
            # a good tiny run: exit 0, run_outcome agrees
            good = os.path.join(self.tmp, 'good', 'cem_s0.bag')
            cfg = os.path.join(self.tmp, 'cem.yaml')
            with open(cfg, 'w') as f:
                f.write('population: 4\neval_episodes: 2\nhidden: [16, 16]\n')
            r = lib.run_tool('run_one', '--env', 'InvertedPendulum-v2', '--algo', 'cem',
                             '--budget', 1500, '--num-envs', 2, '--config', cfg, '--bag', good,
                             '--quiet', env=env, timeout=240)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertEqual(lib.run_tool('run_outcome', good).returncode, 0)
            # run again: nothing to do, still 0, the bag untouched
            digest = lib.sha256(good)
            r = lib.run_tool('run_one', '--env', 'InvertedPendulum-v2', '--algo', 'cem',
                             '--budget', 1500, '--num-envs', 2, '--config', cfg, '--bag', good,
                             '--quiet', env=env, timeout=240)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            self.assertIn('already finished', r.stderr)
            self.assertEqual(lib.sha256(good), digest)

            # a parameter the trainer refuses (alpha must be > 0), given to the trainer
            # unchecked through a manifest entry: run_one exits 1 and names the parameter
            bad = os.path.join(self.tmp, 'bad', 'sac_s0.bag')
            from cemsac_sweep.spec import single_run
            entry = single_run('InvertedPendulum-v2', 'sac', 'paper', 0, 1000, 1, 2, 60.0,
                               'benchmark', {}, bad)
            entry['overrides'] = {'alpha': -1.0}
            manifest = os.path.join(self.tmp, 'bad_manifest.json')
            with open(manifest, 'w') as f:
                json.dump({'runs': [entry]}, f)
            r = lib.run_tool('run_one', '--manifest', manifest, '--index', 0, '--quiet',
                             env=env, timeout=240)
            self.assertEqual(r.returncode, bagstate.EXIT_FAILED, r.stdout + r.stderr)
            self.assertIn("parameter 'alpha'", r.stderr)

            # the negative control: roslaunch of the same run says 0
            bad_cfg = os.path.join(self.tmp, 'bad.yaml')
            with open(bad_cfg, 'w') as f:
                f.write('alpha: -1\n')
            port = lib.free_port()
            launch = subprocess.run(
                ['roslaunch', '-p', str(port), 'cemsac_ros', 'train.launch',
                 'env:=InvertedPendulum-v2', 'algo:=sac', 'budget:=1000', 'num_envs:=2',
                 'config:=%s' % bad_cfg, 'bag:=%s' % os.path.join(self.tmp, 'ctl.bag')],
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=240,
                env=lib.tool_env({'ROS_MASTER_URI': 'http://localhost:%d' % port}))
            self.assertIn("parameter 'alpha'", launch.stdout)   # the trainer did fail ...
            if launch.returncode != 0:  # ... and roslaunch said 0 when this test was written
                print('note: roslaunch now exits %d for a failed trainer' % launch.returncode)

            # the same bad value on run_one's own command line: refused before starting
            r = lib.run_tool('run_one', '--env', 'InvertedPendulum-v2', '--algo', 'sac',
                             '--config', bad_cfg, '--bag', os.path.join(self.tmp, 'b2.bag'),
                             env=env, timeout=120)
            self.assertEqual(r.returncode, bagstate.EXIT_USAGE, r.stdout + r.stderr)
            self.assertIn("parameter 'alpha' = -1 is not allowed: it must be [1e-09, 1e+06]",
                          r.stderr)
            self.assertFalse(os.path.exists(os.path.join(self.tmp, 'b2.bag')))
            self.assertEqual(decoy.nodes(), set())
        finally:
            decoy.stop()


if __name__ == '__main__':
    unittest.main()
