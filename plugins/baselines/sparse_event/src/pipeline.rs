//! The whole method: pixel selection on the reference, sparse descriptors of both traverses,
//! L1 distances and the sequence matcher (UPSTREAM.md MM2.4 steps 1–6).
//!
//! Matrices returned (all distances, `[n_ref, n_query]`, place ids in the sidecar):
//! - `subset`: single-frame distances between the sparse descriptors (upstream `subset.npy`);
//! - `subset_seq` (or `subset_seq{L}` when several lengths are asked for): the diagonal
//!   sequence filter of length `L` with the chosen border variant (upstream `subset_seq.npy`,
//!   valid variant: `(R-L+1) x (Q-L+1)`, row `k` labelled with reference place `k + L/2`).
//!   A length of 1 adds no matrix (it would equal `subset`).

use std::time::{Duration, Instant};

use eventlab_core::{EventSource, FrameAccess, Place, ScoreMatrix};
use eventlab_matching::{pairwise_distances, sequence_filter, Descriptors};

use crate::descriptors::{accumulate_activity, sparse_descriptors};
use crate::error::SparseEventError;
use crate::event_count::{event_count_frames, SliceSpec};
use crate::params::SparseEventParams;
use crate::saliency::{sampling_weights, select_pixels, Pixel, SelectionParams};

/// Where the time of a run went.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimings {
    /// Reading the reference once for its activity map.
    pub activity: Duration,
    /// Outlier correction and pixel sampling.
    pub selection: Duration,
    /// Building the reference's sparse descriptors.
    pub reference_descriptors: Duration,
    /// Building the query's sparse descriptors.
    pub query_descriptors: Duration,
    /// The distance matrix.
    pub distances: Duration,
    /// The sequence filter(s).
    pub sequence: Duration,
}

/// Everything a run produces.
#[derive(Debug, Clone, PartialEq)]
pub struct SparseEventOutput {
    /// `subset` first, then one sequence-matched matrix per length > 1.
    pub matrices: Vec<ScoreMatrix>,
    /// The selected pixels, in descriptor order.
    pub pixels: Vec<Pixel>,
    /// The seed the pixels were drawn with.
    pub seed: u64,
    /// With `multiplier_factor`, the places of the constant-event-count frames
    /// (reference, query); None when the host's frames are the places.
    pub event_count_places: Option<(Vec<Place>, Vec<Place>)>,
    /// Time per stage.
    pub timings: StageTimings,
}

/// Selects the sparse pixels from the reference frames.
pub fn choose_pixels(
    reference: &mut dyn FrameAccess,
    params: &SparseEventParams,
    timings: &mut StageTimings,
) -> Result<Vec<Pixel>, SparseEventError> {
    let t = Instant::now();
    let activity = accumulate_activity(reference, "reference", params.burst_threshold)?;
    timings.activity = t.elapsed();
    let t = Instant::now();
    let weights = params
        .use_saliency
        .then(|| sampling_weights(&activity.mean(), params.outlier_correction));
    let selection = SelectionParams {
        count: params.num_target_pixels,
        radius: params.local_suppression_radius,
        max_consecutive_rejections: params.max_consecutive_rejections,
        seed: params.effective_seed(),
    };
    let pixels = select_pixels(
        activity.width,
        activity.height,
        weights.as_deref(),
        &selection,
    )?;
    timings.selection = t.elapsed();
    Ok(pixels)
}

/// Runs Sparse-Event-VPR on the host's frames (fixed time windows or event counts, as the
/// host built them).
pub fn run(
    reference: &mut dyn FrameAccess,
    query: &mut dyn FrameAccess,
    params: &SparseEventParams,
) -> Result<SparseEventOutput, SparseEventError> {
    params.validate()?;
    check_traverses(reference, query)?;
    let mut timings = StageTimings::default();
    let pixels = choose_pixels(reference, params, &mut timings)?;
    let t = Instant::now();
    let ref_desc = sparse_descriptors(reference, "reference", &pixels, params.burst_threshold)?;
    timings.reference_descriptors = t.elapsed();
    let t = Instant::now();
    let query_desc = sparse_descriptors(query, "query", &pixels, params.burst_threshold)?;
    timings.query_descriptors = t.elapsed();
    let matrices = match_descriptors(&ref_desc, &query_desc, params, &mut timings)?;
    Ok(SparseEventOutput {
        matrices,
        pixels,
        seed: params.effective_seed(),
        event_count_places: None,
        timings,
    })
}

