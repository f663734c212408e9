# SAD baseline defaults (the raw-image baseline of SeqSLAM and LENS).
# Width and height of the downsampled image (area average, like OpenCV's INTER_AREA).
# 32x24 keeps the 4:3 aspect of a DAVIS346 (346x260) and tiles into 8x8 patches.
resolution: [32, 24]
# none, patch (SeqSLAM's per-patch zero mean, unit std) or frame (whole-image z-score).
normalisation: patch
# Side of the square patches for `normalisation: patch`.
patch_size: 8
# Per-pixel mean absolute difference (SeqSLAM) or l1 (sum, LENS's cdist p=1).
metric: mean_absolute
# Diagonal sequence filter length; 1 = off (only the single-frame matrix).
sequence_length: 10
# Border handling of the sequence filter: valid, centred_zero or replicate.
sequence_variant: valid
