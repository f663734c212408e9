# Default parameters of the LENS baseline. Every key is a field of `LensParams`
# (src/params.rs); users override them in config.yaml or with `--set`.
# Network and training values are lens-vpr 0.1.5's command-line defaults; dims,
# feature_multiplier, timebin and sequence_length are Event-LAB's lens.yaml values.

# Upstream behaviour to follow: "0.1.5" (published package) or "0.1.1" (git HEAD).
# It selects the sampled pixel of each block and the sequence-filter alignment.
version: "0.1.5"
# [height, width] of the grid of sampled pixels (one pixel per block of the ROI).
dims: [28, 28]
# Region of interest in sensor pixels; null = the whole frame (Event-LAB passes the
# full frame as LENS's roi_dim).
roi: null
# Feature (hidden) layer size = input size x feature_multiplier.
feature_multiplier: 2.0
# Simulation steps of Bernoulli rate coding per query frame.
timebin: 1000
# Diagonal sequence filter length (0 = no filtered matrix).
sequence_length: 10
# Seed of every random draw (weight initialisation, shuffling, rate coding); recorded in
# the run's outputs. null = the host's run seed (the library alone uses 50, the value
# upstream reseeds its rate coder with before every frame).
seed: null
# Carry the membrane potentials from one query frame to the next, as upstream's sinabs
# model does (it never resets its state between frames). false = reset per frame.
carry_membrane: true
# An upstream LENS weight file (.pth) to use instead of training on the reference.
weights: null

# Training (lens-vpr 0.1.5 defaults).
epoch_feat: 128
epoch_out: 128
thr_l_feat: 0.0
thr_h_feat: 0.75
fire_l_feat: 0.4
fire_h_feat: 0.6
ip_rate_feat: 0.02
stdp_rate_feat: 0.01
thr_l_out: 0.0
thr_h_out: 0.5
fire_l_out: 0.5
fire_h_out: 0.5
ip_rate_out: 0.02
stdp_rate_out: 0.01
f_exc: 0.35
f_inh: 0.75
o_exc: 1.0
o_inh: 1.0
