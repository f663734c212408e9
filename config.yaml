# eventlab experiment configuration (the paper's keys; units in the comments).
# Every key is optional; unknown keys are rejected. Override any key on the command line
# with --set key=value (YAML values), e.g. --set timewindows=[33,66,120,250].

data_path: datasets            # {data_path}/{dataset}/{sequence}/...
results_path: results          # one run directory per run
frame_generator: frames        # event frames (E2VID/FireNet reconstruction: not yet)
frame_accumulator: count       # count (polarity summed) | polarity (OFF, ON channels) | eventcount
timewindows: [1000]            # milliseconds; one run per entry
num_events: [100000]           # events per frame when frame_accumulator is eventcount
ground_truth_tolerance: 70     # metres (route-percent tracks: percentage points)
filter_places_sec: 0           # keep a place only if >= this many seconds after the last kept
recall_ks: [1, 5, 10]
seed: 0                        # every random choice; recorded in each result
threads: 0                     # 0 = all cores
baselines: {}                  # per-baseline parameter overrides, e.g. {sparse_event: {num_target_pixels: 150}}
datasets: {}                   # per-dataset parameter overrides
