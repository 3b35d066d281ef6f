#!/usr/bin/python3
"""Top-down orthographic picture of semantic maps, side by side, as a PNG.

Each panel is a `semap map` output (map.pcd + classes.txt, with cloud.pcd in
grey underneath) or a `semap synth` sequence (gt_labels.pcd + gt_classes.txt,
background in grey). Points are seen from above (world z up, the highest
point of a pixel wins); a class has the same colour in every panel. Needs
only numpy (Debian: /usr/bin/python3 with python3-numpy).

    /usr/bin/python3 scripts/render_map.py --out scripts/sample-map.png \
        "ground truth=data/sample" "hysteresis=out/gt" "posts=out/posts"
"""
import argparse
import os
import struct
import sys
import zlib

import numpy as np

# semap's palette (lib/semap/io/palette.cpp), RGB.
PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207),
           (174, 199, 232), (255, 187, 120), (152, 223, 138), (255, 152, 150), (197, 176, 213),
           (196, 156, 148), (247, 182, 210), (199, 199, 199), (219, 219, 141), (158, 218, 229)]

# 5x7 capitals, digits and a little punctuation, one string of 7 rows each.
FONT = {
    'A': "01110100011000111111100011000110001", 'B': "11110100011000111110100011000111110",
    'C': "01110100011000010000100001000101110", 'D': "11110100011000110001100011000111110",
    'E': "11111100001000011110100001000011111", 'F': "11111100001000011110100001000010000",
    'G': "01110100011000010111100011000101111", 'H': "10001100011000111111100011000110001",
    'I': "01110001000010000100001000010001110", 'J': "00111000100001000010000101001001100",
    'K': "10001100101010011000101001001010001", 'L': "10000100001000010000100001000011111",
    'M': "10001110111010110101100011000110001", 'N': "10001100011100110101100111000110001",
    'O': "01110100011000110001100011000101110", 'P': "11110100011000111110100001000010000",
    'Q': "01110100011000110001101011001001101", 'R': "11110100011000111110101001001010001",
    'S': "01111100001000001110000010000111110", 'T': "11111001000010000100001000010000100",
    'U': "10001100011000110001100011000101110", 'V': "10001100011000110001100010101000100",
    'W': "10001100011000110101101011010101010", 'X': "10001100010101000100010101000110001",
    'Y': "10001100010101000100001000010000100", 'Z': "11111000010001000100010001000011111",
    '0': "01110100011001110101110011000101110", '1': "00100011000010000100001000010001110",
    '2': "01110100010000100010001000100011111", '3': "11111000100010000010000011000101110",
    '4': "00010001100101010010111110001000010", '5': "11111100001111000001000011000101110",
    '6': "00110010001000011110100011000101110", '7': "11111000010001000100010000100001000",
    '8': "01110100011000101110100011000101110", '9': "01110100011000101111000010001001100",
    '.': "00000000000000000000000000110001100", '-': "00000000000000011111000000000000000",
    '(': "00010001000100001000010000010000010", ')': "01000001000001000010000100010001000",
    ',': "00000000000000000000011000010001000", ':': "00000011000110000000011000110000000",
    '=': "00000000001111100000111110000000000", ' ': "0" * 35,
}


def read_pcd(path):
    """Fields of a binary PCD as a numpy structured array."""
    with open(path, 'rb') as f:
        header = {}
        while True:
            line = f.readline()
            if not line:
                raise ValueError(f"{path}: no DATA line")
            words = line.decode('ascii', 'replace').split()
            if not words or words[0].startswith('#'):
                continue
            header[words[0]] = words[1:]
            if words[0] == 'DATA':
                break
        if header['DATA'][0] != 'binary':
            raise ValueError(f"{path}: DATA {header['DATA'][0]}, only binary is read")
        kinds = {('F', '4'): '<f4', ('F', '8'): '<f8', ('U', '4'): '<u4', ('U', '1'): 'u1',
                 ('I', '4'): '<i4', ('U', '2'): '<u2'}
        dtype = np.dtype([(name, kinds[(t, s)], (int(c),) if int(c) > 1 else ())
                          for name, s, t, c in zip(header['FIELDS'], header['SIZE'],
                                                   header['TYPE'], header['COUNT'])])
        n = int(header['POINTS'][0])
        return np.frombuffer(f.read(n * dtype.itemsize), dtype=dtype, count=n)


def read_lines(path):
    with open(path, encoding='utf-8') as f:
        return [line.rstrip('\n') for line in f]


