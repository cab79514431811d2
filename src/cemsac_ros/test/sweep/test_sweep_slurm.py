"""The slurm engine on a throwaway single-node Slurm cluster of the test's own (slurm_cluster):
the tiny sweep is submitted as one job array; a run sent SIGTERM through Slurm
(`scancel --signal=TERM`) stops cleanly, requeues itself and resumes from its checkpoint; every
run finishes and `sweep status` says so. Needs root (slurmd); as root it runs, never skips."""
import glob
import json
import os
import shutil
import subprocess
import tempfile
import time
import unittest
from collections import Counter

import yaml

import sweep_testlib as lib
import slurm_cluster
from cemsac_sweep import bagstate
from cemsac_sweep.runner import is_running


@unittest.skipUnless(os.geteuid() == 0, 'slurmd must run as root (CI runs as root)')
class SlurmSweepTest(unittest.TestCase):
    BUDGET = 12000

    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix='cemsac_sweep_slurm_')
        self.out = os.path.join(self.tmp, 'out')
        self.cluster = slurm_cluster.SlurmCluster(cpus=2)
        self.cluster.start()   # a ClusterError fails the test with the daemons' logs
        self.env = self.cluster.env(lib.tool_env())
        self.env['SLURM_CONF'] = self.cluster.conf
        self.scancel = None
        # the tiny sweep with a budget long enough that a run is still far from it when Slurm
        # delivers the SIGTERM: at 2,500 steps a run of the in-process transport ends about a
        # second after its first checkpoint, sooner than scancel's signal reaches it
        with open(lib.TINY_SPEC) as f:
            spec = yaml.safe_load(f)
        spec['budget'] = self.BUDGET
        self.spec = os.path.join(self.tmp, 'tiny_slurm.yaml')
        with open(self.spec, 'w') as f:
            yaml.safe_dump(spec, f)

    def tearDown(self):
        if self.scancel is not None and self.scancel.poll() is None:
            self.scancel.kill()
            self.scancel.wait(10)
        subprocess.run(['scancel', '--full', '-u', 'root'], env=self.env, capture_output=True,
                       timeout=30)
        self.cluster.stop()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _status(self):
        r = lib.run_tool('sweep', 'status', self.out, '--json', env=self.env, timeout=60)
        return json.loads(r.stdout)

    def test_array_term_requeue_resume(self):
        sub = lib.run_tool('sweep', 'run', self.spec, '--out', self.out, '--engine', 'slurm',
                           env=self.env, timeout=120)
        self.assertEqual(sub.returncode, 0, sub.stdout + sub.stderr)
        job = sub.stdout.strip().splitlines()[-1]
        self.assertTrue(job.isdigit(), sub.stdout)
        manifests = glob.glob(os.path.join(self.out, 'slurm', 'manifest-*.json'))
        self.assertEqual(len(manifests), 1)
        with open(manifests[0]) as f:
            self.assertEqual(json.load(f)['root'], '..')   # bag paths relative to DIR
        from cemsac_sweep import manifest
        entries = manifest.load(manifests[0])['runs']   # with the bags resolved in DIR
        self.assertTrue(all(e['bag'].startswith(self.out + os.sep) for e in entries))
        self.assertEqual(len(entries), 4)

        # a running run with a checkpoint, not finished: SIGTERM it through Slurm
        target = {}

        def pick():
            for i, e in enumerate(entries):
                st = bagstate.read_state(e['bag'])
                # far from its budget: one close to it may finish before the signal arrives
                if (is_running(e['bag']) and os.path.exists(e['bag'][:-4] + '.ckpt')
                        and st.state == bagstate.KILLED
                        and 0 < st.total_steps < self.BUDGET // 2):
                    target.update(index=i, bag=e['bag'], id=e['id'])
                    return True
            return False
        self.assertTrue(lib.wait_for(pick, 240, period=0.2),
                        'no running run with a checkpoint within 240 s:\n%s\n%s'
                        % (self.cluster.squeue(job), self.cluster.logs()))
        task = '%s_%d' % (job, target['index'])
        # scancel retries for a while when Slurm answers "try again later" for the batch step
        # although the job step got the signal: do not wait for it
        self.scancel = subprocess.Popen(['scancel', '--signal=TERM', task], env=self.env,
                                        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)

        def interrupted():
            s = lib.sessions(target['bag'])
            return s and s[0]['state'] == 'interrupted'
        self.assertTrue(lib.wait_for(interrupted, 90),
                        'the run did not stop on SIGTERM: %s' % lib.sessions(target['bag']))
        # scancel may still be retrying ("Job can not be altered now, try again later" for the
        # batch step): stop it before it signals the requeued task again
        if self.scancel.poll() is None:
            self.scancel.kill()
            self.scancel.wait(10)
        first = lib.sessions(target['bag'])[0]
        self.assertEqual(first['exit'], bagstate.EXIT_INTERRUPTED)
        self.assertLess(first['total_steps'], first['budget'])

        # requeued: Slurm holds a requeued job until a begin time about two minutes on
        # (Reason=BeginTime); release it now (StartTime=now; scontrol refuses BeginTime=) so
        # that the test stays short: the requeue itself is what is tested
        def requeued():
            rows = [r for r in self.cluster.squeue(job) if r[0] == task]
            return (rows and rows[0][1] == 'PENDING') or len(lib.sessions(target['bag'])) > 1
        self.assertTrue(lib.wait_for(requeued, 90), 'task %s was not requeued: %s\n%s'
                        % (task, self.cluster.squeue(job), self.cluster.job_info(task)))

        def released():
            rows = [r for r in self.cluster.squeue(job) if r[0] == task]
            if not rows or rows[0][1] != 'PENDING':
                return True    # started (or done) already
            if 'BeginTime' not in rows[0][2]:
                return False
            u = subprocess.run(['scontrol', 'update', 'JobId=%s' % task, 'StartTime=now'],
                               env=self.env, capture_output=True, timeout=30)
            return u.returncode == 0
        self.assertTrue(lib.wait_for(released, 60, period=0.5),
                        'could not release %s: %s %s' % (task, self.cluster.squeue(job),
                                                         self.cluster.job_info(task)))

        def all_done():
            return self._status()['total']['all_finished'] and not self.cluster.squeue(job)
        self.assertTrue(lib.wait_for(all_done, 300, period=2),
                        'the sweep did not finish: %s\n%s' % (self._status(),
                                                              self.cluster.logs()))
        sess = lib.sessions(target['bag'])
        self.assertGreaterEqual(len(sess), 2, sess)
        self.assertTrue(sess[-1]['resume'], sess)
        self.assertEqual(sess[-1]['state'], 'finished')
        self.assertIn('Restarts=1', self.cluster.job_info(task))
        with open(os.path.join(self.out, 'slurm', '%s.out' % task)) as f:
            log = f.read()
        self.assertIn('requeueing it', log)
        self.assertIn('resuming from', log)
        for e in entries:
            fit, curve = lib.generations(e['bag'])
            self.assertEqual([k for k, n in Counter(fit).items() if n > 1], [], e['id'])
            self.assertEqual(curve, list(range(len(curve))), e['id'])
        st = lib.run_tool('sweep', 'status', self.out, env=self.env)
        self.assertEqual(st.returncode, 0, st.stdout + st.stderr)
        self.assertIn('total: 4 runs: 4 finished', st.stdout)
        # submitting again: nothing left to do
        again = lib.run_tool('sweep', 'run', self.spec, '--out', self.out, '--engine',
                             'slurm', env=self.env, timeout=120)
        self.assertEqual(again.returncode, 0, again.stdout + again.stderr)
        self.assertIn('nothing to submit', again.stdout)


if __name__ == '__main__':
    unittest.main()
