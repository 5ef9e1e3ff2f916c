#!/usr/bin/env python3
"""Cuts the bundled sample out of the real phone capture (shared/data/phone-capture-20200109).

Frames 99..201 (the 103 frame files) become sample.mp4 (ffmpeg, 30 fps, H.264), and the gyro and
frame logs become sample.sensors.csv in dvs's plain sensor layout (dvs-sensors,1: physical
camera-frame rates), with the capture's calibration applied as dvs_sync wrote it
(tests/data/phone/phone-capture-20200109.calib.txt): the axis map from its Gyroflow orientation
string, its time offset, readout and frame_index_offset (image N is 0-based framestamp row
N + offset). Times are converted to ns with exact decimal arithmetic; rates keep their digits.

usage: make_sample.py CAPTURE_DIR OUT_DIR [CALIBRATION] [--sensors-only]
"""
import decimal
import os
import subprocess
import sys

FIRST, LAST = 99, 201
MARGIN_NS = 1_000_000_000  # gyro kept this long before the first and after the last frame
INTRINSICS = "573.8534,575.0448,406.0101,309.0112,800,600"
HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_CALIBRATION = os.path.join(HERE, "..", "phone", "phone-capture-20200109.calib.txt")


def to_ns(text):
    return int((decimal.Decimal(text.strip()) * 10**9).to_integral_value(decimal.ROUND_HALF_EVEN))


def read_calibration(path):
    with open(path) as f:
        lines = [l.strip() for l in f if l.strip() and not l.startswith("#")]
    if lines[0] != "dvs-calibration,1":
        sys.exit("%s: not a dvs calibration file" % path)
    return dict(l.split(",", 1) for l in lines[1:])


def camera_map(orientation):
    """Gyroflow's rule: letter i names the column feeding its axis i (x up, y left, z back);
    our camera frame (x right, y down, z forward) is (-g_y, -g_x, -g_z). Returns, per camera
    axis, (column, sign)."""
    feeds = []
    for c in orientation:
        feeds.append(("xyz".index(c.lower()), -1 if c.islower() else 1))
    g_to_cam = [(1, -1), (0, -1), (2, -1)]  # camera axis a = sign * g[index]
    return [(feeds[i][0], s * feeds[i][1]) for i, s in g_to_cam]


def signed(text, sign):
    text = text.strip()
    if sign > 0:
        return text
    return text[1:] if text.startswith("-") else "-" + text


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    sensors_only = "--sensors-only" in sys.argv
    cap, out = args[0], args[1]
    cal = read_calibration(args[2] if len(args) > 2 else DEFAULT_CALIBRATION)
    axes = camera_map(cal["orientation"])
    offset_ns = int(cal["time_offset_ns"])
    readout_ns = int(cal["readout_ns"])
    row_offset = int(cal["frame_index_offset"])
    with open(os.path.join(cap, "framestamp.txt")) as f:
        stamps = [to_ns(l) for l in f if l.strip()]
    frames = stamps[FIRST + row_offset:LAST + row_offset + 1]
    lo, hi = frames[0] - MARGIN_NS, frames[-1] + readout_ns + MARGIN_NS
    lines = ["dvs-sensors,1",
             "# cut from phone-capture-20200109 (MIT, see LICENSE): frames %d..%d" % (FIRST, LAST),
             "# calibration: orientation %s, time offset %d ns, readout %d ns, rows N%+d" %
             (cal["orientation"], offset_ns, readout_ns, row_offset),
             "intrinsics," + INTRINSICS]
    for t in frames:
        lines.append("frame,%d,0,%d" % (t, readout_ns))
    with open(os.path.join(cap, "gyro.txt")) as f:
        for l in f:
            if not l.strip():
                continue
            fields = l.strip().split(",")
            t_ns = to_ns(fields[3]) + offset_ns
            if lo <= t_ns <= hi:
                cam = [signed(fields[c], s) for c, s in axes]
                lines.append("gyro,%d,%s,%s,%s" % (t_ns, cam[0], cam[1], cam[2]))
    with open(os.path.join(out, "sample.sensors.csv"), "w") as f:
        f.write("\n".join(lines) + "\n")
    if sensors_only:
        return
    subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", "30", "-start_number",
                    str(FIRST), "-i", os.path.join(cap, "frames", "RE_frame-%d.jpg"),
                    "-frames:v", str(LAST - FIRST + 1), "-c:v", "libx264", "-pix_fmt", "yuv420p",
                    "-crf", "20", os.path.join(out, "sample.mp4")], check=True)


if __name__ == "__main__":
    main()
