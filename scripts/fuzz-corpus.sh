#!/usr/bin/env bash
# Seed corpus of the libFuzzer targets (tests/fuzz/): one folder per target
# under CORPUS_DIR (default build-fuzz/corpus), filled from data/sample, from
# ../shared/data when present (real sequences; read there, never copied into
# the repository), from small outputs of a `semap map` run of data/sample and
# from a few hand-written files. Also writes libFuzzer dictionaries to
# CORPUS_DIR/../dict. Seeds are capped at 64 KB (text files by whole lines).
#   scripts/fuzz-corpus.sh [CORPUS_DIR] [SEMAP_BINARY]
set -euo pipefail
cd "$(dirname "$0")/.."
corpus=${1:-build-fuzz/corpus}
semap=${2:-build-fuzz/apps/semap}
dict=$(dirname "$corpus")/dict
shared=../shared/data
max_bytes=65536

rm -rf "$corpus" "$dict"
mkdir -p "$corpus" "$dict"
n=0
# seed TARGET FILE [NAME]: copies FILE (its first lines up to 64 KB) as a seed.
seed() {
  local target=$1 file=$2 name=${3:-$(echo "${2#../}" | tr '/' '_')}
  [ -f "$file" ] || return 0
  mkdir -p "$corpus/$target"
  if [ "$(stat -c %s "$file")" -le $max_bytes ]; then
    cp "$file" "$corpus/$target/$name"
  else
    # Whole lines only; a binary cloud this large is left out.
    grep -Iq . "$file" || return 0
    head -c $max_bytes "$file" | sed '$d' > "$corpus/$target/$name"
  fi
  n=$((n + 1))
}
# seed_text TARGET NAME TEXT: a hand-written seed.
seed_text() {
  mkdir -p "$corpus/$1"
  printf '%b' "$3" > "$corpus/$1/$2"
  n=$((n + 1))
}

