"""The sweep specification (SPEC.yaml): validation, arms, runs, and each run's configuration.

A sweep is the cross product tasks x arms x seeds. An arm is a named (algo, profile,
overrides) triple; `algorithms` x `profiles` is a shorthand for the arms named ALGO_PROFILE.
Each run's bag is DIR/ENV/ARM/sSEED.bag. docs/sweeps.md documents every key.

Everything is checked before anything starts; an error names the key (`arms[2].overrides.alpha`)
and what to do. Hyperparameter overrides are checked against the trainer's own table of
parameters, types and ranges (`cemsac_trainer --print-defaults ALGO PROFILE`), so a bad value
is refused here with the trainer's wording instead of failing every run of its arm.
"""

import copy
import difflib
import math
import os
import re
import subprocess

import yaml

from cemsac_analysis import runs as _runs
from cemsac_analysis import tasks as _tasks

PROFILES = ('paper', 'reference_code')
# the profile of an arm that names none: the trainer's default (kDefaultProfile in
# include/cemsac/algo/config.hpp; test_spec checks that the two agree)
DEFAULT_PROFILE = 'reference_code'
CONTACT_FORCES = ('benchmark', 'computed')

# keys a spec sets at its top level (or train.launch sets from its arguments): not overrides
RUN_KEYS = {'seed': 'seeds', 'budget': 'budget', 'threads': 'threads',
            'env_timeout': 'env_timeout', 'algo': 'arms[].algo', 'profile': 'arms[].profile',
            'env': 'tasks', 'num_envs': 'env_slots'}
# keys that may differ between a stored run and the spec: they change no result
OPERATIONAL_KEYS = ('env_timeout',)

# Parameters added after runs were already recorded, with the value that a bag without the key
# was made with: a spec that asks for that value accepts such a bag (gemm_backend: openblas,
# precision: fp32 continue a sweep recorded before the GEMM backends existed); any other value
# is a different run and is refused as usual.
# budget_rule: per algorithm, cemsac_analysis.runs.LEGACY_VALUES says which.
LEGACY_VALUES = dict(_runs.LEGACY_VALUES, gemm_backend='openblas')

TOP_KEYS = ('name', 'description', 'tasks', 'algorithms', 'profiles', 'arms', 'seeds', 'budget',
            'threads', 'env_slots', 'env_timeout', 'contact_forces', 'overrides', 'slurm')
ARM_KEYS = ('name', 'algo', 'profile', 'config', 'overrides', 'tasks', 'priority')
SLURM_KEYS = ('partition', 'time', 'cpus_per_task', 'mem', 'max_parallel', 'signal_seconds',
              'extra_args', 'job_name')

ARM_NAME = re.compile(r'^[A-Za-z0-9][A-Za-z0-9_.+-]*$')


class SpecError(Exception):
    """A spec that cannot run. str() names the file, the key, the problem and the fix."""


def _near(word, choices):
    m = difflib.get_close_matches(str(word), list(choices), n=1)
    return ' (did you mean %r?)' % m[0] if m else ''


# ------------------------------------------------------------------ the trainer's parameters

class Param:
    """One trainer parameter from --print-defaults: kind, default, range, doc."""

    def __init__(self, key, kind, default, lo=None, hi=None, choices=None, doc='',
                 range_text=''):
        self.key, self.kind, self.default = key, kind, default
        self.lo, self.hi, self.choices, self.doc, self.range_text = lo, hi, choices, doc, range_text

    def _fail(self, where, value, why=None):
        text = yaml.safe_dump(value, default_flow_style=True).strip()
        if text.endswith('...'):
            text = text[:-3].strip()
        raise SpecError("%s: parameter '%s' = %s is not allowed: it must be %s (%s)"
                        % (where, self.key, text, why or self.range_text, self.doc))

    def check(self, where, value):
        """The value as the trainer will read it, or SpecError."""
        orig = value
        if self.kind == 'real':
            if isinstance(value, bool):
                self._fail(where, value, 'a number')
            if isinstance(value, str):
                try:
                    value = float(value)
                except ValueError:
                    self._fail(where, value, 'a number')
            if not isinstance(value, (int, float)):
                self._fail(where, value, 'a number')
            value = float(value)
            if not (self.lo <= value <= self.hi) or math.isnan(value):
                self._fail(where, orig)
            return value
        if self.kind == 'integer':
            if isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                self._fail(where, value, 'an integer')
            if not self.lo <= value <= self.hi:
                self._fail(where, orig)
            return value
        if self.kind == 'flag':
            if not isinstance(value, bool):
                self._fail(where, value, 'true or false')
            return value
        if self.kind == 'choice':
            if value not in self.choices:
                self._fail(where, value, 'one of ' + ', '.join(self.choices))
            return value
        # int list
        if (not isinstance(value, list) or not value
                or any(isinstance(x, bool) or not isinstance(x, int) for x in value)
                or any(not self.lo <= x <= self.hi for x in value)):
            self._fail(where, value)
        return list(value)

    def parse_stored(self, text):
        """A RunConfig value (text) as a typed value; None if it does not parse."""
        try:
            if self.kind == 'real':
                return float(text)
            if self.kind == 'integer':
                return int(text)
            if self.kind == 'flag':
                return {'true': True, 'false': False}[text]
            if self.kind == 'choice':
                return text
            return [int(x) for x in text.strip('[]').replace(',', ' ').split()]
        except (ValueError, KeyError):
            return None


