#!/usr/bin/env python3
"""One markdown row per sim.json: the suite's figures side by side.

    scripts/sim-table.py out/sim-standard-*/sim.json
"""
import json
import sys


def row(path):
    r = json.load(open(path))
    t = r["total"]
    per = t.get("distance_per_collision")
    per = f"{per:.2f}" if per is not None else f"> {t['distance']:.1f} (none)"
    kinds = ", ".join(f"{k} {v}" for k, v in sorted(t["hit_kinds"].items(), key=lambda kv: -kv[1])) or "–"
    causes = ", ".join(f"{k} {v}" for k, v in sorted(t["causes"].items(), key=lambda kv: -kv[1])) or "–"
    ms = lambda v: "–" if v is None else f"{v * 1e3:.0f}"
    lat = r["engine_latency"]
    lat = lat.get("fixed", None) if isinstance(lat, dict) and "fixed" in lat else sorted(lat["drawn"])[len(lat["drawn"]) // 2]
    wall = r.get("wall_seconds", 0.0)
    speed = t["flight_time"] / wall if wall else 0.0
    return (
        f"| {r.get('suite') or '-'} | {r['method']} | {r.get('planner', 'columns')} | {t['rooms']} | {t['distance']:.1f} | {per} | {t['mean_speed']:.2f} "
        f"| {t['collisions']} | {t['collision_free_rooms']} | {t['median_room_distance']:.1f} "
        f"| {t['stopped_share'] * 100:.0f} % / {t['turning_share'] * 100:.0f} % | {t['near_misses']} "
        f"| {ms(t.get('capture_to_command_p50'))} | {lat * 1e3:.0f} | {kinds} | {causes} | {speed:.1f}x |"
    )


print(
    "| suite | method | planner | rooms | metres | metres per collision | mean speed (m/s) | collisions | rooms without | median room (m) "
    "| stopped / turning | near misses | capture to command p50 (ms) | engine ms (median) | what was hit | why | speed (x real time) |"
)
print("|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|---:|---:|---|---|---:|")
for p in sys.argv[1:]:
    print(row(p))
