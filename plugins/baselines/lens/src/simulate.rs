//! Inference: Bernoulli rate coding and the integrate-and-fire network (UPSTREAM.md MM1.5).
//!
//! Upstream converts `Sequential(select, ReLU, Flatten, W1, ReLU, W2)` with sinabs
//! `from_model(add_spiking_output=True)`: every ReLU becomes a non-leaky integrate-and-fire
//! neuron with threshold 1, multi-spike output `s = [v > 0]·trunc(v)`, reset by subtraction
//! and the floor `v ← relu(v + 1) − 1` (sinabs' `min_v_mem = −1`, computed the same way so
//! rounding matches). The input IAF after the pixel selection sees only 0/1 and is the
//! identity, so it is not simulated. The trained thresholds are not used.
//!
//! Upstream resets the torch seed before each frame, so every frame is coded with the same
//! uniform field; here that field is drawn once per run from the recorded seed. Upstream
//! also never resets the network state between frames: the membrane potentials carry over
//! from one query to the next (`carry_membrane`, default true).

use crate::model::LensModel;
use crate::rng::{Rng, STREAM_ENCODING};

/// The uniform field `U[t, i]` of the Bernoulli coder: input `i` spikes at step `t` iff
/// `U[t, i] < p_i`.
#[derive(Debug, Clone)]
pub struct RateCoder {
    timebin: usize,
    n_input: usize,
    field: Vec<f32>,
}

impl RateCoder {
    /// The field for `timebin` steps of `n_input` inputs, from `seed`.
    pub fn new(seed: u64, timebin: usize, n_input: usize) -> Self {
        let mut rng = Rng::new(seed, STREAM_ENCODING);
        let field = (0..timebin * n_input).map(|_| rng.uniform_f32()).collect();
        Self {
            timebin,
            n_input,
            field,
        }
    }

    /// Number of simulation steps.
    pub fn timebin(&self) -> usize {
        self.timebin
    }

    /// Indices of the inputs that spike at step `t` for probabilities `p`, ascending.
    pub fn active(&self, t: usize, p: &[f32], out: &mut Vec<usize>) {
        out.clear();
        let row = &self.field[t * self.n_input..(t + 1) * self.n_input];
        out.extend(
            row.iter()
                .zip(p)
                .enumerate()
                .filter(|(_, (u, p))| u < p)
                .map(|(i, _)| i),
        );
    }
}

/// One IAF update of a layer: integrate `input`, emit multi-spikes, subtract, floor at −1.
#[inline]
fn iaf_step(v: &mut [f32], input: &[f32], spikes: &mut [f32]) {
    for ((v, &i), s) in v.iter_mut().zip(input).zip(spikes.iter_mut()) {
        let vm = *v + i;
        let n = if vm > 0.0 { vm.trunc() } else { 0.0 };
        *s = n;
        *v = (vm - n + 1.0).max(0.0) - 1.0;
    }
}

/// The spiking network's weights, laid out for event-driven simulation.
#[derive(Debug, Clone)]
pub struct IafNetwork {
    n_feature: usize,
    n_output: usize,
    /// W1 transposed, [n_input][n_feature]: adding a spiking input's row is contiguous.
    w1t: Vec<f32>,
    /// W2 transposed, [n_feature][n_output].
    w2t: Vec<f32>,
}

/// The membrane potentials of the two spiking layers (the input layer is stateless).
#[derive(Debug, Clone, PartialEq)]
pub struct IafState {
    v_feature: Vec<f32>,
    v_output: Vec<f32>,
}

impl IafState {
    /// Sets every membrane potential back to 0.
    pub fn reset(&mut self) {
        self.v_feature.fill(0.0);
        self.v_output.fill(0.0);
    }
}

fn transpose(w: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut t = vec![0.0; w.len()];
    for r in 0..rows {
        for c in 0..cols {
            t[c * rows + r] = w[r * cols + c];
        }
    }
    t
}

impl IafNetwork {
    /// The network of `model`.
    pub fn new(model: &LensModel) -> Self {
        Self {
            n_feature: model.n_feature,
            n_output: model.n_output,
            w1t: transpose(&model.w_feature, model.n_feature, model.n_input),
            w2t: transpose(&model.w_output, model.n_output, model.n_feature),
        }
    }

    /// A state at rest (all membrane potentials 0).
    pub fn rest_state(&self) -> IafState {
        IafState {
            v_feature: vec![0.0; self.n_feature],
            v_output: vec![0.0; self.n_output],
        }
    }

    /// Runs one frame of spike probabilities `p` for `coder.timebin()` steps from `state`
    /// (which it updates) and returns the output spike count of each output neuron.
    pub fn run(&self, state: &mut IafState, p: &[f32], coder: &RateCoder) -> Vec<f32> {
        let (nf, no) = (self.n_feature, self.n_output);
        let mut counts = vec![0.0f32; no];
        let mut active = Vec::new();
        let mut i_feature = vec![0.0f32; nf];
        let mut s_feature = vec![0.0f32; nf];
        let mut i_output = vec![0.0f32; no];
        let mut s_output = vec![0.0f32; no];
        for t in 0..coder.timebin() {
            coder.active(t, p, &mut active);
            i_feature.fill(0.0);
            for &i in &active {
                for (acc, &w) in i_feature.iter_mut().zip(&self.w1t[i * nf..(i + 1) * nf]) {
                    *acc += w;
                }
            }
            iaf_step(&mut state.v_feature, &i_feature, &mut s_feature);
            i_output.fill(0.0);
            for (j, &s) in s_feature.iter().enumerate() {
                if s != 0.0 {
                    for (acc, &w) in i_output.iter_mut().zip(&self.w2t[j * no..(j + 1) * no]) {
                        *acc += s * w;
                    }
                }
            }
            iaf_step(&mut state.v_output, &i_output, &mut s_output);
            for (c, &s) in counts.iter_mut().zip(&s_output) {
                *c += s;
            }
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iaf_emits_multi_spikes_subtracts_and_floors() {
        let mut v = vec![0.0, 0.5, 0.0, 0.0];
        let mut s = vec![0.0; 4];
        iaf_step(&mut v, &[2.5, 0.25, -3.0, 0.0], &mut s);
        assert_eq!(s, vec![2.0, 0.0, 0.0, 0.0]);
        assert_eq!(v, vec![0.5, 0.75, -1.0, 0.0]);
    }

    #[test]
    fn coder_rates_follow_probabilities() {
        let c = RateCoder::new(3, 2000, 3);
        let p = [0.0, 0.25, 1.0];
        let mut counts = [0usize; 3];
        let mut a = Vec::new();
        for t in 0..c.timebin() {
            c.active(t, &p, &mut a);
            for &i in &a {
                counts[i] += 1;
            }
        }
        assert_eq!(counts[0], 0);
        assert_eq!(counts[2], 2000);
        assert!(
            (counts[1] as f64 / 2000.0 - 0.25).abs() < 0.03,
            "{counts:?}"
        );
    }
}
