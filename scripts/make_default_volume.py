#!/usr/bin/env python3
"""Builds assets/volumes/cthead_128x128x113.nrrd, the volume of voltex's built-in default scene.

Source: ../shared/data/CThead_256x256x113_int16be.raw.gz (UNC CThead, see
third_party_notes/data.md). Each axial slice is averaged 2x2 (256x256 -> 128x128), z is kept,
so voxels become isotropic (relative spacing 1:1:2 -> 2:2:2). z is reversed so that +z points
to the top of the head (the source's slice 1 is the skull top). Values are unchanged otherwise
(0..3272, CT numbers offset by about +1024; the default scene applies rescale -1024).
Written as NRRD, int16 little endian, gzip encoding.

Usage: scripts/make_default_volume.py [SHARED_DATA_DIR] [OUT]
"""
import array
import gzip
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
data_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "..", "..", "shared", "data")
out = sys.argv[2] if len(sys.argv) > 2 else os.path.join(here, "..", "assets", "volumes", "cthead_128x128x113.nrrd")

NX, NY, NZ = 256, 256, 113
raw = gzip.open(os.path.join(data_dir, "CThead_256x256x113_int16be.raw.gz")).read()
assert len(raw) == NX * NY * NZ * 2, len(raw)
v = array.array("h", raw)
if sys.byteorder == "little":
    v.byteswap()  # source is big-endian

MX, MY = NX // 2, NY // 2
dst = array.array("h", bytes(2 * MX * MY * NZ))
for z in range(NZ):
    src_z = NZ - 1 - z
    base = src_z * NX * NY
    for y in range(MY):
        r0 = base + (2 * y) * NX
        r1 = r0 + NX
        o = (z * MY + y) * MX
        for x in range(MX):
            s = v[r0 + 2 * x] + v[r0 + 2 * x + 1] + v[r1 + 2 * x] + v[r1 + 2 * x + 1]
            dst[o + x] = (s + 2) // 4
if sys.byteorder == "big":
    dst.byteswap()

header = (
    "NRRD0004\n"
    "# voltex default volume: UNC CThead, 2x2 in-plane average, z reversed (top of head at +z)\n"
    "# Source: University of North Carolina / North Carolina Memorial Hospital (see CThead.info)\n"
    "type: int16\n"
    "dimension: 3\n"
    f"sizes: {MX} {MY} {NZ}\n"
    "spacings: 2 2 2\n"
    "endian: little\n"
    "encoding: gzip\n"
    "\n"
)
tmp = out + ".tmp"
with open(tmp, "wb") as f:
    f.write(header.encode("ascii"))
    f.write(gzip.compress(dst.tobytes(), compresslevel=9, mtime=0))
os.replace(tmp, out)
print(out, os.path.getsize(out), "bytes")
