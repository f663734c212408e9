# QCR-Event-VPR (Fischer & Milford, "How Many Events Do You Need? Event-Based Visual Place
# Recognition Using Sparse But Varying Pixels", RA-L 2022, arXiv 2206.13673). An Agile X
# Scout robot with a side-facing DAVIS346 driving one indoor route, seven traverses. Facts for
# eventlab; every key is a parameter (the host merges user overrides on top).

camera: DAVIS346
sensor: [346, 260]
# Not stated in the facts collected here; see Zenodo record 10494919 (parquet + APS zips).
licence: unknown (see https://zenodo.org/records/10494919)
citation: >-
  T. Fischer, M. Milford. How Many Events Do You Need? Event-Based Visual Place Recognition
  Using Sparse But Varying Pixels. IEEE Robotics and Automation Letters 7(4):12275-12282, 2022.

# Events: `<bag stamp>.hdf5` from Hugging Face AdamHines/QCR-Event-VPR (used by Event-LAB).
events_base_url: https://huggingface.co/datasets/AdamHines/QCR-Event-VPR/resolve/main
# When set, every file is fetched from `<mirror>/<file name>` instead (a local copy).
mirror: null

# The HDF5's internal layout was NOT observed. Inferred from Event-LAB (`timestamp_val: ns`):
# /events/{t,x,y,p}, t in nanoseconds, p boolean or 0/1. prepare() validates it and falls
# back to eventlab's layout detection; override this key if neither fits.
events_layout:
  name: qcr_hf
  group: /events
  t: t
  x: x
  "y": "y"  # quoted: YAML 1.1 reads a bare y as true
  p: p
  time_unit: ns
  polarity: bool
  sensor: {width: 346, height: 260}

# Ground truth: there is no GPS. For each traverse the times (seconds) at which the robot
# passed 11 landmarks were noted by hand (sparse-event-vpr). Landmark i is the same place in
# every traverse; it gets the route percentage it has in `knot_percents_reference` at
# constant speed (100 * t_i / t_last), and positions between knots are interpolated in time.
# (The original interpolated each traverse proportionally to its own duration, so the inner
# landmarks had no effect.)
knot_percents_reference: normal1
# Where knot time 0 lies on the event clock: `start_offset` (the start cut below) or
# `first_event`. NOT verified against the original code: sparse-event-vpr compares knot
# times with frame times counted from the cut, which is what `start_offset` assumes.
knot_origin: start_offset
# No hot-pixel list is published for this dataset.
# The original matched places within 2% of the route.
gt_tolerance_route_pct: 2.0

# Start offsets: where the original cut the beginning of each traverse, relative to the
# first event. Event-LAB's YAML wrote 2000000 etc. with no unit next to `timestamp_val: ns`
# (2 ms, surely not meant); sparse-event-vpr uses the same numbers in microseconds of its
# parquet files, i.e. seconds below. normal2 and fast2 have NO published offset (Event-LAB
# raised KeyError): they start at the first event here, stated by `null`.
sequences:
  normal1:
    stamp: 2021-08-19-08-25-42
    start_offset: {value: 2.0, unit: s}
    knot_times_s: [0, 6, 13, 31, 58, 77, 101.5, 124, 148, 157.7, 163.0]
    size: null
    sha256: null
  normal2:
    stamp: 2021-08-19-08-28-43
    start_offset: null
    knot_times_s: [0, 6, 13, 31.5, 58, 76, 100.5, 123, 148.5, 156.5, 162.0]
    size: null
    sha256: null
  normal3:
    stamp: 2021-08-19-09-45-28
    start_offset: {value: 2.0, unit: s}
    knot_times_s: [0, 6.5, 13.5, 31.5, 58.5, 77.5, 102.5, 126, 150, 158.5, 165.0]
    size: null
    sha256: null
  fast2:
    stamp: 2021-08-20-10-19-45
    start_offset: null
    knot_times_s: [0, 2.5, 5.0, 12.7, 23.7, 33.6, 43.0, 52.4, 62.3, 65.4, 68.0]
    size: null
    sha256: null
  normal4:
    stamp: 2022-03-28-11-51-26
    start_offset: {value: 8.0, unit: s}
    knot_times_s: [0, 6.7, 13.2, 31, 57, 74, 97, 119, 141, 148, 154]
    size: null
    sha256: null
  fast1:
    stamp: 2022-03-28-12-01-42
    start_offset: {value: 7.7, unit: s}
    knot_times_s: [0, 2.9, 5.8, 12.9, 23.5, 32, 41.5, 50, 59.3, 62, 64.5]
    size: null
    sha256: null
  slow1:
    stamp: 2022-03-28-12-03-44
    start_offset: {value: 12.0, unit: s}
    knot_times_s: [0, 15.5, 30.0, 63.5, 110.0, 141.0, 185.0, 217.0, 246.5, 256.0, 263.0]
    size: null
    sha256: null
