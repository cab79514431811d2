"""The manifests of a sweep folder: DIR/manifest.json (every run of the spec run into DIR, for
`sweep status`, the analysis tools and people), DIR/slurm/manifest-STAMP.json (the runs of one
job array) and DIR/local/manifest-STAMP-PID.json (the runs of one local engine, while it runs).

Paths inside the sweep folder are stored relative to it (a bag as `ENV/ARM/sSEED.bag`), and
`root` says where the sweep folder is relative to the manifest's own folder (`.` or `..`), so
that a sweep folder that was copied or moved reads its own files, not the original's. Manifests
written before (absolute bag paths) are mapped when read: a sweep run's bag path ends in its id
(ENV/ARM/sSEED) + `.bag`, and that tail is taken inside the folder the manifest is in now.
"""

import json
import os
import tempfile

MANIFEST = 'manifest.json'


def write_json_atomic(path, data):
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        json.dump(data, f, indent=1, sort_keys=True)
        f.write('\n')
    os.replace(tmp, path)


def _inside(path, folder):
    path, folder = os.path.normpath(path), os.path.normpath(folder)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def write(path, out_dir, fields, runs):
    """Write a manifest at path for runs (manifest entries with absolute bag paths) of the sweep
    folder out_dir; fields: the other top-level keys (name, spec, created, ...)."""
    folder = os.path.dirname(os.path.abspath(path))
    doc = dict(fields)
    doc['root'] = os.path.relpath(os.path.abspath(out_dir), folder)
    entries = []
    for run in runs:
        entry = dict(run)
        if _inside(entry['bag'], out_dir):
            entry['bag'] = os.path.relpath(entry['bag'], out_dir)
        entries.append(entry)
    doc['runs'] = entries
    write_json_atomic(path, doc)


def sweep_dir_of(path, doc):
    """The sweep folder a manifest at path belongs to."""
    folder = os.path.dirname(os.path.abspath(path))
    if isinstance(doc.get('root'), str):
        return os.path.normpath(os.path.join(folder, doc['root']))
    # written before `root`: DIR/manifest.json, or DIR/slurm/manifest-STAMP.json
    if os.path.basename(folder) == 'slurm' and os.path.basename(path).startswith('manifest-'):
        return os.path.dirname(folder)
    return folder


def resolve_bag(run, out_dir, legacy=False):
    """The absolute path of a manifest entry's bag in the sweep folder out_dir (as it is now);
    legacy: the manifest was written before relative paths."""
    bag = run['bag']
    if not os.path.isabs(bag):
        return os.path.normpath(os.path.join(out_dir, bag))
    if not legacy:
        return bag   # outside the sweep folder
    rid = str(run.get('id', ''))
    # an absolute path from a manifest written before relative paths: the sweep run's tail
    # ENV/ARM/sSEED.bag inside the folder as it is now (the folder may have been moved)
    tail = rid + '.bag'
    if rid.count('/') == 2 and not _inside(bag, out_dir) and \
            os.path.normpath(bag).endswith(os.sep + tail):
        return os.path.join(out_dir, tail)
    return bag


def load(path):
    """A manifest with every entry's bag as an absolute path in the folder as it is now, and
    `dir` the sweep folder. Raises OSError or ValueError (the caller says what to do)."""
    with open(path) as f:
        doc = json.load(f)
    if not isinstance(doc, dict) or not isinstance(doc.get('runs', []), list):
        raise ValueError('not a sweep manifest (no list of runs)')
    out_dir = sweep_dir_of(path, doc)
    legacy = 'root' not in doc
    runs = []
    for run in doc.get('runs', []):
        if not isinstance(run, dict) or not isinstance(run.get('bag'), str):
            raise ValueError('a run entry without a bag path')
        run = dict(run)
        run['bag'] = resolve_bag(run, out_dir, legacy)
        runs.append(run)
    doc['runs'] = runs
    doc['dir'] = out_dir
    return doc


def resolve_in(out_dir, path):
    """A path stored in a file of the sweep folder out_dir (relative to it, or absolute from an
    older version: then mapped into DIR/slurm/ when it lay in another folder's slurm/)."""
    if not os.path.isabs(path):
        return os.path.normpath(os.path.join(out_dir, path))
    if not _inside(path, out_dir) and os.path.basename(os.path.dirname(path)) == 'slurm':
        return os.path.join(out_dir, 'slurm', os.path.basename(path))
    return path


def _existing_ancestor(path):
    path = os.path.abspath(path)
    while not os.path.lexists(path) and os.path.dirname(path) != path:
        path = os.path.dirname(path)
    return path


def folder_problem(path, what, fix, create=True):
    """None when path is a folder this process can write in (created if `create`), else one
    line: `what` (the option that named it), what is wrong with path, and `fix`."""
    if os.path.lexists(path) and not os.path.isdir(path):
        return '%s: %s is a file, not a folder; %s' % (what, path, fix)
    above = _existing_ancestor(path)
    if not os.path.isdir(above):
        return '%s: %s cannot be a folder, %s is a file; %s' % (what, path, above, fix)
    if not create:
        return None
    try:
        os.makedirs(path, exist_ok=True)
    except OSError as e:
        return '%s: cannot create the folder %s (%s); %s' % (what, path, e.strerror or e, fix)
    try:
        fd, probe = tempfile.mkstemp(prefix='.write-test-', dir=path)
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        return '%s: cannot write in %s (%s); %s' % (what, path, e.strerror or e, fix)
    return None
