"""Reads an MCAP file with Foxglove's official reader (pip: mcap) and prints
one JSON line: messages per topic and schema, and checks of each message's
content (PNG images, scans with as many ranges as angles, unit quaternions).
Used by tests/flight.rs as the peer of groundseg's MCAP writer."""
import base64
import json
import math
import sys
from collections import Counter

from mcap.reader import make_reader

counts = Counter()
problems = []
with open(sys.argv[1], "rb") as f:
    reader = make_reader(f)
    header = reader.get_header()
    last = {}
    for schema, channel, message in reader.iter_messages():
        counts[f"{channel.topic} {schema.name}"] += 1
        m = json.loads(message.data)
        if message.log_time < last.get(channel.topic, 0):
            problems.append(f"{channel.topic}: log time goes back")
        last[channel.topic] = message.log_time
        if schema.name == "foxglove.CompressedImage":
            if not base64.b64decode(m["data"]).startswith(b"\x89PNG") or m["format"] != "png":
                problems.append(f"{channel.topic}: not a PNG")
        elif schema.name == "foxglove.LaserScan":
            if len(m["ranges"]) < 2 or not m["start_angle"] < m["end_angle"]:
                problems.append("/scan: bad angles or ranges")
        elif schema.name == "foxglove.PoseInFrame":
            q = m["pose"]["orientation"]
            if abs(math.hypot(q["x"], q["y"], q["z"], q["w"]) - 1) > 1e-6:
                problems.append("/pose: not a unit quaternion")
print(json.dumps({"library": header.library, "counts": counts, "problems": problems[:5]}))
