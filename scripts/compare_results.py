#!/usr/bin/env python3
"""Compares two `semap map` output directories file by file.

Usage: scripts/compare_results.py DIR_A DIR_B
Files must be byte-identical, except: summary.json without its timings and
its config block (its keys follow the setting tables), where a top-level key
only one side has is reported but allowed (a new figure); registration.csv
without its elapsed_ms column; PNG pictures by their pixels (the same image
compressed otherwise is the same picture); and config.ini and .semap-output,
which name the run. Prints IDENTICAL or DIFFERENT with the files that differ; exits 1
when they differ.
"""
import filecmp
import json
import os
import struct
import sys
import zlib


def files(root):
    return sorted(os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs)


def without_column(path, name):
    rows = [line.rstrip("\n").split(",") for line in open(path)]
    col = rows[0].index(name) if rows and name in rows[0] else None
    return [r[:col] + r[col + 1:] if col is not None else r for r in rows]


def png_pixels(path):
    """Header and unfiltered rows of a non-interlaced PNG (as semap writes them)."""
    data = open(path, "rb").read()
    at, header, idat = 8, None, b""
    while at + 12 <= len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind == b"IHDR":
            header = data[at + 8:at + 8 + length]
        elif kind == b"IDAT":
            idat += data[at + 8:at + 8 + length]
        at += 12 + length
    width, height, depth, color = struct.unpack(">IIBB", header[:10])
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[color]
    bpp = max(1, channels * depth // 8)
    stride = (width * channels * depth + 7) // 8
    raw, rows, prev = zlib.decompress(idat), [], bytearray(stride)
    for r in range(height):
        kind, line = raw[r * (stride + 1)], bytearray(raw[r * (stride + 1) + 1:(r + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b, c = prev[i], prev[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return header, rows


def main():
    a, b = sys.argv[1], sys.argv[2]
    differ, notes = [], []
    fa, fb = files(a), files(b)
    differ += [f"only in one: {f}" for f in sorted(set(fa) ^ set(fb))]
    for f in fa:
        if f not in fb or f in ("config.ini", ".semap-output"):
            continue
        pa, pb = os.path.join(a, f), os.path.join(b, f)
        if f == "summary.json":
            ja, jb = json.load(open(pa)), json.load(open(pb))
            for j in (ja, jb):
                for key in ("time_ms", "frames_per_s", "config"):
                    j.pop(key, None)
            for key in sorted(set(ja) ^ set(jb)):
                notes.append(f"summary.json: '{key}' only in {a if key in ja else b}")
            same = all(ja[k] == jb[k] for k in set(ja) & set(jb))
        elif f == "registration.csv":
            same = without_column(pa, "elapsed_ms") == without_column(pb, "elapsed_ms")
        elif f.endswith(".png") and not filecmp.cmp(pa, pb, shallow=False):
            same = png_pixels(pa) == png_pixels(pb)
        else:
            same = filecmp.cmp(pa, pb, shallow=False)
        if not same:
            differ.append(f)
    print(("IDENTICAL" if not differ else "DIFFERENT") + f" {a} {b}" + "".join(f"\n  {d}" for d in differ + notes))
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
