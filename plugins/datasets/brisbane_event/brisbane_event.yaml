# Brisbane-Event-VPR (Fischer & Milford, "Event-Based Visual Place Recognition With
# Ensembles of Temporal Windows", RA-L 2020, arXiv 2006.02826). Six drives of the same
# ~8 km route with a DAVIS346 (colour) and a consumer camera logging GPS. Facts for
# eventlab; every key is a parameter (the host merges user overrides on top).

camera: DAVIS346
sensor: [346, 260]
# Data on Hugging Face: cc-by-nc-sa-4.0; the Zenodo record (bags, NMEA, videos): same.
licence: CC BY-NC-SA 4.0
citation: >-
  T. Fischer, M. Milford. Event-Based Visual Place Recognition With Ensembles of Temporal
  Windows. IEEE Robotics and Automation Letters 5(4):6924-6931, 2020.

# Events: `dvs_vpr_<bag stamp>.hdf5` from Hugging Face TobiasRobotics/brisbane-event-vpr.
events_base_url: https://huggingface.co/datasets/TobiasRobotics/brisbane-event-vpr/resolve/main
# GPS: `<video stamp>-<name>_concat.nmea` from Zenodo record 4302805 (MD5s from the record).
positions_base_url: https://zenodo.org/records/4302805/files
# When set, every file is fetched from `<mirror>/<file name>` instead (a local copy).
mirror: null

# The HDF5's internal layout was NOT observed (the files are large and were not opened when
# these facts were collected). Inferred from Event-LAB (which reads them with
# `timestamp_val: ns` and epoch-second offsets): /events/{t,x,y,p}, t = ROS time in
# nanoseconds since the Unix epoch, p boolean or 0/1. prepare() tries this layout first,
# then eventlab's layout detection, and says so if neither fits (override this key then).
events_layout:
  name: brisbane_hf
  group: /events
  t: t
  x: x
  "y": "y"  # quoted: YAML 1.1 reads a bare y as true
  p: p
  time_unit: ns
  polarity: bool
  sensor: {width: 346, height: 260}
# Alternatively the Zenodo bag `dvs_vpr_<stamp>.bag` (topic /dvs/events, dvs_msgs/EventArray,
# ROS time ns) may be placed in the raw folder; it is converted to the standard file.
bag_topic: /dvs/events

# The GPS comes from the consumer camera. Its first fix is at `video_beginning` on the bag
# clock (Unix epoch, seconds, from ensemble-event-vpr's
# correspondence_event_camera_frame_camera.py); later fixes keep their NMEA time difference.
# Frame generation starts there too (start offset = video_beginning - first event).
# sparse-event-vpr used other values for four traverses (sunset1 +11 s, daytime +6 s,
# morning +6 s, sunrise +8 s): they are listed per sequence as `video_beginning_alt`.
#
# Hot pixels: `dvs_vpr_<stamp>_hot_pixels.txt` on Hugging Face (listed by Event-LAB for all
# six; its format was not observed: eventlab expects `x, y` per line).
sequences:
  sunset1:
    bag_stamp: 2020-04-21-17-03-03
    nmea: 20200421_170039-sunset1_concat.nmea
    nmea_md5: 11f0107a4df845fd315e9134fbee5c1e
    bag_md5: 04473f623aec6bda3d7eadfecfc1b2ce
    video_beginning: {value: 1587452582.35, unit: s}
    video_beginning_alt: {value: 1587452593.35, unit: s}
    events_size: null
    events_sha256: null
    hot_pixels: true
  sunset2:
    bag_stamp: 2020-04-22-17-24-21
    nmea: 20200422_172431-sunset2_concat.nmea
    nmea_md5: ff879bf22a9552a6d8500a98cff6c7f9
    bag_md5: ca6db080a4054196fe65825bce3db351
    video_beginning: {value: 1587540271.65, unit: s}
    video_beginning_alt: null
    events_size: null
    events_sha256: null
    hot_pixels: true
  daytime:
    bag_stamp: 2020-04-24-15-12-03
    nmea: 20200424_151015-daytime_concat.nmea
    nmea_md5: 867fdf43ef393ac7e8de251c1a5cd585
    bag_md5: 909569732e323ff04c94379a787f2a69
    video_beginning: {value: 1587705130.80, unit: s}
    video_beginning_alt: {value: 1587705136.80, unit: s}
    events_size: null
    events_sha256: null
    hot_pixels: true
  night:
    bag_stamp: 2020-04-27-18-13-29
    nmea: 20200427_181204-night_concat.nmea
    nmea_md5: 441e6673e0dfc8746f76cd646c4aba8d
    bag_md5: e80b6c0434690908d855445792d4de3b
    video_beginning: {value: 1587975221.10, unit: s}
    video_beginning_alt: null
    events_size: null
    events_sha256: null
    hot_pixels: true
  morning:
    bag_stamp: 2020-04-28-09-14-11
    nmea: 20200428_091154-morning_concat.nmea
    nmea_md5: b86af464ceac478711e52ef4271c198c
    bag_md5: 7854ede61c0947adb0f072a041dc3bad
    video_beginning: {value: 1588029265.73, unit: s}
    video_beginning_alt: {value: 1588029271.73, unit: s}
    events_size: null
    events_sha256: null
    hot_pixels: true
  sunrise:
    bag_stamp: 2020-04-29-06-20-23
    nmea: 20200429_061912-sunrise_concat.nmea
    nmea_md5: ec04cf35c10eb5b519b11297adef024b
    bag_md5: d7ccfeb6539f1e7b077ab4fe6f45193c
    video_beginning: {value: 1588105232.91, unit: s}
    video_beginning_alt: {value: 1588105240.91, unit: s}
    events_size: null
    events_sha256: null
    hot_pixels: true
