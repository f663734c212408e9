# Conformance-suite parameters: the suite's fixture sensor (48x36) cannot hold 150 pixels
# 7 px apart, so this copy of sparse_event.yaml asks for 10 pixels and sequences of 3.
# Sparse-Event-VPR defaults (Event-LAB's sparse_event.yaml plus every option of upstream's
# perform_sparse_event_vpr.py that is not a frame or ground-truth parameter of the host).
# Sequence length(s) of the diagonal sequence matcher; a list evaluates each (upstream -s).
sequence_length: 3
# Border handling of the sequence matcher: valid (upstream), centred_zero or replicate.
sequence_variant: valid
# Number of sparse pixels (Event-LAB: 150; upstream CLI -t default: 100).
num_target_pixels: 10
# Sample pixels by reference activity (true) or uniformly (false) (upstream -us).
use_saliency: true
# Reset pixels whose mean activity exceeds mean + 2 std to 0.01 before sampling.
outlier_correction: true
# Counts above this are clipped ("remove_random_bursts", hard-coded 10 upstream).
burst_threshold: 10
# Accepted pixels are more than this many pixels apart (hard-coded 7 upstream).
local_suppression_radius: 7.0
# Give up after this many consecutive rejected draws (hard-coded 100 upstream).
max_consecutive_rejections: 100
# Constant-event-count sparse frames: events per frame = multiplier_factor x
# num_target_pixels (upstream -mf; "good number: 3"). null = use the host's frames.
multiplier_factor: null
# Descriptor distance: l1 (upstream), l2 or cosine.
metric: l1
# Seed of the pixel sampler (upstream is unseeded); recorded with the results.
# null = the run's seed (eventlab's --seed; 42 when the algorithm runs as a library).
seed: null
