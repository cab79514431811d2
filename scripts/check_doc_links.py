#!/usr/bin/python3
"""Checks the documentation's cross-references: every relative Markdown link (and its #anchor,
as GitHub makes them from headings) resolves to a file in the repository, and every plain-text
reference of the form `docs/X.md, "Section"` names a heading of that page. Fenced code blocks
are skipped. Exits 1 naming each broken one.

  python3 scripts/check_doc_links.py            # README.md, docs/*.md, docs/results/*/README.md
  python3 scripts/check_doc_links.py FILE.md ...
"""
import glob, os, re, sys
args = [os.path.relpath(os.path.abspath(a), os.path.join(os.path.dirname(os.path.realpath(__file__)), '..'))
        for a in sys.argv[1:]]
os.chdir(os.path.join(os.path.dirname(os.path.realpath(__file__)), '..'))
root = '.'
files = args or ['README.md'] + sorted(glob.glob('docs/*.md')) + sorted(glob.glob('docs/results/*/README.md'))
def slug(h):
    h = h.strip().lower()
    h = re.sub(r'[^\w\- ]', '', h)  # GitHub: drop punctuation but keep word chars, hyphens, spaces
    return h.replace(' ', '-')
def headings(path):
    out = set(); inside = False
    for line in open(path, encoding='utf-8'):
        if line.startswith('```'): inside = not inside; continue
        if not inside and re.match(r'#{1,6} ', line):
            out.add(slug(line.lstrip('#').strip()))
    return out
def titles(path):
    out = set(); inside = False
    for line in open(path, encoding='utf-8'):
        if line.startswith('```'): inside = not inside; continue
        if not inside and re.match(r'#{1,6} ', line):
            out.add(line.lstrip('#').strip().strip('`'))
    return out
bad = 0; n = 0
for f in files:
    text = open(f, encoding='utf-8').read()
    # drop fenced code blocks
    body = re.sub(r'```.*?```', '', text, flags=re.S)
    base = os.path.dirname(f)
    for m in re.finditer(r'!?\[[^\]]*\]\(([^)\s]+)\)', body):
        target = m.group(1)
        if re.match(r'[a-z]+://', target) or target.startswith('mailto:'): continue
        n += 1
        path, _, anchor = target.partition('#')
        full = os.path.normpath(os.path.join(base, path)) if path else f
        if not os.path.exists(full):
            print(f'{f}: missing {target}'); bad += 1; continue
        if anchor:
            if not full.endswith('.md') or anchor not in headings(full):
                print(f'{f}: no anchor {target}'); bad += 1
    # plain-text references: docs/foo.md, "Section" (and docs/results/x/README.md)
    for m in re.finditer(r'((?:docs/)?[\w./-]+\.md),? "([^"]+)"', body):
        ref, sec = m.group(1), ' '.join(m.group(2).split())
        cands = [os.path.join(root, ref), os.path.join(base, ref)]
        full = next((c for c in cands if os.path.exists(c)), None)
        n += 1
        if not full:
            print(f'{f}: missing file in text reference {ref}'); bad += 1; continue
        if not any(t == sec or t.startswith(sec + ' (') for t in titles(full)):
            print(f'{f}: no section "{sec}" in {ref}'); bad += 1
print(f'{n} links/references checked, {bad} broken'); sys.exit(1 if bad else 0)
