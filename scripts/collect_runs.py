#!/usr/bin/python3
"""Copy the finished runs of sweep folders into a results folder (DIR/ENV/ARM/sSEED.bag) and
add their manifest entries to its manifest.json, so that the analysis tools label them by arm;
each run's trainer log (ENV/ARM/sSEED.run/run.log) comes along as DIR/ENV/ARM/sSEED.log.
usage: scripts/collect_runs.py DEST SRC[:FILTER[,FILTER...]] ...   (FILTER: ENV/ARM or ENV/ARM/sSEED)"""
import json, os, re, shutil, subprocess, sys

dest = sys.argv[1]
mpath = os.path.join(dest, 'manifest.json')
man = json.load(open(mpath)) if os.path.exists(mpath) else {'name': os.path.basename(dest), 'runs': []}
# bag paths relative to DEST (docs/sweeps.md: a sweep folder's paths are relative to it)
for r in man['runs']:
    r['bag'] = os.sep.join(os.path.normpath(r['bag']).split(os.sep)[-3:])
man['root'] = '.'
have = {r['bag'] for r in man['runs']}
for src in sys.argv[2:]:
    src, _, filt = src.partition(':')
    keep = set(filt.split(',')) if filt else None
    sm = json.load(open(os.path.join(src, 'manifest.json')))
    for r in sm['runs']:
        tail = os.sep.join(os.path.normpath(r['bag']).split(os.sep)[-3:])
        if keep is not None and os.path.dirname(tail) not in keep and tail[:-4] not in keep:
            continue
        bag = os.path.join(src, tail)
        if not os.path.exists(bag):
            continue
        rc = subprocess.call(['rosrun', 'cemsac_ros', 'run_outcome', bag], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
        if rc != 0:
            print('skip (not finished): %s' % bag)
            continue
        out = os.path.join(dest, tail)
        if os.path.exists(out) and open(out, 'rb').read() != open(bag, 'rb').read():
            print('skip (another run is already there): %s' % out)
            continue
        os.makedirs(os.path.dirname(out), exist_ok=True)
        shutil.copy2(bag, out)
        # the trainer's log beside it (scripts/run_costs.py reads its updates and hours from it),
        # without the terminal's colour codes
        log = bag[:-4] + '.run/run.log'
        if os.path.exists(log):
            with open(log, errors='replace') as f:
                text = re.sub(r'\x1b\[[0-9;]*m|\x1b\]2;[^\x07\n]*\x07?', '', f.read())
            with open(out[:-4] + '.log', 'w') as f:
                f.write(text)
        if tail not in have:
            r = dict(r)
            r['bag'] = tail
            man['runs'].append(r)
            have.add(tail)
        print('copied %s' % tail)
json.dump(man, open(mpath, 'w'), indent=1, sort_keys=True)
