#!/usr/bin/env python3
"""Tabulates real_motion_eval.sh's image half: one row per (clip, method) from dvs_eval's JSON,
with each score's noise (the largest change a constant 0.001 deg rotation of the same path makes),
and a flag on every difference from the tuned EIS that is inside that noise."""
import json
import sys
from collections import defaultdict

KEYS = [("stability", "stability"), ("image_motion_hf_px_output", "HF image motion px"),
        ("fov_ratio", "FOV ratio"), ("distortion", "distortion")]


def main(rows_path):
    scores = defaultdict(dict)
    order = []
    with open(rows_path) as f:
        for line in f:
            clip, method, path = line.rstrip("\n").split("\t")
            with open(path) as j:
                scores[clip][method] = json.load(j)
            if clip not in order:
                order.append(clip)
    print("\n# Image half (dvs_eval at 640 px)\n")
    print("Noise: the largest change of each score when the learned path is re-rendered rotated "
          "by a constant 0.001 deg (yaw, roll); `~` marks a difference from the tuned EIS inside "
          "it.\n")
    for clip in order:
        s = scores[clip]
        base = s.get("noise_base")
        noise = {}
        for key, _ in KEYS:
            vals = [s[m].get(key) for m in ("noise_y", "noise_z") if m in s]
            noise[key] = max((abs(v - base[key]) for v in vals
                              if v is not None and base and base.get(key) is not None),
                             default=float("nan"))
        inp = next(iter(s.values())).get("image_motion_hf_px_input")
        print(f"\n## {clip} (input HF image motion {inp:.3f} px)\n")
        print("| method | " + " | ".join(name for _, name in KEYS) + " |")
        print("|---" * (len(KEYS) + 1) + "|")
        eis = s.get("eis-tuned", {})
        for method, r in s.items():
            if method.startswith("noise_"):
                continue
            cells = []
            for key, _ in KEYS:
                v = r.get(key)
                if v is None:
                    cells.append("-")
                    continue
                mark = ""
                if method != "eis-tuned" and eis.get(key) is not None and \
                        abs(v - eis[key]) <= noise[key]:
                    mark = " ~"
                cells.append(f"{v:.4f}{mark}")
            print(f"| {method} | " + " | ".join(cells) + " |")
        print("| *noise* | " + " | ".join(f"{noise[k]:.4f}" for k, _ in KEYS) + " |")


if __name__ == "__main__":
    main(sys.argv[1])
