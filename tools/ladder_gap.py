#!/usr/bin/env python3
"""The gap between the ladder (the ceiling) and full search, object by object, as markdown.

Reads `mpao search --json` and `mpao baseline ladder --json` of the same world and split and
prints, for every object the ladder solves and full search does not, why SeqIK+θ0 fails there:
SeqIK from each of Θ's ten arms at the base where the ladder found its plan (`seqik_at_base`:
first-waypoint stall, mid-path stall, collision, deviation, or feasible when that base is not
one of Θ's cells). Also prints the per-type ceiling beside full search, and any object full
search solves that the ladder misses (a bug by construction, so listed loudly).

    mpao search --world W --split test --json > search.json
    mpao baseline ladder --world W --split test --bases fine --json > ladder.json
    python3 tools/ladder_gap.py search.json ladder.json
"""
import collections
import json
import sys


def main(search_path: str, ladder_path: str) -> None:
    search = json.load(open(search_path))
    ladder = json.load(open(ladder_path))
    found = {o["object"]: o["found"] is not None for o in search["objects"]}
    rows = collections.OrderedDict()
    gap, misses = [], []
    for r in ladder["results"]:
        t = r["articulation"]
        row = rows.setdefault(t, collections.Counter())
        s = found[r["object"]]
        row["objects"] += 1
        row["ladder"] += r["solved"]
        row["search"] += s
        if s and not r["solved"]:
            misses.append(r)
        if r["solved"] and not s:
            gap.append(r)
    print("| type | objects | full search | ladder (ceiling) | full search / ceiling |")
    print("|---|---|---|---|---|")
    for t, row in rows.items():
        share = 100.0 * row["search"] / row["ladder"] if row["ladder"] else float("nan")
        print(f"| {t} | {row['objects']} | {row['search']} | {row['ladder']} | {share:.1f} % |")
    print()
    print("| object | type | base (x, y, height) | grasp | SeqIK from Θ's arms at that base |")
    print("|---|---|---|---|---|")
    for r in gap:
        b = r["base"]
        verdicts = collections.Counter(r["seqik_at_base"])
        said = ", ".join(f"{n} {v.replace('_', ' ')}" for v, n in verdicts.most_common())
        grasp = "turned" if r.get("grasp_turned") else "stated"
        print(f"| {r['object']} | {r['articulation']} | {b['x']:.2f}, {b['y']:.2f}, {b['height']:.2f} | {grasp} | {said} |")
    for r in misses:
        print(f"\nBUG: full search solves {r['object']} and the ladder does not ({r['failure']})")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
