#!/usr/bin/env python3
"""Prints the criterion medians measured since a start time as a Markdown table, with the
commit, the date and the machine, and the numpy/scipy reference beside the benches it pairs
with (ratio = reference / deckvib).

    python3 scripts/bench_table.py <criterion dir> <start epoch s> <commit> [reference.jsonl]
"""

import json
import os
import platform
import sys
import time


def fmt(ns):
    if ns < 1e3:
        return f"{ns:.0f} ns"
    if ns < 1e6:
        return f"{ns / 1e3:.2f} µs"
    if ns < 1e9:
        return f"{ns / 1e6:.2f} ms"
    return f"{ns / 1e9:.2f} s"


def cpu_model():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def main():
    root, start, commit = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    refs = {}
    if len(sys.argv) > 4 and os.path.exists(sys.argv[4]):
        for line in open(sys.argv[4]):
            r = json.loads(line)
            refs[r["pairs_with"]] = r
    rows = []
    for dirpath, _, files in os.walk(root):
        if os.path.basename(dirpath) != "new" or "estimates.json" not in files:
            continue
        est = os.path.join(dirpath, "estimates.json")
        if os.path.getmtime(est) < start:
            continue
        bench = json.load(open(os.path.join(dirpath, "benchmark.json")))
        median = json.load(open(est))["median"]
        rows.append((bench["full_id"], median["point_estimate"],
                     median["confidence_interval"]["lower_bound"],
                     median["confidence_interval"]["upper_bound"]))
    rows.sort()
    when = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    print(f"commit {commit}, {when}; {cpu_model()}, {os.cpu_count()} cores, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())} at the end")
    print()
    print("| benchmark | median | 95 % interval | numpy/scipy reference | ratio |")
    print("| --- | --- | --- | --- | --- |")
    for name, med, lo, hi in rows:
        ref = refs.get(name)
        ref_cell, ratio = "", ""
        if ref:
            ref_ns = ref["median_s"] * 1e9
            ref_cell = f"{ref['name']}: {fmt(ref_ns)}"
            ratio = f"{ref_ns / med:.1f}×"
        print(f"| `{name}` | {fmt(med)} | {fmt(lo)} – {fmt(hi)} | {ref_cell} | {ratio} |")


if __name__ == "__main__":
    main()
