"""run_generations on hand-written bags: steps by kind, fitness by origin, recomputed updates.

Each bag holds a short, fully known sequence of episodes. The expected update counts are
worked out by hand in the comments from the schedule written into the bag's config (the rule
of sac_trainer.cpp / cem_sac_trainer.cpp: after each stored step of a training episode, 0 updates while
the buffer holds fewer than learning_starts transitions, else updates_per_step, or
updates_per_step_late once late_trigger has fired).
"""
import json
import os
import shutil
import tempfile
import unittest

import tools_testlib as lib


def _write_bag(path, algo, params, events):
    """events: ('ep', kind, length) | ('fit', origin, fitness) | ('lc', mean, std)."""
    import rosbag
    import rospy
    from cemsac_msgs.msg import EpisodeSummary, Fitness, LearningCurve, RunConfig
    keys = sorted(params)
    t = [1700000000.0]

    def stamp():
        t[0] += 0.01
        return rospy.Time.from_sec(t[0])

    with rosbag.Bag(path, 'w') as bag:
        bag.write('/cemsac/config', RunConfig(run_id='gen-test-%s' % algo, env_id='Hopper-v3',
                                              algo=algo, profile='paper', seed=0, budget=10000,
                                              keys=keys, values=[str(params[k]) for k in keys]),
                  stamp())
        gen, total = 0, 0
        for e in events:
            if e[0] == 'ep':
                if e[1] not in ('eval',) and not (e[1] == 'warmup'):
                    total += e[2]
                bag.write('/cemsac/episode', EpisodeSummary(return_=1.0, length=e[2], kind=e[1],
                                                            truncated=True), stamp())
            elif e[0] == 'fit':
                bag.write('/cemsac/fitness', Fitness(generation=gen, origin=e[1], fitness=e[2],
                                                     total_steps=total), stamp())
            else:
                bag.write('/cemsac/learning_curve',
                          LearningCurve(total_steps=total, generation=gen, return_mean=e[1],
                                        cem_std_mean=e[2], num_episodes=1,
                                        wall_time=2.5 + 5.0 * gen), stamp())
                gen += 1


SCHEDULE = {'updates_per_step': 2, 'updates_per_step_late': 3, 'late_trigger': 'counted_steps',
            'late_trigger_value': 2500, 'learning_starts': 100, 'replay_capacity': 1000000,
            'warmup_counted': 'false'}

# warm-up 200 (stored, not counted), then generation 0: CEM 1000, training 1000, score 1000,
# and an evaluation (neither stored nor counted); generation 1: training 500, score 500.
CEM_SAC_EVENTS = [
    ('ep', 'warmup', 200),
    ('ep', 'cem', 1000), ('fit', 'cem', 10.0),
    ('ep', 'rl_train', 1000), ('ep', 'rl_score', 1000), ('fit', 'rl', 50.0),
    ('ep', 'eval', 1000), ('lc', 40.0, 0.05),
    ('ep', 'cem', 500), ('fit', 'elite', 30.0),
    ('ep', 'rl_train', 500), ('ep', 'rl_score', 500), ('fit', 'rl', 70.0), ('fit', 'rl', 60.0),
    ('ep', 'eval', 1000), ('lc', 65.0, 0.04),
]


