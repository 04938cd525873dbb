#!/usr/bin/env python3
"""FFmpeg's side of the damaged-stream measure (tests/damage.rs).

Applies the damage of fixtures/drone/damage.txt to node-ar-drone's PaVE
recordings, decodes each damaged stream with PyAV (FFmpeg) from its first
IDR on, and writes, per case, the FNV-1a 64 digest of the damaged frames
(frame_number as 4 little-endian bytes, then the payload, for every frame
kept) and, for every picture FFmpeg gives, "frame_number psnr": the PSNR in
dB of its Y, U and V samples against FFmpeg's picture of the undamaged
stream ("inf" when equal). The test decodes the same damaged streams with
openh264 and compares.

    pip install av numpy
    python3 scripts/pyav-damage.py .cache/ar-drone/node_modules/ar-drone/test/fixtures \
        fixtures/drone/damage.txt > fixtures/drone/pyav-damage.txt
"""
import math
import struct
import sys

import av
import numpy as np


def fnv1a(data, h=0xCBF29CE484222325):
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return h


def pave_frames(data):
    at, frames = 0, []
    while at + 64 <= len(data):
        assert data[at:at + 4] == b"PaVE", "no PaVE signature at %d" % at
        header_size, payload_size = struct.unpack_from("<HI", data, at + 6)
        number, = struct.unpack_from("<I", data, at + 20)
        start = at + header_size
        frames.append([number, data[at + 30], bytearray(data[start:start + payload_size])])
        at = start + payload_size
    return frames


def damage(frames, operations):
    by_number = {f[0]: f for f in frames}
    lost = set()
    for op in operations:
        words = op.split()
        name, number, args = words[0], int(words[1]), [int(w) for w in words[2:]]
        payload = by_number[number][2]
        if name == "flip":
            payload[args[0]] ^= 1 << args[1]
        elif name == "cut":
            del payload[args[0]:]
        elif name == "zero":
            payload[args[0]:args[0] + args[1]] = bytes(len(payload[args[0]:args[0] + args[1]]))
        elif name == "lose":
            lost.add(number)
        else:
            raise SystemExit("unknown operation " + name)
    return [f for f in frames if f[0] not in lost]


def decode(frames):
    codec = av.CodecContext.create("h264", "r")
    pictures, started = {}, False
    for number, kind, payload in frames:
        started = started or kind == 1  # 1: IDR
        if not started:
            continue
        try:
            for frame in codec.decode(av.Packet(bytes(payload))):
                pictures[number] = frame.to_ndarray()  # Y, U, V rows of yuv420p
        except av.error.InvalidDataError:
            pass  # FFmpeg gave up on this packet
    return pictures


def psnr(a, b):
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return "inf" if mse == 0 else "%.2f" % (10 * math.log10(255 * 255 / mse))


def main():
    folder, recipe = sys.argv[1], sys.argv[2]
    print("## FFmpeg (PyAV %s) on the damaged recordings of fixtures/drone/damage.txt;" % av.__version__)
    print("## per case: digest of the damaged frames, then \"frame_number psnr\" of each")
    print("## picture against the undamaged stream's; written by scripts/pyav-damage.py")
    clean = {}
    for line in open(recipe):
        if line.startswith("#") or not line.strip():
            continue
        case, recording, rest = line.split(None, 2)
        if recording not in clean:
            clean[recording] = decode(pave_frames(open(folder + "/" + recording, "rb").read()))
        frames = damage(pave_frames(open(folder + "/" + recording, "rb").read()),
                        [op.strip() for op in rest.split(";")])
        h = 0xCBF29CE484222325
        for number, _, payload in frames:
            h = fnv1a(struct.pack("<I", number) + bytes(payload), h)
        print("# %s %016x" % (case, h))
        for number, picture in sorted(decode(frames).items()):
            print(number, psnr(picture, clean[recording][number]))


main()
