# NSAVP - Novel Sensors for Autonomous Vehicle Perception (Carmichael et al., University of
# Michigan / Ford; https://umautobots.github.io/nsavp, tools: github umautobots/nsavp_tools,
# MIT). A Ford Fusion with stereo DVXplorer event cameras (640x480, 1.00 m baseline) plus
# mono, RGB and thermal cameras; ground truth from an Applanix POS LV 420, post-processed to
# 200 Hz. Facts for eventlab; every key is a parameter (the host merges overrides on top).

camera: DVXplorer
sensor: [640, 480]
# The data licence was not in the facts collected here (nsavp_tools is MIT); see Deep Blue.
licence: unknown (see https://deepblue.lib.umich.edu; nsavp_tools code is MIT)
citation: >-
  S. Carmichael, A. Buchan, M. Ramanagopal, R. Ravi, R. Vasudevan, K. A. Skinner. Dataset
  and Benchmark: Novel Sensors for Autonomous Vehicle Perception (NSAVP).
  https://umautobots.github.io/nsavp

# Deep Blue Data serves files by id: `<base_url>/<id>`.
base_url: https://deepblue.lib.umich.edu/data/downloads
# When set, every file is fetched from `<mirror>/<file name>` instead (a local copy).
mirror: null

# Events: `<seq>_dvxplorer_left.h5` (nsavp_tools RosEventsToH5Writer): /events/{x_coordinates,
# y_coordinates u16, timestamps u64 TAI nanoseconds, polarities u8 0/1}, attrs width/height;
# chunks of 32768 events, gzip 6 + shuffle. Event-LAB gave no `timestamp_val`; the unit is
# stated here (the files also say units="nanoseconds").
events_layout:
  name: nsavp
  group: /events
  t: timestamps
  x: x_coordinates
  "y": y_coordinates  # key quoted: YAML 1.1 reads a bare y as true
  p: polarities
  time_unit: ns
  polarity: zero_one
  sensor: {width: 640, height: 480}

# Positions: `<seq>_applanix.h5`, /pose_base_link/timestamps (u64 TAI ns, the events' clock:
# no offset) and /pose_base_link/positions (N x 3 f64, ECEF metres). Converted to local
# East-North-Up metres around the first pose (Event-LAB compared raw ECEF x, y instead).
poses_time_dataset: /pose_base_link/timestamps
poses_position_dataset: /pose_base_link/positions
# No hot-pixel list and no start offset are published.

# Sequences with the Deep Blue ids Event-LAB used. Which camera file `events_id` is was not
# stated: it is taken to be the left DVXplorer file. Route 1 (R1_DA0, R1_FA0, R1_RA0) and
# the calibration sequence C1 exist but their ids were not collected. Name scheme
# R<route>_<F|R|D><A|S|N><index>: Forward/Reverse/Divergent, Afternoon/Sunset/Night.
# No sizes or checksums were published with the ids.
sequences:
  R0_FA0: {events_id: 7m01bm508, poses_id: b2773w665}
  R0_FS0: {events_id: m900nv28c, poses_id: g158bj163}
  R0_FN0: {events_id: zs25x9327, poses_id: nc580n484}
  R0_RA0: {events_id: d504rm081, poses_id: 9k41zf27z}
  R0_RN0: {events_id: zp38wd338, poses_id: x059c818p}
  R0_RS0: {events_id: 6m311q215, poses_id: wd375x08n}
