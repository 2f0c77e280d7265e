#!/usr/bin/env python3
"""docs/SCENE.md's default column is the scene reader's (issue 35 item 5, the check half): for
every row `| `key` | ... | ... | `DEFAULT` ... |` whose default opens with a JSON value in
backticks, that value must equal the one `ikspes run --print-scene` prints for the key (the first
element of an array of objects for `key[].sub`). Rows whose default is "auto", derived, or
prose are not compared; the count of each is printed. Exit 0, or 1 naming each mismatch.

    python3 scripts/check_scene_defaults.py IKSPES_BINARY [REPO_ROOT]"""
import json
import re
import subprocess
import sys
from pathlib import Path

ikspes = sys.argv[1]
root = Path(sys.argv[2] if len(sys.argv) > 2 else Path(__file__).resolve().parent.parent)
scene = json.loads(subprocess.run([ikspes, "run", "--print-scene"], check=True,
                                  capture_output=True, text=True).stdout)
# Rows whose default is a pattern, not a value.
PATTERNS = {"stages[].name": 'one name per stage, "stageK" the pattern'}


def value(path):
    cur = scene
    for k in path.replace("[]", "").split("."):
        if isinstance(cur, list):
            if not cur:
                return None
            cur = cur[0]
        if not isinstance(cur, dict) or k not in cur:
            return None
        cur = cur[k]
    return cur


def same(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return abs(a - b) <= 1e-9 * max(1.0, abs(b))
    return a == b


compared = skipped = 0
bad = []
for line in (root / "docs" / "SCENE.md").read_text().split("\n"):
    if not line.startswith("| `"):
        continue
    cols = [c.strip() for c in line.strip().strip("|").split("|")]
    if len(cols) < 4:
        continue
    key = cols[0].strip("`")
    m = re.match(r"`([^`]*)`", cols[3])
    v = value(key)
    if not m or key in PATTERNS or v is None or v == "auto":
        skipped += 1
        continue
    try:
        doc = json.loads(m.group(1))
    except json.JSONDecodeError:
        skipped += 1
        continue
    compared += 1
    if not same(doc, v):
        bad.append(f"docs/SCENE.md: {key}: the table's default is {m.group(1)}, "
                   f"ikspes run --print-scene gives {json.dumps(v)}")
for b in bad:
    print("check_scene_defaults: " + b)
print(f"check_scene_defaults: {compared} defaults compared, {skipped} rows not comparable "
      f"(auto, derived, prose or a pattern), {len(bad)} mismatches")
sys.exit(1 if bad else 0)