/// Runs the constant-event-count variant: pixels from the reference frames, sparse frames
/// of `multiplier_factor · num_target_pixels` events from each traverse's events, taken
/// within the time span its host frames cover (so start offsets apply as for the frames).
pub fn run_event_count<R: EventSource, Q: EventSource>(
    reference_frames: &mut dyn FrameAccess,
    query_frames: &dyn FrameAccess,
    reference_events: &mut R,
    query_events: &mut Q,
    params: &SparseEventParams,
) -> Result<SparseEventOutput, SparseEventError> {
    params.validate()?;
    let Some(mf) = params.multiplier_factor else {
        return Err(SparseEventError::Params(
            "the constant-event-count variant needs multiplier_factor (null selects the frame variant)".into(),
        ));
    };
    check_traverses(reference_frames, query_frames)?;
    let sensor = reference_frames.sensor();
    let (w, h) = (sensor.width as usize, sensor.height as usize);
    let spans = [frames_span(reference_frames), frames_span(query_frames)];
    let mut timings = StageTimings::default();
    let pixels = choose_pixels(reference_frames, params, &mut timings)?;
    let spec = |span| SliceSpec {
        width: w,
        height: h,
        pixels: &pixels,
        events_per_frame: mf as usize * params.num_target_pixels,
        burst_threshold: params.burst_threshold,
        span: Some(span),
    };
    let k = mf as usize * params.num_target_pixels;
    let t = Instant::now();
    let r = event_count_frames(reference_events, "reference", &spec(spans[0]))?;
    timings.reference_descriptors = t.elapsed();
    let t = Instant::now();
    let q = event_count_frames(query_events, "query", &spec(spans[1]))?;
    timings.query_descriptors = t.elapsed();
    if r.places.is_empty() || q.places.is_empty() {
        return Err(SparseEventError::Input(format!(
            "fewer than {k} events fall on the selected pixels in the {} traverse: lower multiplier_factor",
            if r.places.is_empty() { "reference" } else { "query" }
        )));
    }
    let matrices = match_descriptors(&r.descriptors, &q.descriptors, params, &mut timings)?;
    Ok(SparseEventOutput {
        matrices,
        pixels,
        seed: params.effective_seed(),
        event_count_places: Some((r.places, q.places)),
        timings,
    })
}

/// `[first frame's start, last frame's end)` of a non-empty frames file.
fn frames_span(frames: &dyn FrameAccess) -> (i64, i64) {
    let first = frames.place(0);
    let last = frames.place(frames.len() - 1);
    (first.t_start, last.t_end)
}

/// Distances and sequence filters from the two descriptor sets.
fn match_descriptors(
    reference: &Descriptors,
    query: &Descriptors,
    params: &SparseEventParams,
    timings: &mut StageTimings,
) -> Result<Vec<ScoreMatrix>, SparseEventError> {
    let t = Instant::now();
    let raw = pairwise_distances(reference, query, params.distance_metric()?, "subset")?;
    timings.distances = t.elapsed();
    let t = Instant::now();
    let lengths = params.sequence_length.as_vec();
    let variant = params.variant()?;
    let mut matrices = Vec::with_capacity(1 + lengths.len());
    for &l in &lengths {
        if l < 2 {
            continue;
        }
        let mut seq = sequence_filter(&raw, l, variant)?;
        seq.name = if lengths.len() == 1 {
            "subset_seq".into()
        } else {
            format!("subset_seq{l}")
        };
        matrices.push(seq);
    }
    timings.sequence = t.elapsed();
    matrices.insert(0, raw);
    Ok(matrices)
}

fn check_traverses(
    reference: &dyn FrameAccess,
    query: &dyn FrameAccess,
) -> Result<(), SparseEventError> {
    if reference.is_empty() || query.is_empty() {
        return Err(SparseEventError::Input(format!(
            "the {} traverse has no frames",
            if reference.is_empty() {
                "reference"
            } else {
                "query"
            }
        )));
    }
    if reference.sensor() != query.sensor() {
        return Err(SparseEventError::Input(format!(
            "the reference frames are {} but the query frames are {}: sparse pixels need one sensor geometry",
            reference.sensor(),
            query.sensor()
        )));
    }
    Ok(())
}
