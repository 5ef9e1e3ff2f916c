#!/usr/bin/env python3
"""Cuts the bundled sample out of the real phone capture (shared/data/phone-capture-20200109).

Frames 99..201 (the 103 frame files) become sample.mp4 (ffmpeg, 30 fps, H.264 or MPEG-4), and the
gyro and frame logs become sample.sensors.csv in dvs's plain sensor layout (dvs-sensors,1), with
the time sync of tests/data/phone/SYNC.md applied: framestamp row N (1-based) is frame file N,
axis map YXZ (image x = gyro y, image y = gyro x, image z = gyro z), gyro time + 3.14 ms = frame
clock, readout 29.829 ms. Times are converted to ns with exact decimal arithmetic.

usage: make_sample.py CAPTURE_DIR OUT_DIR
"""
import decimal
import os
import subprocess
import sys

FIRST, LAST = 99, 201
GYRO_OFFSET_NS = 3_140_000
READOUT_NS = 29_829_000
MARGIN_NS = 1_000_000_000  # gyro kept this long before the first and after the last frame
INTRINSICS = "573.8534,575.0448,406.0101,309.0112,800,600"


def to_ns(text):
    return int((decimal.Decimal(text.strip()) * 10**9).to_integral_value(decimal.ROUND_HALF_EVEN))


def main():
    cap, out = sys.argv[1], sys.argv[2]
    with open(os.path.join(cap, "framestamp.txt")) as f:
        stamps = [to_ns(l) for l in f if l.strip()]
    frames = stamps[FIRST - 1:LAST]  # 1-based row N is frame file N
    lo, hi = frames[0] - MARGIN_NS, frames[-1] + READOUT_NS + MARGIN_NS
    lines = ["dvs-sensors,1",
             "# cut from phone-capture-20200109 (MIT, see LICENSE): frames %d..%d" % (FIRST, LAST),
             "intrinsics," + INTRINSICS]
    for t in frames:
        lines.append("frame,%d,0,%d" % (t, READOUT_NS))
    with open(os.path.join(cap, "gyro.txt")) as f:
        for l in f:
            if not l.strip():
                continue
            wx, wy, wz, t = l.strip().split(",")
            t_ns = to_ns(t) + GYRO_OFFSET_NS
            if lo <= t_ns <= hi:
                # YXZ: image = (gyro y, gyro x, gyro z); the decimals are kept as written.
                lines.append("gyro,%d,%s,%s,%s" % (t_ns, wy, wx, wz))
    with open(os.path.join(out, "sample.sensors.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", "30", "-start_number",
                    str(FIRST), "-i", os.path.join(cap, "frames", "RE_frame-%d.jpg"),
                    "-frames:v", str(LAST - FIRST + 1), "-c:v", "libx264", "-pix_fmt", "yuv420p",
                    "-crf", "20", os.path.join(out, "sample.mp4")], check=True)


if __name__ == "__main__":
    main()
