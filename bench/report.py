#!/usr/bin/env python3
"""Formats `dome bench --json` output as the Markdown tables of the README.

  build/dome bench --json > bench.jsonl && /usr/bin/python3 bench/report.py bench.jsonl
"""
import json
import sys
from collections import defaultdict


def main():
    rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
    peak = {r["threads"]: r["peak_gflops"] for r in rows if r.get("suite") == "peak"}
    if peak:
        print("Measured fp32 FMA peak: " + ", ".join("%.0f GFLOPS on %d thread%s" % (p, t, "s" if t > 1 else "")
                                                     for t, p in sorted(peak.items())))
        print()
    nets = [r for r in rows if r.get("suite") == "networks"]
    if nets:
        print("| model | batch | threads | images/s | ms/batch | GFLOPS | % of peak |")
        print("|---|---|---|---|---|---|---|")
        for r in nets:
            print("| %s | %d | %d | %.0f | %.3f | %.0f | %.0f%% |" % (r["model"], r["batch"], r["threads"], r["images_per_s"],
                                                               r["ms_per_batch"], r["gflops"], 100 * r["fraction_of_peak"]))
        print()
        by = defaultdict(dict)
        for r in nets:
            by[(r["model"], r["batch"])][r["threads"]] = r["images_per_s"]
        print("| model | batch | 2 threads / 1 thread |")
        print("|---|---|---|")
        for (m, b), t in by.items():
            if 1 in t and 2 in t:
                print("| %s | %d | %.2fx |" % (m, b, t[2] / t[1]))
        print()
    other = [r for r in rows if r.get("suite") not in ("peak", "networks")]
    for suite in sorted({r["suite"] for r in other}):
        sr = [r for r in other if r["suite"] == suite]
        keys = [k for k in sr[0] if k != "suite"]
        print("| " + " | ".join(keys) + " |")
        print("|" + "---|" * len(keys))
        for r in sr:
            print("| " + " | ".join(("%.4g" % r[k]) if isinstance(r.get(k), float) else str(r.get(k, "-")) for k in keys) + " |")
        print()


if __name__ == "__main__":
    main()
