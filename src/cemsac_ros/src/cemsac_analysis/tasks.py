"""The tasks the env server serves, from their one source, and task files.

The built-in task ids live in the env server's task registry (mujoco_env_server's
src/core/task_registry.cpp; one file per task in src/core/tasks/); `env_server --list-tasks`
prints them, and this module reads that list instead of keeping a copy. A task file (*.yaml, docs/task_files.md)
names a task of its own; its id is its `id:` key, or its file name without the extension.
"""
import functools
import os
import subprocess

import yaml


class TaskListError(RuntimeError):
    """The env server's task list cannot be read (an unbuilt workspace)."""


def _server_exe():
    """The env_server executable: $CEMSAC_ENV_SERVER, else catkin_find's first match."""
    exe = os.environ.get('CEMSAC_ENV_SERVER')
    if exe:
        return exe
    try:
        out = subprocess.run(['catkin_find', '--first-only', 'mujoco_env_server', 'env_server'],
                             capture_output=True, text=True, timeout=30).stdout.strip()
    except (OSError, subprocess.TimeoutExpired):
        out = ''
    if not out:
        raise TaskListError('cannot find mujoco_env_server\'s env_server (the task registry): build the '
                            'workspace and source devel/setup.bash')
    return out.splitlines()[0]


@functools.lru_cache(maxsize=None)
def builtin_tasks():
    """The built-in task ids, in the registry's order (the paper's, then the small tasks)."""
    exe = _server_exe()
    try:
        r = subprocess.run([exe, '--list-tasks'], capture_output=True, text=True, timeout=60)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise TaskListError('%s --list-tasks failed: %s' % (exe, e))
    ids = tuple(line.strip() for line in r.stdout.splitlines() if line.strip())
    if r.returncode != 0 or not ids:
        raise TaskListError('%s --list-tasks failed (exit %d): %s' % (exe, r.returncode, r.stderr.strip()))
    return ids


def is_task_file(text):
    """Whether env:= names a task file (a path ending in .yaml or .yml), not a task id."""
    return isinstance(text, str) and text.endswith(('.yaml', '.yml'))


def task_file_id(path):
    """The task id a task file names: its `id:`, else the file name without .yaml/.yml.
    Raises ValueError for a file that is missing or not a YAML mapping (the env server checks
    the rest, naming the key and the line)."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise ValueError('task file %s: %s' % (path, e.strerror or e))
    except yaml.YAMLError as e:
        raise ValueError('task file %s: not valid YAML: %s' % (path, e))
    if not isinstance(data, dict):
        raise ValueError('task file %s: must be a YAML mapping (model:, reward:, ...; docs/task_files.md)' % path)
    task_id = data.get('id')
    if task_id is None:
        return os.path.splitext(os.path.basename(path))[0]
    return str(task_id)
