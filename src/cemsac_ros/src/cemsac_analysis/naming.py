"""Names, order and colours of the algorithms, tasks and profiles, shared by every tool.

The order of algorithms is the paper's (Table III, Fig. 2): CEM-SAC, CEM-TD3, SAC, CEM. The
colours are fixed per algorithm so that every panel and every figure uses the same ones.
"""

import functools

from cemsac_analysis import tasks as _tasks

# algo id (RunConfig.algo) -> display name, in the paper's column order
ALGORITHMS = (
    ('cem_sac', 'CEM-SAC'),
    ('cem_td3', 'CEM-TD3'),
    ('sac', 'SAC'),
    ('cem', 'CEM'),
)
ALGO_NAMES = dict(ALGORITHMS)
ALGO_ORDER = [a for a, _ in ALGORITHMS]

# the method the baselines are tested against
REFERENCE_ALGO = 'cem_sac'

# one colour per algorithm (matplotlib's tableau palette); unknown algorithms get the rest
ALGO_COLOURS = {
    'cem_sac': '#d62728',  # red
    'cem_td3': '#1f77b4',  # blue
    'sac': '#2ca02c',      # green
    'cem': '#ff7f0e',      # orange
}
_SPARE_COLOURS = ('#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf')


# the task order: the env server's registry (the paper's order, Table III, then the small test
# tasks), read from its one source by cemsac_analysis.tasks; task files after them
@functools.lru_cache(maxsize=None)
def task_order():
    """The built-in task ids in the registry's order; () where the workspace is not built (then
    every task sorts alphabetically)."""
    try:
        return _tasks.builtin_tasks()
    except _tasks.TaskListError:
        return ()


# profiles not shown in labels unless an algorithm has several profiles: the paper's own (and
# the names of bags from before profiles). Not the trainer's default profile (reference_code):
# a column of the published code's configuration always says so, so that a table mixing
# profiles never has two unlabelled columns of different profiles.
UNLABELLED_PROFILES = ('paper', 'default', '')

# a line style per profile, so that two profiles of one algorithm differ in more than the label
PROFILE_LINESTYLES = {'paper': '-', 'default': '-', '': '-', 'reference_code': '--'}
_SPARE_LINESTYLES = ('-.', ':')


def algo_name(algo):
    """Display name of an algorithm id ('cem_sac' -> 'CEM-SAC'); unknown ids as they are."""
    return ALGO_NAMES.get(algo, algo)


def algo_sort_key(algo):
    """Paper order first, then unknown algorithms alphabetically."""
    if algo in ALGO_ORDER:
        return (0, ALGO_ORDER.index(algo), '')
    return (1, 0, algo)


def task_sort_key(env_id):
    """Paper order first, then other tasks (task files) alphabetically."""
    order = task_order()
    if env_id in order:
        return (0, order.index(env_id), '')
    return (1, 0, env_id)


def profile_sort_key(profile):
    """Default profiles first, then the others alphabetically."""
    return (0 if profile in UNLABELLED_PROFILES else 1, profile)


def group_sort_key(algo, profile):
    """Order of (algo, profile) columns and curves."""
    return (algo_sort_key(algo), profile_sort_key(profile))


def algo_colour(algo):
    """The fixed colour of an algorithm; unknown algorithms get a stable spare colour."""
    if algo in ALGO_COLOURS:
        return ALGO_COLOURS[algo]
    return _SPARE_COLOURS[sum(algo.encode()) % len(_SPARE_COLOURS)]


def profile_linestyle(profile):
    if profile in PROFILE_LINESTYLES:
        return PROFILE_LINESTYLES[profile]
    return _SPARE_LINESTYLES[sum(profile.encode()) % len(_SPARE_LINESTYLES)]


def group_label(algo, profile, show_profile):
    """'CEM-SAC', or 'CEM-SAC (reference_code)' when the profile must be shown."""
    name = algo_name(algo)
    if show_profile:
        return '%s (%s)' % (name, profile or 'no profile')
    return name


def profiles_to_show(pairs):
    """The (algo, profile) pairs whose labels must name the profile.

    A profile is shown when it is not a default profile, or when the same algorithm appears
    with several profiles (then every one of them is named, so that no label is ambiguous).
    """
    pairs = set(pairs)
    by_algo = {}
    for algo, profile in pairs:
        by_algo.setdefault(algo, set()).add(profile)
    return {(a, p) for a, p in pairs if p not in UNLABELLED_PROFILES or len(by_algo[a]) > 1}


# colours of the further variants (sweep arms) of one algorithm, when it has more than its two
# profiles in one figure: line styles alone would repeat
_VARIANT_COLOURS = ('#9467bd', '#8c564b', '#e377c2', '#7f7f7f', '#bcbd22', '#17becf',
                    '#1f77b4', '#2ca02c', '#ff7f0e')


def variant_style(algo, variant, variants):
    """(colour, line style) of one line: the algorithm's colour and the profile's style, unless
    the algorithm has more than two variants (a sweep's arms) in the figure; then the default
    variant keeps the algorithm's colour and the others get distinct colours, in label order."""
    if len(set(variants)) <= 2:
        return algo_colour(algo), profile_linestyle(variant)
    ordered = sorted(set(variants), key=profile_sort_key)
    i = ordered.index(variant)
    if i == 0:
        return algo_colour(algo), '-'
    return _VARIANT_COLOURS[(i - 1) % len(_VARIANT_COLOURS)], ('-', '--', '-.', ':')[
        (i - 1) // len(_VARIANT_COLOURS) % 4]