def _number(text):
    return float(text)


def parse_defaults(text):
    """{key: Param} from `cemsac_trainer --print-defaults` output (doc comment, then key: value)."""
    params = {}
    doc_line = None
    for line in text.splitlines():
        if line.startswith('#'):
            doc_line = line[1:].strip()
            continue
        if ':' not in line or doc_line is None:
            continue
        key, raw = line.split(':', 1)
        key, raw = key.strip(), raw.strip()
        m = re.match(r'^(.*) \(([^()]*)\)$', doc_line)
        doc, rng = (m.group(1), m.group(2)) if m else (doc_line, '')
        value = yaml.safe_load(raw)
        if rng == 'true | false':
            p = Param(key, 'flag', value, doc=doc, range_text='true or false')
        elif rng.startswith('sizes in ['):
            lo, hi = (int(x) for x in rng[len('sizes in ['):-1].split(','))
            p = Param(key, 'list', value, lo, hi, doc=doc, range_text='a list of ' + rng)
        elif rng.startswith('['):
            lo, hi = (x.strip() for x in rng[1:-1].split(','))
            is_real = (raw.startswith('"') or '.' in raw or 'e' in raw or 'inf' in raw)
            if is_real:
                p = Param(key, 'real', float(value), _number(lo), _number(hi), doc=doc,
                          range_text=rng)
            else:
                p = Param(key, 'integer', int(value), int(lo), int(hi), doc=doc,
                          range_text=rng)
        else:
            choices = [c.strip() for c in rng.split('|')]
            p = Param(key, 'choice', value, choices=choices, doc=doc,
                      range_text='one of ' + ', '.join(choices))
        params[key] = p
        doc_line = None
    return params


_DEFAULTS_CACHE = {}
_ALGORITHMS_CACHE = []


def _trainer_executable():
    """The cemsac_trainer binary of the sourced workspace (rosrun's lookup, without its cost)."""
    try:
        from catkin.find_in_workspaces import find_in_workspaces
        found = find_in_workspaces(['libexec'], 'cemsac_ros', 'cemsac_trainer',
                                   first_matching_workspace_only=True)
        if found:
            return found[0]
    except ImportError:
        pass
    raise SpecError('cannot find the cemsac_trainer executable: build the workspace '
                    '(scripts/build.sh) and source devel/setup.bash (scripts/env.sh)')