for f in data/presets/*.ini; do seed preset "$f"; done
# Images: a binary PGM by hand, and tiny PNGs (8-bit gray, 16-bit gray, RGB).
seed_text image tiny.pgm 'P5\n# seed\n2 2\n255\n\x01\x02\x03\x04'
python3 - "$corpus/image" <<'EOF'
import struct, sys, zlib
def png(width, height, depth, color, row):
    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data) & 0xffffffff)
    raw = b''.join(b'\0' + row for _ in range(height))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, depth, color, 0, 0, 0)) +
            chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))
out = sys.argv[1]
open(out + '/gray8.png', 'wb').write(png(3, 2, 8, 0, bytes([1, 2, 3])))
open(out + '/gray16.png', 'wb').write(png(3, 2, 16, 0, bytes([0, 1, 0, 2, 3, 4])))
open(out + '/rgb8.png', 'wb').write(png(2, 2, 8, 2, bytes([1, 2, 3, 4, 5, 6])))
EOF
n=$((n + 3))
for f in data/labels/*.txt; do seed network_classes "$f"; done

sequences=(data/sample)
for d in "$shared"/*/; do [ -d "$d" ] && sequences+=("${d%/}"); done
for s in "${sequences[@]}"; do
  seed list_file "$s/rgb.txt"
  seed list_file "$s/depth.txt"
  seed trajectory "$s/groundtruth.txt"
  seed camera "$s/camera.yaml"
  seed labels "$s/labels.csv"
  seed detections "$s/detections.csv"
  seed classes "$s/gt_classes.txt"
  # 7-Scenes pose files and a Redwood trajectory.log (two frames) from the
  # first poses of the ground truth, as 4x4 camera-to-world matrices.
  if [ -f "$s/groundtruth.txt" ]; then
    mkdir -p "$corpus/seven_scenes" "$corpus/redwood"
    python3 - "$s/groundtruth.txt" "$corpus" "$(echo "${s#../}" | tr '/' '_')" <<'EOF'
import sys
src, corpus, name = sys.argv[1:]
poses = [l.split() for l in open(src) if l.strip() and not l.startswith('#')][:3]
def matrix(t, q):
    x, y, z, w = q
    r = [[1 - 2*(y*y + z*z), 2*(x*y - z*w), 2*(x*z + y*w)],
         [2*(x*y + z*w), 1 - 2*(x*x + z*z), 2*(y*z - x*w)],
         [2*(x*z - y*w), 2*(y*z + x*w), 1 - 2*(x*x + y*y)]]
    rows = [r[i] + [t[i]] for i in range(3)] + [[0, 0, 0, 1]]
    return ''.join(' '.join('%.9g' % v for v in row) + '\n' for row in rows)
mats = [matrix([float(v) for v in p[1:4]], [float(v) for v in p[4:8]]) for p in poses]
for i, m in enumerate(mats):
    open('%s/seven_scenes/%s_%d' % (corpus, name, i), 'w').write(m)
open('%s/redwood/%s' % (corpus, name), 'w').write(
    ''.join('%d %d %d\n%s' % (i, i, i + 1, m) for i, m in enumerate(mats[:2])))
EOF
    n=$((n + 4))
  fi
done

# Small outputs of a map run: coarse voxels keep the clouds under 64 KB.
out=$(mktemp -d "${TMPDIR:-/tmp}/semap-fuzz-corpus.XXXXXX")
trap 'rm -rf "$out"' EXIT
if [ -x "$semap" ]; then
  ASAN_OPTIONS=detect_leaks=0 "$semap" map data/sample --out "$out/h" --poses groundtruth --voxel 0.2 -q > /dev/null
  ASAN_OPTIONS=detect_leaks=0 "$semap" map data/sample --out "$out/p" --method posts --poses groundtruth \
    --voxel 0.2 -q > /dev/null
  for run in h p; do
    seed config "$out/$run/config.ini" "$run.config.ini"
    seed trajectory "$out/$run/poses.txt" "$run.poses.txt"
    seed posts_csv "$out/$run/posts.csv" "$run.posts.csv"
    seed beam_ends_csv "$out/$run/beam_ends.csv" "$run.beam_ends.csv"
    seed classes "$out/$run/classes.txt" "$run.classes.txt"
    for f in "$out/$run"/*.pcd "$out/$run"/labels/*.pcd; do seed pcd "$f" "$run.$(basename "$f")"; done
    for f in "$out/$run"/*.ply "$out/$run"/labels/*.ply; do seed ply "$f" "$run.$(basename "$f")"; done
  done
else
  echo "fuzz-corpus: $semap not built; no map-run seeds" >&2
fi

# Hand-written: the forms the samples lack.
seed_text list_file comments '# comment\n\n1.0 rgb/1.png\n  1.5\trgb/2.png\r\n'
seed_text trajectory csv '1.0,0,0,0,0,0,0,1\n# c\n2.0 1 2 3 0 0 0.7071068 0.7071068\n'
seed_text camera yaml '%YAML:1.0\n---\nfx: 525 # f\nfy: 525\ncx: 319.5\ncy: 239.5\nwidth: 640\nheight: 480\ndepth_scale: 1000\n'
seed_text labels quoted 'timestamp,"a, b",c\n1.0,0.5,0.5\n2.0,1e-3,"0.25"\n'
seed_text detections topk 'timestamp,label,score,x_min,y_min,x_max,y_max,label2,score2\n1.0,chair,0.9,1,2,30,40,sofa,0.1\n1.0,desk,0.5,0,0,640,480,,\n'
seed_text config keys 'method = posts\nposes = groundtruth\nkeep = a,b\nth1 = 0.5\nth2 = 0.3\nbeams = 3\ninfluence = gaussian\nscore-weight = true\n'
seed_text pcd ascii 'VERSION 0.7\nFIELDS x y z rgb label\nSIZE 4 4 4 4 4\nTYPE F F F U U\nCOUNT 1 1 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n1 2 3 16711680 1\n4 5 6 255 2\n'
seed_text pcd binary 'VERSION 0.7\nFIELDS x y z normal\nSIZE 4 4 4 2\nTYPE F F F I\nCOUNT 1 1 1 3\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA binary\n\0\0\x80?\0\0\0@\0\0@@\1\0\2\0\3\0'
seed_text ply ascii 'ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nproperty uint label\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n1 2 3 255 0 0 1\n4 5 6 0 255 0 2\n'
seed_text ply binary 'ply\r\nformat binary_little_endian 1.0\r\ncomment x\r\nelement vertex 1\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\nproperty short label\r\nend_header\r\n\0\0\0\0\0\0\xf0?\0\0\0\0\0\0\0@\0\0\0\0\0\0\x08@\7\0'

# Dictionaries: the keywords of the formats.
printf '"VERSION"\n"FIELDS"\n"SIZE"\n"TYPE"\n"COUNT"\n"WIDTH"\n"HEIGHT"\n"VIEWPOINT"\n"POINTS"\n"DATA"\n"ascii"\n"binary"\n"rgb"\n"label"\n' > "$dict/pcd.dict"
printf '"ply"\n"format"\n"ascii"\n"binary_little_endian"\n"element"\n"vertex"\n"face"\n"property"\n"list"\n"end_header"\n"float"\n"double"\n"uchar"\n"int"\n"uint"\n"short"\n"red"\n"label"\n' > "$dict/ply.dict"
printf '"fx:"\n"fy:"\n"cx:"\n"cy:"\n"width:"\n"height:"\n"depth_scale:"\n"%%YAML"\n"---"\n' > "$dict/camera.dict"
echo "fuzz-corpus: $n seeds in $corpus ($(ls "$corpus" | wc -l) targets), dictionaries in $dict"