def load_panel(path):
    """(context xyz, labeled xyz, label names per point, dot size [px]) of a map or a sequence."""
    if os.path.exists(os.path.join(path, 'gt_labels.pcd')):
        gt = read_pcd(os.path.join(path, 'gt_labels.pcd'))
        names = read_lines(os.path.join(path, 'gt_classes.txt'))
        xyz = np.stack([gt['x'], gt['y'], gt['z']], 1)
        fg = gt['label'] != 0  # line 0 is the background
        return xyz[~fg], xyz[fg], np.array(names, dtype=object)[gt['label'][fg]], 3  # sparse voxels
    m = read_pcd(os.path.join(path, 'map.pcd'))
    names = read_lines(os.path.join(path, 'classes.txt'))
    cloud = read_pcd(os.path.join(path, 'cloud.pcd'))
    context = np.stack([cloud['x'], cloud['y'], cloud['z']], 1)
    return context, np.stack([m['x'], m['y'], m['z']], 1), np.array(names, dtype=object)[m['label']], 1


def draw_text(img, x, y, text, color, scale=2):
    for ch in text.upper():
        glyph = FONT.get(ch, FONT[' '])
        for i, bit in enumerate(glyph):
            if bit == '1':
                r, c = divmod(i, 5)
                img[y + r * scale:y + (r + 1) * scale, x + c * scale:x + (c + 1) * scale] = color
        x += 6 * scale
    return x


def text_width(text, scale=2):
    return 6 * scale * len(text)


def render(panels, out, pixel_m, z_cut_m):
    loaded = [(title, *load_panel(path)) for title, path in panels]
    # One colour per class name, in order of first appearance (ground truth
    # first); the palette's greys are left to the unlabeled context.
    colours = [c for c in PALETTE if len(set(c)) > 1]
    colour = {}
    for _, _, _, labels, _ in loaded:
        for name in dict.fromkeys(labels.tolist()):
            colour.setdefault(name, colours[len(colour) % len(colours)])
    everything = np.concatenate([np.concatenate([c, p]) for _, c, p, _, _ in loaded])
    lo, hi = everything[:, :2].min(0), everything[:, :2].max(0)
    w, h = (np.ceil((hi - lo) / pixel_m).astype(int) + 1)
    pad, title_h = 10, 26
    legend = [n for n in colour]
    legend_rows = (len(legend) + 3) // 4
    width = len(loaded) * (w + pad) + pad
    height = title_h + h + pad + legend_rows * 22 + pad
    img = np.full((height, width, 3), 255, np.uint8)
    for k, (title, context, points, labels, dot) in enumerate(loaded):
        x0, y0 = pad + k * (w + pad), title_h
        panel = np.full((h, w, 3), 245, np.uint8)
        # Grey context below the ceiling, darker where higher; then the labels.
        context = context[context[:, 2] < z_cut_m]
        for xyz, rgb in ((context, None), (points, labels)):
            order = np.argsort(xyz[:, 2])
            xyz = xyz[order]
            col = ((xyz[:, 0] - lo[0]) / pixel_m).astype(int)
            row = (h - 1 - (xyz[:, 1] - lo[1]) / pixel_m).astype(int)
            if rgb is None:
                shade = np.clip(215 - 60 * xyz[:, 2] / z_cut_m, 120, 215).astype(np.uint8)
                value = np.repeat(shade[:, None], 3, 1)
            else:
                value = np.array([colour[n] for n in rgb[order]], np.uint8).reshape(-1, 3)
            for dr in range(-(dot // 2), dot - dot // 2):
                for dc in range(-(dot // 2), dot - dot // 2):
                    panel[np.clip(row + dr, 0, h - 1), np.clip(col + dc, 0, w - 1)] = value
        img[y0:y0 + h, x0:x0 + w] = panel
        draw_text(img, x0 + (w - text_width(title)) // 2, 6, title, (0, 0, 0))
    for i, name in enumerate(legend):
        r, c = divmod(i, 4)
        x = pad + c * (width - 2 * pad) // 4
        y = title_h + h + pad + r * 22
        img[y:y + 14, x:x + 14] = colour[name]
        draw_text(img, x + 20, y, name, (0, 0, 0))
    write_png(out, img)


def write_png(path, img):
    h, w, _ = img.shape
    raw = b''.join(b'\x00' + img[r].tobytes() for r in range(h))

    def chunk(kind, data):
        return struct.pack('>I', len(data)) + kind + data + struct.pack('>I', zlib.crc32(kind + data))

    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)) +
                chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('panels', nargs='+', metavar='TITLE=DIR',
                        help='a semap map output or a semap synth sequence, with its title')
    parser.add_argument('--out', required=True, help='PNG to write')
    parser.add_argument('--pixel', type=float, default=0.02, help='pixel size [m] (default 0.02)')
    parser.add_argument('--z-cut', type=float, default=2.2,
                        help='grey context above this height [m] is left out, so the ceiling does not hide the room')
    args = parser.parse_args()
    panels = []
    for p in args.panels:
        if '=' not in p:
            parser.error(f"panel '{p}' is not TITLE=DIR")
        panels.append(tuple(p.split('=', 1)))
    try:
        render(panels, args.out, args.pixel, args.z_cut)
    except (OSError, ValueError, KeyError) as e:
        print(f"render_map.py: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
