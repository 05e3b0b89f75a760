"""Collects one materialised folder per fixture (from the course test's /tmp copies) into
.device/fixtures/EX/NAME, with its extra check arguments in .device/fixtures.txt."""
import os, shutil, tomllib, re, sys
root = os.path.abspath(os.path.join(os.path.dirname(__file__), '../..'))
src = '/tmp/shader-kata-fixtures'
dst = os.path.join(root, '.device/fixtures')
shutil.rmtree(dst, ignore_errors=True)
lines = []
seen = {}
for d in sorted(os.listdir(src)):
    for ex in sorted(e for e in os.listdir(os.path.join(root, 'tests/fixtures')) if os.path.isdir(os.path.join(root, 'tests/fixtures', e))):
        for name in os.listdir(os.path.join(root, 'tests/fixtures', ex)):
            if re.fullmatch(re.escape(f'{ex}-{name}') + r'-\d+-\d+', d):
                seen[(ex, name)] = d
missing = []
for ex in sorted(e for e in os.listdir(os.path.join(root, 'tests/fixtures')) if os.path.isdir(os.path.join(root, 'tests/fixtures', e))):
    for name in sorted(os.listdir(os.path.join(root, 'tests/fixtures', ex))):
        t = os.path.join(root, 'tests/fixtures', ex, name, 'fixture.toml')
        if not os.path.exists(t):
            continue
        if (ex, name) not in seen:
            missing.append(f'{ex}/{name}')
            continue
        shutil.copytree(os.path.join(src, seen[(ex, name)]), os.path.join(dst, ex, name))
        args = tomllib.load(open(t, 'rb')).get('args', [])
        lines.append(' '.join([ex, name] + args))
open(os.path.join(root, '.device/fixtures.txt'), 'w').write('\n'.join(lines) + '\n')
print(len(lines), 'fixtures;', 'missing:', missing)
