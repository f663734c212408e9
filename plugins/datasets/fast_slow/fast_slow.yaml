# QCR-Fast-and-Slow (Nair, Milford, Fischer, "Enhancing Visual Place Recognition via Fast
# and Slow Adaptive Biasing in Event Cameras", IROS 2024, arXiv 2403.16425). A Scout Mini
# robot with a DAVIS346Red (jAER 1.9.5) drives a ~100 m indoor lab loop; 366 traversals at
# low/medium/high brightness. Facts for eventlab; every key is a parameter (the host merges
# user overrides on top).

camera: DAVIS346Red
sensor: [346, 260]
# Hugging Face gokulbnr/QCR-Fast-Slow-Event-Dataset: MIT.
licence: MIT
citation: >-
  G. B. Nair, M. Milford, T. Fischer. Enhancing Visual Place Recognition via Fast and Slow
  Adaptive Biasing in Event Cameras. IEEE/RSJ IROS 2024.

# The processed copy Event-LAB's README points at (Hugging Face
# QVPR/QCR-Fast-Slow-Event-Dataset-Raw-Parquets). Event-LAB's own fast_slow.yaml had EMPTY
# URLs in its latest version and, earlier, pointed q_high1/q_med1/q_low1 all at the same
# file `main_experiments/Fast_Slow/1/dvs/h5/c_h_qry.hdf5` (and r_* at c_h_ref.hdf5): the
# brightness never changed. Here each sequence names its own file:
#   events:   <base_url>/<iteration>/dvs/h5/c_<h|m|l>_<qry|ref>.hdf5
#   odometry: <base_url>/<iteration>/odom/c_<h|m|l>_<qry|ref>.parquet
# following the archives' naming (`<short>_<h|m|l>_<ref|qry>`, short name `c` for
# Fast_Slow, 5 iterations). Only the iteration-1 high-brightness paths were seen in
# Event-LAB; the others are INFERRED from that naming and not checked.
base_url: https://huggingface.co/datasets/QVPR/QCR-Fast-Slow-Event-Dataset-Raw-Parquets/resolve/main/main_experiments/Fast_Slow
# When set, every file is fetched from `<mirror>/<file name>` instead (a local copy).
mirror: null

# Event HDF5 layout: NOT observed. Inferred from Event-LAB (`timestamp_val: us`):
# /events/{t,x,y,p}, t in microseconds (ROS epoch), p boolean or 0/1. prepare() validates
# it, falls back to eventlab's layout detection, and also accepts a parquet event table
# `c_<b>_<role>_events.parquet` (columns t µs, x, y, p) placed in the raw folder instead,
# which it converts. The odometry is saved as `c_<b>_<role>_odom.parquet`.
#
# The ORIGINAL recordings (Hugging Face gokulbnr/QCR-Fast-Slow-Event-Dataset,
# main_experiments/Fast_Slow.tar.gz, 12.7 GB; inside it `Fast_Slow/<iteration>/aedats/
# c_<h|m|l>_<ref|qry>.aedat` per the original scripts) are jAER AEDAT 2.0 files
# (`#!AER-DAT2.0`, `# AEChip: eu.seebetter.ini.chips.davis.Davis346red`, big-endian int32
# address + int32 µs timestamp). Place one as `c_<b>_<role>.aedat` in the raw folder (no
# HDF5/parquet beside it) and prepare() converts it to the standard file (stamped, reused
# while the source is unchanged):
#   - decoded with the DAVIS346 layout at 346x260 (a header naming another chip is refused);
#   - APS frame samples, IMU words and external-input events are skipped;
#   - pixels are mirrored on both axes from jAER's bottom-left origin to eventlab's
#     top-left image origin (x = 345 - raw_x, y = 259 - raw_y, as tonic does);
#   - the 32-bit µs clock is unwrapped; a genuine backwards step is an error naming the
#     file and byte offset;
#   - timestamps stay on the CAMERA clock (µs since the camera's timestamp reset), not ROS
#     time: set `odometry_time_offset` to bring the odometry onto it (the offset between
#     jAER's clock and the bag's ROS clock was not published; prepare() refuses tracks that
#     do not overlap the events).
# The archives' `.aedat.tar.gz` grid-search files are not unpacked here: extract them first.
# No real AEDAT 2.0 recording is among eventlab's sample files (shared/data/samples): the
# reader and this path are tested only on files written from the format description.
events_layout:
  name: fast_slow_hf
  group: /events
  t: t
  x: x
  "y": "y"  # quoted: YAML 1.1 reads a bare y as true
  p: p
  time_unit: us
  polarity: bool
  sensor: {width: 346, height: 260}

