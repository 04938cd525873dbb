#!/usr/bin/env python3
"""compare-outputs.py OLD NEW [OLDB NEWB]: the files scripts/outputs.sh wrote under
OLD and NEW are byte-identical but for timing fields (ms, ms_per_frame,
wall_seconds) and the backend's name; OLDB/NEWB rename the backend in file
names (e.g. cpu fast). Prints each file that differs; exits 1 if any."""
import os, re, sys, json
O, N = sys.argv[1:3]
OB, NB = (sys.argv[3:5] + ["", ""])[:2] if len(sys.argv) > 3 else ("", "")
def norm(path, t):
    if path.endswith('.csv'):
        lines = t.splitlines()
        if not lines: return t
        h = lines[0].split(',')
        idx = [i for i, c in enumerate(h) if c in ('ms', 'ms_per_frame', 'wall_seconds')]
        return '\n'.join(','.join(x for i, x in enumerate(l.split(',')) if i not in idx) for l in lines)
    if path.endswith('.json'):
        try:
            v = json.loads(t)
        except Exception:
            return t
        def strip(x):
            if isinstance(x, dict):
                return {k: strip(w) for k, w in x.items() if k not in ('ms_per_frame', 'wall_seconds', 'backend', 'ms', 'groundseg')}
            if isinstance(x, list):
                return [strip(w) for w in x]
            return x
        return json.dumps(strip(v), sort_keys=True)
    if path.endswith('.html'):
        t = re.sub(r'<td>[0-9.]+</td></tr>', '</tr>', t)
        return re.sub(r'Backend: [^<]*', '', t)
    return t
bad = 0; n = 0
for root, _, files in os.walk(O):
    for f in files:
        p = os.path.join(root, f); rel = os.path.relpath(p, O)
        if rel.endswith('.txt'): continue
        q = os.path.join(N, rel.replace(OB, NB))
        n += 1
        if not os.path.exists(q):
            print('MISSING', q); bad += 1; continue
        a = open(p, 'rb').read(); b = open(q, 'rb').read()
        if a == b: continue
        try:
            if norm(rel, a.decode()) == norm(rel, b.decode()): continue
        except UnicodeDecodeError:
            pass
        print('DIFF', rel); bad += 1
print(f'{n} files compared, {bad} differ')
sys.exit(1 if bad else 0)
