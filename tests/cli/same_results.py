#!/usr/bin/env python3
"""same_results.py A.jsonl B.jsonl: exit 0 when the two strata batch outputs hold the same lines in
the same order, `timings` aside (and are not empty); used by merge_check.sh and slurm_check.sh."""
import json
import sys


def strip(path):
    out = []
    with open(path) as f:
        for line in f:
            j = json.loads(line)
            j.pop("timings", None)
            out.append(json.dumps(j, sort_keys=True))
    return out


a, b = strip(sys.argv[1]), strip(sys.argv[2])
sys.exit(0 if a == b and len(a) > 0 else 1)
