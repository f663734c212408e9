# Event Camera Dataset and Simulator (Mueggler, Rebecq, Gallego, Delbruck, Scaramuzza,
# IJRR 2017), https://rpg.ifi.uzh.ch/davis_data.html. Facts for eventlab; every key is a
# parameter (the host merges user overrides on top).

# Camera and sensor of every real sequence (DAVIS240C; events, APS frames ~24 Hz, IMU).
camera: DAVIS240C
sensor: [240, 180]
licence: CC BY-NC-SA 3.0
citation: >-
  E. Mueggler, H. Rebecq, G. Gallego, T. Delbruck, D. Scaramuzza. The event-camera
  dataset and simulator: Event-based data for pose estimation, visual odometry, and SLAM.
  International Journal of Robotics Research 36(2):142-149, 2017.

# Where `<sequence>.zip` is downloaded from (the text version of each sequence; the ROS bag
# `<sequence>.bag` beside it holds the same data).
base_url: http://rpg.ifi.uzh.ch/datasets/davis/
# When set, every file is fetched from `<mirror>/<file name>` instead (a local copy).
mirror: null

# Inside the zip: events.txt lines `t x y p`, t in seconds (float, 9 decimals) from the
# recording start, p 0/1; groundtruth.txt lines `t px py pz qx qy qz qw` (OptiTrack motion
# capture, t in seconds on the same clock, metres, unit quaternion x y z w).
# The standard event file is written in nanoseconds (exact decimal conversion); the track
# in nanoseconds on the same clock. No offset is needed: both start at the recording start.
event_time_unit_in_source: s
event_time_unit: ns
start_offset: null
# The dataset publishes no hot-pixel list.
hot_pixels: null

# Per sequence: `ground_truth` is `mocap` (groundtruth.txt with motion capture, checked),
# `none` (outdoors: no motion capture) or `unknown` (not checked; used if the zip has it).
# Sizes and checksums: the site publishes none; tonic lists MD5s of the .bag files only, which
# do not apply to the zips. Downloads are verified by the zip's own CRC-32s during conversion.
sequences:
  boxes_6dof: {ground_truth: unknown, size: null, sha256: null, md5: null}
  boxes_rotation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  boxes_translation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  calibration: {ground_truth: unknown, size: null, sha256: null, md5: null}
  dynamic_6dof: {ground_truth: unknown, size: null, sha256: null, md5: null}
  dynamic_rotation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  dynamic_translation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  hdr_boxes: {ground_truth: unknown, size: null, sha256: null, md5: null}
  hdr_poster: {ground_truth: unknown, size: null, sha256: null, md5: null}
  office_spiral: {ground_truth: unknown, size: null, sha256: null, md5: null}
  office_zigzag: {ground_truth: unknown, size: null, sha256: null, md5: null}
  outdoors_running: {ground_truth: none, size: null, sha256: null, md5: null}
  outdoors_walking: {ground_truth: none, size: null, sha256: null, md5: null}
  poster_6dof: {ground_truth: unknown, size: null, sha256: null, md5: null}
  poster_rotation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  poster_translation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  shapes_6dof: {ground_truth: unknown, size: null, sha256: null, md5: null}
  shapes_rotation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  shapes_translation: {ground_truth: unknown, size: null, sha256: null, md5: null}
  slider_close: {ground_truth: unknown, size: null, sha256: null, md5: null}
  # Checked: 339 poses, 0.0223 .. 3.40 s, 1-D slider motion.
  slider_depth: {ground_truth: mocap, size: null, sha256: null, md5: null}
  slider_far: {ground_truth: unknown, size: null, sha256: null, md5: null}
  slider_hdr_close: {ground_truth: unknown, size: null, sha256: null, md5: null}
  slider_hdr_far: {ground_truth: unknown, size: null, sha256: null, md5: null}
  urban: {ground_truth: none, size: null, sha256: null, md5: null}
