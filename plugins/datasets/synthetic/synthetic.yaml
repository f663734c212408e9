# synthetic: eventlab's built-in dataset. An event camera is simulated looking ahead out of
# a vehicle that drives a ~1 km street of buildings, walls, hedges and poles. Every
# traverse drives the same route through the same scene; they differ the way real repeated
# traverses do. Nothing is downloaded: a traverse is generated (in seconds) the first time
# it is asked for, and reused while its parameters stay the same.
#
# A traverse's parameters are `defaults` deep-merged with its own entry below.
dataset:
  name: synthetic
  description: >-
    Simulated event camera (160x120, forward-looking) driving a procedural 1 km street;
    known ground-truth positions; generated offline in seconds.
  camera: simulated DVS (log-intensity change detector)
# The traverse others are matched against.
reference: day
defaults:
  description: ""
  # Scene, route and sensor fixed pattern (thresholds, hot pixels): shared by all traverses.
  seed: 20261214
  route_length_m: 1000.0
  # Noise events of this traverse.
  noise_seed: 1
  camera:
    # 160x120 keeps a traverse to seconds; a DAVIS346 is 346x260 (set it here if needed).
    width: 160
    height: 120
    hfov_deg: 80.0
    mount_height_m: 1.6
    # Looking ahead (-90 would look to the right).
    yaw_deg: 0.0
  sensor:
    contrast_on: 0.4
    contrast_off: 0.4
    contrast_sigma: 0.03
    refractory_us: 500
    background_rate_hz: 0.1
    hot_pixel_fraction: 0.0005
    hot_pixel_rate_hz: 30.0
    dark_level: 0.004
  lighting:
    illumination: 1.0
    sky: 1.5
  motion:
    speed_mps: 15.0
    speed_variation: 0.15
    bend_slowdown_m: 8.0
    lane_offset_m: 0.0
    lane_wander_m: 0.15
    shake_deg: 0.15
    profile_seed: 1
  scene_changes:
    # Parked cars along the kerb, different in every traverse (from its noise seed).
    parked_cars_per_km: 40.0
  render_step_m: 0.15
  track_rate_hz: 20.0
traverses:
  # Reference: daylight, 15 m/s nominal (about 70 s).
  day:
    description: daylight reference pass
  # Another daylight pass: other noise, another speed profile, slightly other lane, a bit
  # less light.
  day2:
    description: second daylight pass (other noise, speed profile and lane)
    noise_seed: 2
    lighting:
      illumination: 0.8
    motion:
      profile_seed: 2
      lane_offset_m: 0.4
  # Faster drive: shorter in time, more events per second.
  fast:
    description: fast pass (25 m/s nominal)
    noise_seed: 3
    motion:
      speed_mps: 25
      profile_seed: 3
  # Slower drive: longer in time, sparser events.
  slow:
    description: slow pass (9 m/s nominal)
    noise_seed: 4
    motion:
      speed_mps: 9
      profile_seed: 4
  # Night: little light compresses contrast against the dark level; thresholds rise and
  # spread, background activity rises: fewer signal events, more noise.
  night:
    description: night pass (low illumination, higher thresholds, more noise)
    noise_seed: 5
    lighting:
      illumination: 0.1
      sky: 0.03
    sensor:
      contrast_on: 0.45
      contrast_off: 0.45
      contrast_sigma: 0.05
      background_rate_hz: 0.5
    motion:
      profile_seed: 5
      lane_offset_m: -0.3