class GenerationsTest(unittest.TestCase):
    def setUp(self):
        lib.require_msgs(self)
        self.tmp = tempfile.mkdtemp(prefix='cemsac_gen_')

    def tearDown(self):
        shutil.rmtree(self.tmp, ignore_errors=True)

    def _json(self, *paths):
        out = lib.run_tool('run_generations', '--json', *paths)
        self.assertEqual(out.returncode, 0, out.stderr)
        return json.loads(out.stdout)

    def test_cem_sac_counted_steps_fitness_and_updates(self):
        path = os.path.join(self.tmp, 'cem_sac.bag')
        _write_bag(path, 'cem_sac', SCHEDULE, CEM_SAC_EVENTS)
        (a,) = self._json(path)
        # counted: cem 1000+500, rl_train 1000+500, rl_score 1000+500; not warm-up, not eval
        self.assertEqual(a['steps_by_kind'], {'cem': 1500, 'rl_train': 1500, 'rl_score': 1500})
        self.assertEqual(a['counted_steps'], 4500)
        g0, g1 = a['generations']
        # generation 0's training episode starts with 1200 stored and 1000 counted: counted
        # reaches 1001..2000 < 2500, every stored count >= 100: 1000 steps x 2 = 2000 updates.
        self.assertEqual(g0['updates'], 2000)
        # generation 1's starts at 3500 counted (cem 500 came first): all late: 500 x 3.
        self.assertEqual(g1['updates'], 1500)
        self.assertEqual(a['updates'], 3500)
        self.assertAlmostEqual(a['updates_per_counted_step'], 3500 / 4500)
        self.assertEqual(g0['cem'], [10.0])
        self.assertEqual(g0['rl'], [50.0])
        self.assertEqual(g1['elite'], [30.0])
        self.assertEqual(g1['rl'], [70.0, 60.0])
        self.assertEqual(g1['mean_return'], 65.0)
        self.assertEqual(g0['train_episodes'], 1)
        # the curve points: 40 at 3000 counted steps, then 65 at 4500 (the best and the last)
        self.assertEqual(a['last'], {'return': 65.0, 'steps': 4500})
        self.assertEqual(a['best'], {'return': 65.0, 'steps': 4500})
        self.assertEqual(a['wall_time'], 7.5)

    def test_budget_fraction_switches_at_a_generation_start(self):
        # reference_code's rule: late from the first generation start at or past 15 % of the
        # bag's budget (10000): 1500 counted steps. Generation 0 starts at 0 and its training
        # episode crosses 1500 (counted 1001..2000) without switching: 1000 x 2 (a counted_steps
        # trigger at 1500 would make 500 x 2 + 500 x 3 = 2500). Generation 1 starts at 3000
        # counted: late, 500 x 3.
        path = os.path.join(self.tmp, 'cem_sac_bf.bag')
        params = dict(SCHEDULE, late_trigger='budget_fraction', late_trigger_value=0.15)
        _write_bag(path, 'cem_sac', params, CEM_SAC_EVENTS)
        (a,) = self._json(path)
        g0, g1 = a['generations']
        self.assertEqual(g0['updates'], 2000)
        self.assertEqual(g1['updates'], 1500)
        self.assertEqual(a['updates'], 3500)

    def test_learning_starts_and_buffer_fraction(self):
        path = os.path.join(self.tmp, 'cem_sac_lf.bag')
        params = dict(SCHEDULE, learning_starts=1500, late_trigger='buffer_fraction',
                      late_trigger_value=0.5, replay_capacity=7000)
        _write_bag(path, 'cem_sac', params, CEM_SAC_EVENTS)
        (a,) = self._json(path)
        g0, g1 = a['generations']
        # generation 0: stored 1201..2200; updates from stored 1500 on (701 steps), 2 each
        # (late needs stored >= 3500).
        self.assertEqual(g0['updates'], 1402)
        # generation 1 starts with 3700 stored (200+1000+1000+1000+500): late, 500 x 3
        self.assertEqual(g1['updates'], 1500)

    def test_warmup_counted(self):
        path = os.path.join(self.tmp, 'cem_sac_wc.bag')
        _write_bag(path, 'cem_sac', dict(SCHEDULE, warmup_counted='true'), CEM_SAC_EVENTS)
        (a,) = self._json(path)
        self.assertEqual(a['steps_by_kind']['warmup'], 200)
        self.assertEqual(a['counted_steps'], 4700)
        # counted now reaches 1201..2200 in generation 0: still early, 2000 updates
        self.assertEqual(a['generations'][0]['updates'], 2000)

    def test_sac_train_episodes_and_cem_has_no_update_count(self):
        sac = os.path.join(self.tmp, 'sac.bag')
        _write_bag(sac, 'sac', dict(SCHEDULE, updates_per_step=1, late_trigger='never'),
                   [('ep', 'train', 50), ('ep', 'train', 150), ('fit', 'rl', 5.0),
                    ('lc', 12.0, float('nan'))])
        cem = os.path.join(self.tmp, 'cem.bag')
        _write_bag(cem, 'cem', SCHEDULE, [('ep', 'cem', 300), ('fit', 'cem', 1.0),
                                          ('lc', 2.0, 0.1)])
        s, c = self._json(sac, cem)
        # SAC: stored 1..200, updates from stored 100 on: 101 updates; fitness not bucketed
        self.assertEqual(s['updates'], 101)
        self.assertEqual(s['generations'][0]['train_episodes'], 2)
        self.assertEqual(s['generations'][0]['rl'], [])
        self.assertIsNone(c['updates'])
        self.assertEqual(c['counted_steps'], 300)

    def test_text_report_and_bad_input(self):
        path = os.path.join(self.tmp, 'cem_sac.bag')
        _write_bag(path, 'cem_sac', SCHEDULE, CEM_SAC_EVENTS)
        out = lib.run_tool('run_generations', path)
        self.assertEqual(out.returncode, 0, out.stderr)
        self.assertIn('updates 3500 (0.778 per counted step)', out.stdout)
        self.assertIn('rl_train 1500 (33%)', out.stdout)
        self.assertIn('curve: last 65.0 at 4500, best 65.0 at 4500; wall time 8 s', out.stdout)
        junk = os.path.join(self.tmp, 'junk.bag')
        with open(junk, 'w') as f:
            f.write('not a bag')
        out = lib.run_tool('run_generations', path, junk)
        self.assertEqual(out.returncode, 2)
        self.assertIn(junk, out.stderr)
        # a bag without the schedule keys names the missing key
        bare = os.path.join(self.tmp, 'bare.bag')
        _write_bag(bare, 'cem_sac', {'learning_starts': 1}, CEM_SAC_EVENTS)
        out = lib.run_tool('run_generations', bare)
        self.assertEqual(out.returncode, 2)
        self.assertIn('updates_per_step', out.stderr)


if __name__ == '__main__':
    unittest.main()
