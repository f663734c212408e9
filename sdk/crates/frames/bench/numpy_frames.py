#!/usr/bin/env python3
"""Peer implementations for eventlab's frame benchmark (run by `run_frames_benchmark`).

numpy: the best honest numpy framing we know. Columns are read whole with h5py (what a
numpy user does); frames are then counted a group of frames at a time with ONE np.bincount
over (frame index in group, channel, pixel), so no Python loop runs per event or per frame
and memory stays at one group of frames. The frame rules are eventlab's (see
eventlab_frames::params): windows [start + k*w, start + (k+1)*w) from the first event,
the partial last window dropped; or exactly N events per frame, the partial last dropped;
channel 0 = OFF, channel 1 = ON.

tonic: tonic.transforms.ToFrame on a structured array, when tonic is importable (its own
slicing rules; timed for reference, not checked for equality).

Prints one JSON object per line on stdout.
"""
import argparse
import json
import resource
import sys
import time

GROUP_FRAMES = 32


def peak_rss_mb():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def read_columns(h5py, path):
    with h5py.File(path, "r") as f:
        g = f["events"]
        return g["t"][:], g["x"][:], g["y"][:], g["p"][:]


def checksum(np, k, j):
    # sum over counted events of (k * 7919 + j) % 65521: equals sum over frames and cells
    # of count * weight, which eventlab computes from its frames.
    return int(((k.astype(np.int64) * 7919 + j) % 65521).sum())


def numpy_frames(np, t, x, y, p, width, height, window_ticks, events_per_frame):
    hw = width * height
    cells = 2 * hw
    t0 = time.perf_counter()
    frames = 0
    counted = 0
    check = 0
    excluded = 0.0  # wall time spent on the checksum, not part of framing
    excluded_cpu = 0.0
    sink = 0
    if window_ticks:
        start = int(t[0])
        n = (int(t[-1]) - start) // window_ticks
        bounds = np.searchsorted(t, start + window_ticks * np.arange(n + 1, dtype=np.int64), side="left")
    else:
        n = len(t) // events_per_frame
        bounds = np.arange(n + 1, dtype=np.int64) * events_per_frame
    for g0 in range(0, n, GROUP_FRAMES):
        g1 = min(n, g0 + GROUP_FRAMES)
        a, b = int(bounds[g0]), int(bounds[g1])
        if window_ticks:
            k = (t[a:b] - (start + g0 * window_ticks)) // window_ticks
        else:
            k = np.arange(b - a, dtype=np.int64) // events_per_frame
        pix = p[a:b].astype(np.int64) * hw + y[a:b].astype(np.int64) * width + x[a:b]
        counts = np.bincount(k * cells + pix, minlength=(g1 - g0) * cells)
        counts = counts.reshape(g1 - g0, 2, height, width)
        sink += int(counts[:, 0, 0, 0].sum())  # touch the frames so nothing is skipped
        frames += g1 - g0
        counted += b - a
        c0, p0 = time.perf_counter(), time.process_time()
        check += checksum(np, k + g0, pix)
        excluded += time.perf_counter() - c0
        excluded_cpu += time.process_time() - p0
    elapsed = time.perf_counter() - t0 - excluded
    return elapsed, frames, counted, check, excluded_cpu


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--file", required=True)
    ap.add_argument("--width", type=int, required=True)
    ap.add_argument("--height", type=int, required=True)
    ap.add_argument("--window-ticks", type=int, default=0)
    ap.add_argument("--events-per-frame", type=int, default=0)
    ap.add_argument("--tool", choices=["numpy", "tonic"], default="numpy")
    a = ap.parse_args()
    try:
        import numpy as np
        import h5py
    except ImportError as e:
        print(json.dumps({"tool": a.tool, "skipped": f"not importable: {e}"}))
        return 0
    if a.tool == "tonic":
        try:
            import tonic.transforms as tt
        except Exception as e:  # tonic pulls many optional packages
            print(json.dumps({"tool": "tonic", "skipped": f"not importable: {e}"}))
            return 0
    cpu0 = time.process_time()
    t_read = time.perf_counter()
    t, x, y, p = read_columns(h5py, a.file)
    read_s = time.perf_counter() - t_read
    if a.tool == "numpy":
        frame_s, frames, counted, check, checksum_cpu = numpy_frames(
            np, t, x, y, p, a.width, a.height, a.window_ticks, a.events_per_frame
        )
        out = {"tool": "numpy", "read_s": read_s, "frame_s": frame_s, "total_s": read_s + frame_s,
               "frames": frames, "events": counted, "checksum": check,
               "cpu_s": time.process_time() - cpu0 - checksum_cpu}
    else:
        t_prep = time.perf_counter()
        ev = np.empty(len(t), dtype=[("x", "<i8"), ("y", "<i8"), ("t", "<i8"), ("p", "<i8")])
        ev["x"], ev["y"], ev["t"], ev["p"] = x, y, t, p
        prep_s = time.perf_counter() - t_prep
        if a.window_ticks:
            tf = tt.ToFrame(sensor_size=(a.width, a.height, 2), time_window=a.window_ticks)
        else:
            tf = tt.ToFrame(sensor_size=(a.width, a.height, 2), event_count=a.events_per_frame)
        t0 = time.perf_counter()
        frames = tf(ev)
        frame_s = time.perf_counter() - t0
        out = {"tool": "tonic", "read_s": read_s + prep_s, "frame_s": frame_s,
               "total_s": read_s + prep_s + frame_s, "frames": int(frames.shape[0])}
    out.setdefault("cpu_s", time.process_time() - cpu0)
    out["peak_rss_mb"] = peak_rss_mb()
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
