# Default parameters of the template dataset.
# FIXME: replace with your dataset's parameters (download mirror, topic names, ...).

# Seconds of events each generated sequence lasts.
duration_s: 4.0
