#!/usr/bin/env python3
"""An independent decoder's planes for tests/drone.rs.

Decodes the H.264 payloads of node-ar-drone's PaVE recordings (pave.bin,
pave-68.bin) with PyAV (FFmpeg), from the first IDR on, and writes for each
picture "frame_number y u v": the FNV-1a 64 digests of its Y, U and V
planes, cropped to the display size and packed without padding. The test
decodes the same payloads with openh264 and must find the same digests.

    pip install av
    python3 scripts/pyav-planes.py .cache/ar-drone/node_modules/ar-drone/test/fixtures \
        > fixtures/drone/pyav-planes.txt
"""
import struct
import sys

import av


def fnv1a(data):
    h = 0xCBF29CE484222325
    for b in data:
        h = ((h ^ b) * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


def pave_frames(data):
    at = 0
    while at + 64 <= len(data):
        assert data[at:at + 4] == b"PaVE", "no PaVE signature at %d" % at
        header_size, payload_size = struct.unpack_from("<HI", data, at + 6)
        frame_number, = struct.unpack_from("<I", data, at + 20)
        frame_type = data[at + 30]
        start = at + header_size
        yield frame_number, frame_type, data[start:start + payload_size]
        at = start + payload_size


def plane(frame, index, width, height):
    p = frame.planes[index]
    raw = bytes(p)
    return b"".join(raw[r * p.line_size:r * p.line_size + width] for r in range(height))


def digests(path):
    codec = av.CodecContext.create("h264", "r")
    started = False
    for number, kind, payload in pave_frames(open(path, "rb").read()):
        started = started or kind == 1  # 1: IDR
        if not started:
            continue
        for frame in codec.decode(av.Packet(payload)):
            w, h = frame.width, frame.height
            assert (w, h) == (640, 360), (w, h)
            ys = plane(frame, 0, w, h)
            us = plane(frame, 1, (w + 1) // 2, (h + 1) // 2)
            vs = plane(frame, 2, (w + 1) // 2, (h + 1) // 2)
            print(number, fnv1a(ys), fnv1a(us), fnv1a(vs))


def main():
    folder = sys.argv[1]
    print("## FNV-1a 64 of the Y, U, V planes of every picture PyAV %s (FFmpeg) decodes" % av.__version__)
    print("## from the first IDR on; written by scripts/pyav-planes.py")
    for name in ("pave.bin", "pave-68.bin"):
        print("# " + name)
        digests(folder + "/" + name)


main()
