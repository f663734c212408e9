# Default parameters of the template baseline. Every key here is a field of `Params` in
# src/lib.rs; users override them in config.yaml (`baselines: {template: {...}}`) or with
# `--set baseline.<key>=<value>`.
# FIXME: replace with your method's parameters.

# Width and height, in pixels, of the grid each frame is block-averaged onto.
grid: [16, 12]