def algorithms():
    """The trainer's algorithms, in its order: `cemsac_trainer --list-algorithms`, whose registry
    (include/cemsac/algo/algorithm.hpp) is the only list of them."""
    if not _ALGORITHMS_CACHE:
        try:
            out = subprocess.run([_trainer_executable(), '--list-algorithms'],
                                 capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise SpecError('cannot run `rosrun cemsac_ros cemsac_trainer --list-algorithms` (%s): '
                            'build the workspace and source devel/setup.bash' % e)
        names = out.stdout.split()
        if out.returncode != 0 or not names:
            raise SpecError('`rosrun cemsac_ros cemsac_trainer --list-algorithms` failed: %s'
                            % (out.stderr or out.stdout).strip())
        _ALGORITHMS_CACHE.extend(names)
    return tuple(_ALGORITHMS_CACHE)


def trainer_defaults(algo, profile):
    """{key: Param} of the trainer's compiled defaults for algo and profile."""
    key = (algo, profile)
    if key not in _DEFAULTS_CACHE:
        try:
            out = subprocess.run([_trainer_executable(), '--print-defaults', algo, profile],
                                 capture_output=True, text=True, timeout=60)
        except (OSError, subprocess.TimeoutExpired) as e:
            raise SpecError('cannot run `rosrun cemsac_ros cemsac_trainer --print-defaults %s %s` '
                            '(%s): build the workspace and source devel/setup.bash'
                            % (algo, profile, e))
        if out.returncode != 0 or not out.stdout.strip():
            raise SpecError('`rosrun cemsac_ros cemsac_trainer --print-defaults %s %s` failed: %s'
                            % (algo, profile, (out.stderr or out.stdout).strip()))
        params = parse_defaults(out.stdout)
        if 'alpha' not in params or 'budget' not in params:
            raise SpecError('unexpected output of cemsac_trainer --print-defaults %s %s'
                            % (algo, profile))
        _DEFAULTS_CACHE[key] = params
    return _DEFAULTS_CACHE[key]


def package_dir():
    """The cemsac_ros package folder (its config/tasks/ holds the per-task trainer overrides)."""
    try:
        import rospkg
        return rospkg.RosPack().get_path('cemsac_ros')
    except Exception as e:
        raise SpecError('cannot find the cemsac_ros package (%s): source devel/setup.bash' % e)


def builtin_tasks():
    """The env server's task ids (its registry, `env_server --list-tasks`): the one list."""
    try:
        return _tasks.builtin_tasks()
    except _tasks.TaskListError as e:
        raise SpecError(str(e))


def resolve_task(where, text, base):
    """(env_id, env:= argument) of a task given as a built-in id or a task file (a path ending
    in .yaml/.yml, relative to `base`: the spec's folder, or the current one on a command line)."""
    if _tasks.is_task_file(text):
        path = os.path.normpath(text if os.path.isabs(text) else os.path.join(base, text))
        try:
            return _tasks.task_file_id(path), path
        except ValueError as e:
            raise SpecError('%s: %s' % (where, e))
    tasks = builtin_tasks()
    if text not in tasks:
        raise SpecError('%s: unknown task %r%s; valid: %s, or a task file (*.yaml, docs/task_files.md)'
                        % (where, text, _near(text, tasks), ', '.join(tasks)))
    return text, text


def task_overrides(env_id):
    """config/tasks/ENV.yaml, as train.launch loads it after the algorithm's file; a task file's
    task has none (train.launch loads nothing for it)."""
    if env_id not in builtin_tasks():
        return {}
    path = os.path.join(package_dir(), 'config', 'tasks', env_id + '.yaml')
    data = load_yaml(path, 'the per-task overrides') or {}
    if not isinstance(data, dict):
        raise SpecError('%s: not a mapping of parameters' % path)
    return data


def check_overrides(where, algo, profile, overrides):
    """Validate a mapping of hyperparameter overrides; returns it with typed values."""
    if not isinstance(overrides, dict):
        raise SpecError('%s: must be a mapping of trainer parameters (key: value), not %s'
                        % (where, type(overrides).__name__))
    params = trainer_defaults(algo, profile)
    out = {}
    for key, value in overrides.items():
        key = str(key)
        if key in RUN_KEYS:
            raise SpecError('%s.%s: `%s` is set by the spec\'s `%s`, not in overrides'
                            % (where, key, key, RUN_KEYS[key]))
        if key not in params:
            raise SpecError('%s.%s: unknown trainer parameter%s (the list: `rosrun cemsac_ros '
                            'cemsac_trainer --print-defaults %s %s`)'
                            % (where, key, _near(key, params), algo, profile))
        out[key] = params[key].check('%s.%s' % (where, key), value)
    return out


def resolved_config(algo, profile, env_id, overrides, seed, budget, threads, env_timeout):
    """The configuration the trainer will run with, as {key: typed value}: the compiled defaults
    (= config/ALGO_PROFILE.yaml), the per-task overrides (config/tasks/ENV.yaml), the overrides,
    then train.launch's arguments."""
    params = trainer_defaults(algo, profile)
    cfg = {k: copy.deepcopy(p.default) for k, p in params.items()}
    for key, value in task_overrides(env_id).items():
        if key in params:
            cfg[key] = params[key].check('config/tasks/%s.yaml: %s' % (env_id, key), value)
    cfg.update(overrides)
    cfg['seed'] = seed
    if budget is not None:
        cfg['budget'] = budget
    cfg['threads'] = threads
    cfg['env_timeout'] = float(env_timeout)
    if algo == 'cem_sac' and cfg.get('population', 0) % 2:
        raise SpecError("parameter 'population' = %d must be even for cem_sac (N/2 CEM samples "
                        "and N/2 trained clones)" % cfg['population'])
    return cfg


def config_differences(run, stored):
    """Where a stored run (a bagstate.RunState) differs from the run the spec asks for.

    run: a manifest entry (dict). Returns a list of 'key: the bag has X, the spec asks for Y'.
    """
    diffs = []
    for key, want, have in (('env_id', run['env'], stored.env_id),
                            ('algo', run['algo'], stored.algo),
                            ('profile', run['profile'], stored.profile)):
        if want != have:
            diffs.append('%s: the bag has %s, the spec asks for %s' % (key, have, want))
    if stored.config.get('env_slots') not in (None, str(run['env_slots'])):
        diffs.append('env_slots: the bag has %s, the spec asks for %s'
                     % (stored.config.get('env_slots'), run['env_slots']))
    if stored.contact_forces and run.get('contact_forces') \
            and stored.contact_forces != run['contact_forces']:
        diffs.append('contact_forces: the bag has %s, the spec asks for %s'
                     % (stored.contact_forces, run['contact_forces']))
    params = trainer_defaults(run['algo'], run['profile'])
    for key, want in sorted(run['expected'].items()):
        if key in OPERATIONAL_KEYS:
            continue
        text = stored.config.get(key, _runs.legacy_value(key, run['algo'], LEGACY_VALUES))
        if text is None:
            diffs.append('%s: the bag has no such parameter, the spec asks for %s' % (key, want))
            continue
        have = params[key].parse_stored(text) if key in params else text
        if have != want:
            diffs.append('%s: the bag has %s, the spec asks for %s' % (key, text, _show(want)))
    return diffs


def _show(v):
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    return str(v)


# ------------------------------------------------------------------ the spec

class DuplicateKeyError(yaml.YAMLError):
    """A YAML mapping that gives one key twice (yaml.safe_load keeps the last silently)."""

    def __init__(self, key, line, first_line):
        yaml.YAMLError.__init__(self, 'line %d: the key %r is given twice (first on line %d)'
                                % (line, key, first_line))
        self.key, self.line, self.first_line = key, line, first_line


class UniqueKeyLoader(yaml.SafeLoader):
    """yaml.SafeLoader that refuses a mapping with a duplicate key (budget: 3000, then
    budget: 4000), naming the key and both lines, instead of keeping the last value."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == 'tag:yaml.org,2002:merge':
                    continue   # `<<: *anchor`: keys given here override the merged ones
                key = self.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:   # an unhashable key: the base class reports it
                    continue
                if first is not None:
                    raise DuplicateKeyError(key, key_node.start_mark.line + 1, first)
                seen[key] = key_node.start_mark.line + 1
        return yaml.SafeLoader.construct_mapping(self, node, deep)


def safe_load(stream):
    """yaml.safe_load, refusing duplicate keys (DuplicateKeyError, a yaml.YAMLError)."""
    return yaml.load(stream, Loader=UniqueKeyLoader)


def load_yaml(path, what):
    """The YAML file at path (duplicate keys refused); SpecError names `what` and the path."""
    try:
        with open(path) as f:
            return safe_load(f)
    except OSError as e:
        raise SpecError('cannot read %s %s: %s' % (what, path, e.strerror))
    except DuplicateKeyError as e:
        raise SpecError('%s %s: line %d: the key %r is given twice (first on line %d), and YAML '
                        'would silently keep the last value; keep one of the two lines'
                        % (what, path, e.line, e.key, e.first_line))
    except yaml.YAMLError as e:
        raise SpecError('%s %s is not valid YAML: %s' % (what, path, e))


def _unknown(where, data, allowed):
    for key in data:
        if key not in allowed:
            raise SpecError('%s%s: unknown key%s; allowed: %s'
                            % (where, key, _near(key, allowed), ', '.join(allowed)))


def _positive_int(where, value, lo=1, hi=None):
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int) or value < lo or (hi and value > hi):
        raise SpecError('%s: must be an integer >= %d%s, not %r'
                        % (where, lo, ' and <= %d' % hi if hi else '', value))
    return value


def _str_list(where, value, allowed=None):
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value:
        raise SpecError('%s: must be a non-empty list' % where)
    for i, v in enumerate(value):
        if not isinstance(v, str):
            raise SpecError('%s[%d]: must be a string, not %r' % (where, i, v))
        if allowed and v not in allowed:
            raise SpecError('%s[%d]: unknown value %r%s; valid: %s'
                            % (where, i, v, _near(v, allowed), ', '.join(allowed)))
    if len(set(value)) != len(value):
        raise SpecError('%s: lists a value twice' % where)
    return list(value)


class Spec:
    """A validated sweep spec. runs() is the cross product, in a fixed order."""

    def __init__(self, path, data):
        self.path = os.path.abspath(path)
        self.base = os.path.dirname(self.path)
        self.data = data
        self._validate()

    @classmethod
    def load(cls, path):
        data = load_yaml(path, 'the sweep spec')
        if not isinstance(data, dict):
            raise SpecError('%s: a sweep spec is a YAML mapping (tasks:, algorithms:, seeds:, '
                            '...); see docs/sweeps.md' % path)
        try:
            return cls(path, data)
        except SpecError as e:
            raise SpecError('%s: %s' % (path, e))

    def _file_overrides(self, where, value):
        """An override mapping given inline or as the path of a YAML file (relative to the spec)."""
        if isinstance(value, str):
            path = value if os.path.isabs(value) else os.path.join(self.base, value)
            data = load_yaml(path, '%s: the override file' % where)
            return data if data is not None else {}, path
        return value, None

    def _validate(self):
        d = self.data
        _unknown('', d, TOP_KEYS)
        for key in ('tasks', 'seeds'):
            if key not in d:
                raise SpecError('%s: missing (see docs/sweeps.md)' % key)
        self.name = str(d.get('name') or os.path.splitext(os.path.basename(self.path))[0])
        # each task as (env_id, env:= argument): a built-in id, or a task file relative to the spec
        written = _str_list('tasks', d['tasks'])
        resolved = [resolve_task('tasks[%d]' % i, t, self.base) for i, t in enumerate(written)]
        self.tasks = [env for env, _ in resolved]
        if len(set(self.tasks)) != len(self.tasks):
            raise SpecError('tasks: two entries name the same task id (%s)' % ', '.join(self.tasks))
        self.task_args = dict(resolved)
        seeds = d['seeds']
        if isinstance(seeds, list):
            if not seeds:
                raise SpecError('seeds: an empty list; give a count or a list of seeds')
            self.seeds = [_positive_int('seeds[%d]' % i, s, lo=0) for i, s in enumerate(seeds)]
            if len(set(self.seeds)) != len(self.seeds):
                raise SpecError('seeds: lists a seed twice')
        else:
            self.seeds = list(range(_positive_int('seeds (a count, or a list of seeds)', seeds)))
        self.budget = None
        if d.get('budget') is not None:
            self.budget = _positive_int('budget', d['budget'], hi=1 << 40)
        self.threads = _positive_int('threads', d.get('threads', 1), hi=8)
        self.env_slots = _positive_int('env_slots', d.get('env_slots', 5), hi=256)
        env_timeout = d.get('env_timeout', 60)
        if isinstance(env_timeout, bool) or not isinstance(env_timeout, (int, float)) \
                or not 0 <= env_timeout <= 86400:
            raise SpecError('env_timeout: must be seconds in [0, 86400], not %r' % env_timeout)
        self.env_timeout = float(env_timeout)
        self.contact_forces = d.get('contact_forces', 'benchmark')
        if self.contact_forces not in CONTACT_FORCES:
            raise SpecError('contact_forces: must be one of %s, not %r'
                            % (', '.join(CONTACT_FORCES), self.contact_forces))

        # per-algorithm overrides
        per_algo = d.get('overrides') or {}
        if not isinstance(per_algo, dict):
            raise SpecError('overrides: must map an algorithm to a mapping of trainer parameters '
                            'or to the path of a YAML file of them')
        self.algo_overrides = {}
        for algo, value in per_algo.items():
            if algo not in algorithms():
                raise SpecError('overrides.%s: not an algorithm%s; valid: %s'
                                % (algo, _near(algo, algorithms()), ', '.join(algorithms())))
            self.algo_overrides[algo] = self._file_overrides('overrides.%s' % algo, value)[0]
            # checked here too, so that an override of an algorithm no arm uses is not ignored
            check_overrides('overrides.%s' % algo, algo, DEFAULT_PROFILE,
                            self.algo_overrides[algo])

        # arms
        self.arms = []
        if 'algorithms' in d:
            algos = _str_list('algorithms', d['algorithms'], algorithms())
            profiles = _str_list('profiles', d.get('profiles', [DEFAULT_PROFILE]), PROFILES)
            for algo in algos:
                for profile in profiles:
                    self.arms.append(self._arm('algorithms', {'algo': algo, 'profile': profile}))
        elif 'profiles' in d:
            raise SpecError('profiles: given without algorithms (profiles x algorithms makes the '
                            'shorthand arms; explicit arms name their own profile)')
        arms = d.get('arms') or []
        if not isinstance(arms, list):
            raise SpecError('arms: must be a list of arms (name, algo, profile, config, '
                            'overrides, tasks)')
        for i, arm in enumerate(arms):
            if not isinstance(arm, dict):
                raise SpecError('arms[%d]: must be a mapping (algo:, profile:, name:, ...)' % i)
            self.arms.append(self._arm('arms[%d]' % i, arm))
        if not self.arms:
            raise SpecError('no arms: give `algorithms:` (and `profiles:`) or `arms:`')
        names = {}
        for arm in self.arms:
            if arm['name'] in names:
                raise SpecError('%s: the arm name %r is used twice (also by %s); give the arms '
                                'distinct `name:`s' % (arm['where'], arm['name'],
                                                       names[arm['name']]))
            names[arm['name']] = arm['where']

        self.slurm = self._slurm(d.get('slurm') or {})
        # resolve every run's configuration now: errors surface before anything starts
        self._runs = self._expand()

    def _arm(self, where, arm):
        _unknown(where + '.', arm, ARM_KEYS)
        if 'algo' not in arm:
            raise SpecError('%s.algo: missing; one of %s' % (where, ', '.join(algorithms())))
        algo = arm['algo']
        if algo not in algorithms():
            raise SpecError('%s.algo: unknown algorithm %r%s; valid: %s'
                            % (where, algo, _near(algo, algorithms()), ', '.join(algorithms())))
        profile = arm.get('profile', DEFAULT_PROFILE)
        if profile not in PROFILES:
            raise SpecError('%s.profile: unknown profile %r%s; valid: %s'
                            % (where, profile, _near(profile, PROFILES), ', '.join(PROFILES)))
        name = str(arm.get('name') or '%s_%s' % (algo, profile))
        if not ARM_NAME.match(name):
            raise SpecError('%s.name: %r is not usable as a folder name (letters, digits, '
                            '_ . + -)' % (where, name))
        overrides = {}
        overrides.update(check_overrides('overrides.%s' % algo, algo, profile,
                                         self.algo_overrides.get(algo, {})))
        if arm.get('config') is not None:
            if not isinstance(arm['config'], str):
                raise SpecError('%s.config: must be the path of a YAML file of trainer '
                                'parameters' % where)
            data, path = self._file_overrides(where + '.config', arm['config'])
            overrides.update(check_overrides('%s.config (%s)' % (where, path), algo, profile,
                                             data))
        if arm.get('overrides') is not None:
            data, _ = self._file_overrides(where + '.overrides', arm['overrides'])
            overrides.update(check_overrides(where + '.overrides', algo, profile, data))
        tasks = self.tasks
        if arm.get('tasks') is not None:
            tasks = [resolve_task('%s.tasks[%d]' % (where, i), t, self.base)[0]
                     for i, t in enumerate(_str_list(where + '.tasks', arm['tasks']))]
        priority = arm.get('priority', 0)
        if isinstance(priority, bool) or not isinstance(priority, int):
            raise SpecError('%s.priority: must be an integer (lower runs first; default 0), got %r'
                            % (where, priority))
        return {'name': name, 'algo': algo, 'profile': profile, 'overrides': overrides,
                'tasks': tasks, 'priority': priority, 'where': '%s (arm %s)' % (where, name)}

    def _slurm(self, s):
        if not isinstance(s, dict):
            raise SpecError('slurm: must be a mapping (partition, time, cpus_per_task, mem, '
                            'max_parallel, signal_seconds, extra_args)')
        _unknown('slurm.', s, SLURM_KEYS)
        out = {
            'partition': s.get('partition'),
            'time': s.get('time'),
            'cpus_per_task': _positive_int('slurm.cpus_per_task',
                                           s.get('cpus_per_task', self.threads + 1), hi=1024),
            'mem': s.get('mem'),
            'max_parallel': _positive_int('slurm.max_parallel', s.get('max_parallel', 100)),
            'signal_seconds': _positive_int('slurm.signal_seconds', s.get('signal_seconds', 300),
                                            hi=65535),
            'extra_args': s.get('extra_args', []),
            'job_name': str(s.get('job_name') or 'sweep_' + self.name),
        }
        for key in ('partition', 'time', 'mem'):
            v = out[key]
            if v is not None and not isinstance(v, (str, int)):
                raise SpecError('slurm.%s: must be a string (as sbatch --%s takes it)' % (key, key))
            out[key] = None if v is None else str(v)
        if out['time'] is not None and not re.match(r'^(\d+-)?\d+(:\d+){0,2}$|^\d+-\d+$',
                                                   out['time']):
            raise SpecError('slurm.time: %r is not a Slurm time (MINUTES, HH:MM:SS, '
                            'D-HH:MM:SS)' % out['time'])
        extra = out['extra_args']
        if isinstance(extra, str):
            extra = extra.split()
        if not isinstance(extra, list) or not all(isinstance(x, str) for x in extra):
            raise SpecError('slurm.extra_args: must be a list of sbatch arguments')
        for x in extra:
            if x.split('=')[0] in ('--array', '-a', '--output', '-o', '--signal', '--requeue',
                                   '--no-requeue'):
                raise SpecError('slurm.extra_args: %s is set by the sweep tool itself' % x)
        out['extra_args'] = extra
        return out

    def _expand(self):
        runs = []
        for env in self.tasks:
            for arm in self.arms:
                if env not in arm['tasks']:
                    continue
                for seed in self.seeds:
                    expected = resolved_config(arm['algo'], arm['profile'], env,
                                               arm['overrides'], seed, self.budget, self.threads,
                                               self.env_timeout)
                    rel = os.path.join(env, arm['name'], 's%d' % seed)
                    runs.append({
                        'priority': arm['priority'],
                        'id': rel, 'env': env, 'env_arg': self.task_args[env],
                        'arm': arm['name'], 'algo': arm['algo'],
                        'profile': arm['profile'], 'seed': seed, 'budget': expected['budget'],
                        'threads': self.threads, 'env_slots': self.env_slots,
                        'env_timeout': self.env_timeout, 'contact_forces': self.contact_forces,
                        'overrides': arm['overrides'], 'expected': expected,
                    })
        # tasks in the spec's order, arms in theirs within a task; an arm's `priority:` (lower
        # first, stable) moves its runs ahead of or behind the others': the order the local
        # engine starts them in
        runs.sort(key=lambda r: r['priority'])
        for r in runs:
            del r['priority']
        return runs

    def runs(self, out_dir):
        """The runs with their paths under out_dir: a list of manifest entries (dicts)."""
        out_dir = os.path.abspath(out_dir)
        result = []
        for i, r in enumerate(self._runs):
            r = dict(r)
            r['index'] = i
            r['bag'] = os.path.join(out_dir, r['id'] + '.bag')
            result.append(r)
        return result


def single_run(env, algo, profile, seed, budget, threads, env_slots, env_timeout,
               contact_forces, overrides, bag):
    """A manifest entry for one run named on run_one's command line."""
    where = 'run_one'
    env, env_arg = resolve_task('--env', env, os.getcwd())
    if algo not in algorithms():
        raise SpecError('--algo: unknown algorithm %r%s' % (algo, _near(algo, algorithms())))
    if profile not in PROFILES:
        raise SpecError('--profile: unknown profile %r%s' % (profile, _near(profile, PROFILES)))
    overrides = check_overrides(where + ' --config', algo, profile, overrides)
    expected = resolved_config(algo, profile, env, overrides, seed, budget, threads, env_timeout)
    return {'id': os.path.splitext(os.path.basename(bag))[0], 'index': 0, 'env': env, 'env_arg': env_arg,
            'arm': '%s_%s' % (algo, profile), 'algo': algo, 'profile': profile, 'seed': seed,
            'budget': expected['budget'], 'threads': threads, 'env_slots': env_slots,
            'env_timeout': env_timeout, 'contact_forces': contact_forces,
            'overrides': overrides, 'expected': expected, 'bag': os.path.abspath(bag)}
