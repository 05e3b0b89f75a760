"""Diffs two folders of harness JSON reports (lavapipe here, NVIDIA there) by name: the
report's pass, score and max score, and per check its verdict, score and diagnosis."""
import json, os, sys

def load(folder):
    out = {}
    for f in sorted(os.listdir(folder)):
        if f.endswith('.json'):
            try:
                data = json.load(open(os.path.join(folder, f)))
            except Exception as e:
                data = {'error': str(e)}
            # `check --format json` prints one report or a list of them.
            out[f[:-5]] = data[0] if isinstance(data, list) and data else data
    return out

def checks(r):
    return {c['name']: (c['verdict'], c['score'], c.get('diagnosis')) for c in r.get('checks', [])}

lav, nv = load(sys.argv[1]), load(sys.argv[2])
same = differ = missing = 0
for name in sorted(lav):
    if name.startswith('warmup'):
        continue
    a, b = lav[name], nv.get(name)
    if b is None:
        missing += 1
        print(f'MISSING {name}')
        continue
    d = []
    for k in ('passed', 'score', 'max_score'):
        if a.get(k) != b.get(k):
            d.append(f'{k}: lavapipe {a.get(k)} nvidia {b.get(k)}')
    ca, cb = checks(a), checks(b)
    for c in sorted(set(ca) | set(cb)):
        if ca.get(c) != cb.get(c):
            d.append(f'{c}: lavapipe {ca.get(c)} nvidia {cb.get(c)}')
    if d:
        differ += 1
        print(f'DIFF {name}')
        for line in d:
            print('   ', line)
        for c in b.get('checks', []):
            if c['name'] in {x.split(':')[0] for x in d} or (c['name'] and any(x.startswith(c['name']) for x in d)):
                print('    nvidia message:', c.get('message', '')[:400])
    else:
        same += 1
adapters = {json.dumps(r.get('adapter')) for r in nv.values() if isinstance(r, dict) and r.get('adapter')}
print(f'{same} reports identical in verdicts, scores and diagnoses; {differ} differ; {missing} missing')
print('nvidia adapters:', *adapters, sep='\n  ')
