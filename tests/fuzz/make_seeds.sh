#!/usr/bin/env bash
# Remakes the checked-in seed corpora (tests/fuzz/corpus/<target>/) from the bundled models in
# tests/data: small heads and subsets of them, and what pcm makes of those. Needs the release tree
# (build/client/pcm) and builds pcm_fuzz_stream_seeds in it. Seeds stay a few KiB each.
set -euo pipefail
cd "$(dirname "$0")/../.."
corpus=tests/fuzz/corpus
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flock /tmp/pcm-build.lock cmake --build build --target pcm pcm_fuzz_stream_seeds -j 2 >/dev/null
pcm=build/client/pcm
mkdir -p "$corpus"/{ply,xyz,off,pcmz,mesh,refine,job_stream,compare_stream}

python3 - "$corpus" "$work" <<'PY'
import struct, sys
corpus, work = sys.argv[1], sys.argv[2]
kitten = [l.split() for l in open('tests/data/kitten.xyz') if l.strip()]
spread = kitten[::17]  # about 300 points over the whole kitten

def write(path, text):
    with open(path, 'w') as f:
        f.write(text)

write(f'{corpus}/xyz/kitten-normals.xyz', ''.join(' '.join(p) + '\n' for p in kitten[:40]))
write(f'{corpus}/xyz/kitten-positions.xyz', ''.join(' '.join(p[:3]) + '\n' for p in kitten[:40]))
write(f'{corpus}/xyz/kitten-commas.csv', ''.join(','.join(p[:3]) + '\r\n' for p in kitten[:20]))
write(f'{work}/dense.xyz', ''.join(' '.join(p) + '\n' for p in spread))

building = open('tests/data/building.ply').read().split('end_header\n', 1)
header = building[0].replace('element vertex 100000', 'element vertex 40') + 'end_header\n'
write(f'{corpus}/ply/building-ascii.ply', header + ''.join(building[1].splitlines(True)[:40]))

def ply_header(fmt, count, properties, comments=()):
    lines = ['ply', f'format {fmt} 1.0', *[f'comment {c}' for c in comments],
             f'element vertex {count}', *[f'property {t} {n}' for t, n in properties], 'end_header']
    return ('\n'.join(lines) + '\n').encode()

pts = [[float(v) for v in p] for p in kitten[:30]]
props = [('float', a) for a in ('x', 'y', 'z', 'nx', 'ny', 'nz')] + [('uchar', 'feature')]
body = b''.join(struct.pack('>6fB', *p, i % 3) for i, p in enumerate(pts))
open(f'{corpus}/ply/kitten-big-endian.ply', 'wb').write(
    ply_header('binary_big_endian', len(pts), props, ['pcm original_points 300']) + body)
geo = b''.join(struct.pack('<3d', 500000 + p[0], 4500000 + p[1], 100 + p[2]) for p in pts)
open(f'{corpus}/ply/georeferenced-double.ply', 'wb').write(
    ply_header('binary_little_endian', len(pts), [('double', a) for a in 'xyz']) + geo)

write(f'{corpus}/off/kitten-points.off',
      f'OFF\n{len(kitten[:40])} 0 0\n' + ''.join(' '.join(p[:3]) + '\n' for p in kitten[:40]))
write(f'{corpus}/off/kitten-normals.noff',
      f'NOFF\n{len(kitten[:30])} 0 0\n' + ''.join(' '.join(p) + '\n' for p in kitten[:30]))

# A patch of fandisk: its first faces, the vertices they use renumbered.
lines = [l for l in open('tests/data/fandisk.off').read().splitlines()[1:] if l.strip()]
nv, nf, _ = map(int, lines[0].split())
vertices, faces = lines[1:1 + nv], [list(map(int, l.split()[1:4])) for l in lines[1 + nv:1 + nv + 40]]
used = sorted({v for f in faces for v in f})
index = {v: i for i, v in enumerate(used)}
off = f'OFF\n{len(used)} {len(faces)} 0\n' + ''.join(vertices[v] + '\n' for v in used)
off += ''.join('3 ' + ' '.join(str(index[v]) for v in f) + '\n' for f in faces)
write(f'{corpus}/mesh/fandisk-patch.off', off)
write(f'{work}/mesh.off', off)
ply = (f'ply\nformat ascii 1.0\nelement vertex {len(used)}\nproperty float x\nproperty float y\n'
       f'property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\n'
       'end_header\n' + ''.join(vertices[v] + '\n' for v in used) +
       ''.join('3 ' + ' '.join(str(index[v]) for v in f) + '\n' for f in faces))
write(f'{corpus}/mesh/fandisk-patch-ascii.ply', ply)
xyz = [list(map(float, vertices[v].split())) for v in used]
binary = (f'ply\nformat binary_little_endian 1.0\nelement vertex {len(used)}\nproperty float x\n'
          'property float y\nproperty float z\nelement face '
          f'{len(faces)}\nproperty list uchar uint vertex_indices\nend_header\n').encode()
binary += b''.join(struct.pack('<3f', *p) for p in xyz)
binary += b''.join(struct.pack('<B3I', 3, *(index[v] for v in f)) for f in faces)
open(f'{corpus}/mesh/fandisk-patch-binary.ply', 'wb').write(binary)
PY

"$pcm" simplify "$work/dense.xyz" "$work/dense.ply" --rate 1 >/dev/null
"$pcm" simplify "$work/dense.ply" "$work/compact.ply" --rate 0.2 >/dev/null
"$pcm" simplify "$work/dense.ply" "$work/compact.pcmz" --rate 0.2 >/dev/null
"$pcm" encode "$work/dense.ply" "$corpus/pcmz/dense.pcmz" >/dev/null
cp "$work/compact.pcmz" "$corpus/pcmz/compact.pcmz"
cp "$work/compact.ply" "$corpus/ply/compact.ply"
cp "$work/compact.ply" "$corpus/refine/compact.ply"
cp "$work/compact.pcmz" "$corpus/refine/compact.pcmz"
build/tests/fuzz/pcm_fuzz_stream_seeds "$corpus" "$work/dense.ply" "$work/compact.ply" \
  "$work/compact.pcmz" "$work/mesh.off"
du -sh "$corpus"/*