# Odometry: map->odom x odom->base_footprint from the bag's /tf, written as parquet with
# columns t (ROS time, seconds, float), x, y (metres, `map` frame). Events and odometry
# share the ROS clock (the original aligned them by gt.t - event_t0 / 1e6), so the track is
# written in microseconds on the event clock with this offset added (0: same clock).
odometry_columns: {t: t, x: x, "y": "y"}  # y quoted: YAML 1.1 reads a bare y as true
odometry_time_offset: {value: 0.0, unit: s}
# No hot-pixel list is published.

# Start offsets: Event-LAB 9016266 gave q_med1/r_med1 "10000" with no unit (removed in
# ba6f193); its meaning is unknown, so none is used (null) for any sequence.
# Sequence names: <q|r>_<high|med|low><iteration> (q = query traversal, r = reference).
sequences:
  q_high1: {iteration: 1, brightness: h, role: qry, start_offset: null}
  r_high1: {iteration: 1, brightness: h, role: ref, start_offset: null}
  q_med1: {iteration: 1, brightness: m, role: qry, start_offset: null}
  r_med1: {iteration: 1, brightness: m, role: ref, start_offset: null}
  q_low1: {iteration: 1, brightness: l, role: qry, start_offset: null}
  r_low1: {iteration: 1, brightness: l, role: ref, start_offset: null}
  q_high2: {iteration: 2, brightness: h, role: qry, start_offset: null}
  r_high2: {iteration: 2, brightness: h, role: ref, start_offset: null}
  q_med2: {iteration: 2, brightness: m, role: qry, start_offset: null}
  r_med2: {iteration: 2, brightness: m, role: ref, start_offset: null}
  q_low2: {iteration: 2, brightness: l, role: qry, start_offset: null}
  r_low2: {iteration: 2, brightness: l, role: ref, start_offset: null}
  q_high3: {iteration: 3, brightness: h, role: qry, start_offset: null}
  r_high3: {iteration: 3, brightness: h, role: ref, start_offset: null}
  q_med3: {iteration: 3, brightness: m, role: qry, start_offset: null}
  r_med3: {iteration: 3, brightness: m, role: ref, start_offset: null}
  q_low3: {iteration: 3, brightness: l, role: qry, start_offset: null}
  r_low3: {iteration: 3, brightness: l, role: ref, start_offset: null}
  q_high4: {iteration: 4, brightness: h, role: qry, start_offset: null}
  r_high4: {iteration: 4, brightness: h, role: ref, start_offset: null}
  q_med4: {iteration: 4, brightness: m, role: qry, start_offset: null}
  r_med4: {iteration: 4, brightness: m, role: ref, start_offset: null}
  q_low4: {iteration: 4, brightness: l, role: qry, start_offset: null}
  r_low4: {iteration: 4, brightness: l, role: ref, start_offset: null}
  q_high5: {iteration: 5, brightness: h, role: qry, start_offset: null}
  r_high5: {iteration: 5, brightness: h, role: ref, start_offset: null}
  q_med5: {iteration: 5, brightness: m, role: qry, start_offset: null}
  r_med5: {iteration: 5, brightness: m, role: ref, start_offset: null}
  q_low5: {iteration: 5, brightness: l, role: qry, start_offset: null}
  r_low5: {iteration: 5, brightness: l, role: ref, start_offset: null}
