# An example batch in the paper's `batch_experiments` form: every baseline x query x window
# becomes one run with a stable key. `eventlab batch plan batch.yaml` lists them;
# `eventlab batch run batch.yaml --jobs 2` runs what is not complete yet (resumable).
batch_experiments:
  - dataset: synthetic
    reference: day
    queries: [day2, night]
    baselines: [sad, sparse_event]
    config:
      frame_accumulator: count
      timewindows: [250, 500, 1000]
      ground_truth_tolerance: 25
