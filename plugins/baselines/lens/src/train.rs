//! Training on the reference traverse (UPSTREAM.md MM1.4; upstream `blitnet.py`,
//! `train_model.py`), layer by layer and without gradients.
//!
//! Each layer starts from signed random weights whose signs never change: excitatory
//! entries stay in `[1e-6, 10]`, inhibitory ones in `[-10, -1e-6]` after every clamp, and
//! entries that start at zero stay zero. The feature layer learns by plain STDP, the output
//! layer by spike forcing towards one output neuron per reference place. Thresholds follow
//! intrinsic plasticity towards target firing rates; because the feature layer's forcing
//! target stays zero, its thresholds only fall until they reach 0, and the output layer's
//! fall for every neuron but the forced one. Both learning rates are annealed every 10 steps.
//!
//! Arithmetic is f32 in upstream's operation order. Each step touches every weight once;
//! rows (post-synaptic neurons) are independent within a step, so they are updated in
//! parallel and the result does not depend on the thread count.

use rayon::prelude::*;

use crate::model::LensModel;
use crate::rng::Rng;

/// The hyper-parameters of one layer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerConfig {
    /// Input size.
    pub n_in: usize,
    /// Output size.
    pub n_out: usize,
    /// Initial thresholds are uniform in this range.
    pub thr_range: (f64, f64),
    /// Target firing rates rise linearly over the neurons across this range.
    pub fire_range: (f64, f64),
    /// Intrinsic threshold plasticity rate of the very first step (later steps use the
    /// annealed `2 × stdp_rate`, as upstream does).
    pub ip_rate: f64,
    /// STDP learning rate.
    pub stdp_rate: f64,
    /// Probability that an excitatory weight exists.
    pub p_exc: f64,
    /// Probability that an inhibitory weight exists.
    pub p_inh: f64,
    /// Spike forcing (output layer) instead of plain STDP (feature layer).
    pub spike_forcing: bool,
}

/// A layer being trained.
#[derive(Debug, Clone)]
pub struct Layer {
    /// Configuration.
    pub config: LayerConfig,
    /// Weights, row-major [n_out, n_in].
    pub w: Vec<f32>,
    /// Sign of each weight, fixed at initialisation: 1 excitatory, -1 inhibitory, 0 none.
    pub sign: Vec<i8>,
    /// Thresholds.
    pub thr: Vec<f32>,
    /// Target firing rates.
    pub fire: Vec<f32>,
    has_rate: bool,
    has_weights: bool,
    eta_ip: f32,
    eta_stdp: f32,
}

/// Upstream `addWeights`: normal(mean, 1/6) weights of one sign, each kept with
/// probability `p`, all divided by the L1 norm of the last row (or 1 if it is zero).
fn signed_weights(rng: &mut Rng, n_out: usize, n_in: usize, excitatory: bool, p: f64) -> Vec<f32> {
    let mean = if excitatory { 0.5 } else { -0.5 };
    let mut w: Vec<f32> = (0..n_out * n_in)
        .map(|_| {
            let v = (mean + rng.standard_normal() / 6.0) as f32;
            if (excitatory && v < 0.0) || (!excitatory && v > 0.0) {
                0.0
            } else {
                v
            }
        })
        .collect();
    for v in w.iter_mut() {
        if rng.uniform_f64() > p {
            *v = 0.0;
        }
    }
    let last = &w[(n_out - 1) * n_in..];
    let norm: f32 = last.iter().map(|v| v.abs()).sum();
    let norm = if norm == 0.0 { 1.0 } else { norm };
    w.iter_mut().for_each(|v| *v /= norm);
    w
}

impl Layer {
    /// Initialises a layer (upstream `SNNLayer.__init__`): thresholds, rates, then the
    /// excitatory and inhibitory weights, in that order of random draws.
    pub fn new(config: LayerConfig, rng: &mut Rng) -> Self {
        let (n_in, n_out) = (config.n_in, config.n_out);
        let (tl, th) = config.thr_range;
        let thr = (0..n_out)
            .map(|_| (tl + (th - tl) * f64::from(rng.uniform_f32())) as f32)
            .collect();
        let (fl, fh) = config.fire_range;
        let fire: Vec<f32> = if fl == 0.0 && fh == 0.0 {
            vec![0.0; n_out]
        } else {
            let step = (fh - fl) / n_out as f64;
            (0..n_out)
                .map(|i| (fl + step * (i + 1) as f64) as f32)
                .collect()
        };
        let exc = signed_weights(rng, n_out, n_in, true, config.p_exc);
        let inh = signed_weights(rng, n_out, n_in, false, config.p_inh);
        let w: Vec<f32> = exc.iter().zip(&inh).map(|(a, b)| a + b).collect();
        let sign: Vec<i8> = w
            .iter()
            .map(|&v| (v > 0.0) as i8 - (v < 0.0) as i8)
            .collect();
        Self {
            has_rate: fire[0] > 0.0,
            has_weights: sign.iter().any(|&s| s != 0),
            fire,
            thr,
            w,
            sign,
            eta_ip: config.ip_rate as f32,
            eta_stdp: config.stdp_rate as f32,
            config,
        }
    }

    /// The clamped forward pass used in training: `clamp(W·pre − thr, 0, 1)`.
    pub fn forward_clamped(&self, pre: &[f32]) -> Vec<f32> {
        self.w
            .chunks(self.config.n_in)
            .zip(&self.thr)
            .map(|(row, &t)| (dot(row, pre) - t).clamp(0.0, 1.0))
            .collect()
    }

    /// One training step on input `pre` (the previous layer's clamped output). `label` is
    /// the forced neuron and `prev_fire` the previous layer's target rates (spike forcing).
    fn step(&mut self, pre: &[f32], label: usize, prev_fire: Option<&[f32]>) {
        let n_in = self.config.n_in;
        let forcing = self.config.spike_forcing;
        let mpre: Vec<f32> = match (forcing, prev_fire) {
            (true, Some(f)) => pre.iter().zip(f).map(|(p, f)| p / f).collect(),
            _ => pre.to_vec(),
        };
        let (eta_ip, eta_stdp) = (self.eta_ip, self.eta_stdp);
        let (has_rate, homeostasis) = (self.has_rate, self.has_weights && eta_stdp != 0.0);
        self.w
            .par_chunks_mut(n_in)
            .zip(self.sign.par_chunks(n_in))
            .zip(self.thr.par_iter_mut())
            .zip(self.fire.par_iter())
            .enumerate()
            .with_min_len(8)
            .for_each(|(j, (((row, sign), thr), &fire))| {
                let noclp = dot(row, pre);
                let post = (noclp - *thr).clamp(0.0, 1.0);
                // The forcing target (`layer.x`): 0.5 for the label, else 0; always 0 for STDP.
                let target = if forcing && j == label { 0.5f32 } else { 0.0 };
                // One fused pass per row: learning rule, sign clamp, homeostasis. Signs are
                // -1/0/1, so multiplying by them (or their square) is exact and the pass is
                // branch-free; a missing synapse (sign 0) gets +0 and a [0, 0] clamp.
                let xdiff = (target - post).clamp(0.0, 1.0);
                let stdp = 0.5 - post;
                let homeo = if homeostasis { 1.0f32 } else { 0.0 };
                for (((w, &s), &p), &m) in row.iter_mut().zip(sign).zip(pre).zip(&mpre) {
                    let s = f32::from(s);
                    let delta = if forcing {
                        // Same `+` sign on both kinds of synapse (upstream's
                        // `(-pre·post)·(-eta)` for inhibitory entries).
                        (s * s) * ((m * xdiff) * eta_stdp)
                    } else if p > 0.0 && post > 0.0 {
                        s * (stdp * eta_stdp)
                    } else {
                        0.0
                    };
                    let (pos, neg) = (s.max(0.0), s.min(0.0));
                    let lo = pos * 1e-6 + neg * 10.0;
                    let hi = pos * 10.0 + neg * 1e-6;
                    let v = (*w + delta).clamp(lo, hi);
                    *w = v + homeo * (((noclp * v.min(0.0)) * eta_stdp) * 50.0);
                }
                if has_rate && eta_ip > 0.0 {
                    *thr += eta_ip * (target - fire);
                    if *thr < 0.0 {
                        *thr = 0.0;
                    }
                }
            });
    }

    /// Trains on `inputs` for `epochs` (a fresh shuffle per epoch; sample `k` is forced
    /// towards output `k`), annealing the rates every 10 steps over `T = n × epochs`.
    pub fn train(
        &mut self,
        inputs: &[Vec<f32>],
        epochs: u32,
        prev_fire: Option<&[f32]>,
        rng: &mut Rng,
    ) {
        let total = inputs.len() as u64 * u64::from(epochs);
        let init_stdp = self.config.stdp_rate as f32;
        let init_ip = init_stdp * 2.0;
        let mut step: u64 = 0;
        let mut order: Vec<usize> = (0..inputs.len()).collect();
        for _ in 0..epochs {
            rng.shuffle(&mut order);
            for &k in &order {
                self.step(&inputs[k], k, prev_fire);
                if step.is_multiple_of(10) {
                    let pt = ((total - step) as f64 / total as f64).powi(2) as f32;
                    self.eta_ip = init_ip * pt;
                    self.eta_stdp = init_stdp * pt;
                }
                step += 1;
            }
        }
    }
}

/// f32 dot product with eight partial sums (a fixed order, so results are reproducible).
fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let chunks = a.len() / 8;
    for c in 0..chunks {
        for l in 0..8 {
            acc[l] += a[c * 8 + l] * b[c * 8 + l];
        }
    }
    let mut tail = 0.0f32;
    for i in chunks * 8..a.len() {
        tail += a[i] * b[i];
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// Everything training needs besides the inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainingConfig {
    /// Feature layer.
    pub feature: LayerConfig,
    /// Output layer.
    pub output: LayerConfig,
    /// Feature layer epochs.
    pub epoch_feat: u32,
    /// Output layer epochs.
    pub epoch_out: u32,
}

/// Trains a model on the training inputs of the reference places (one per output neuron).
/// Both layers are initialised first (as upstream's constructor does), then trained in turn.
pub fn train(inputs: &[Vec<f32>], config: &TrainingConfig, rng: &mut Rng) -> LensModel {
    let mut feature = Layer::new(config.feature, rng);
    let mut output = Layer::new(config.output, rng);
    feature.train(inputs, config.epoch_feat, None, rng);
    let hidden: Vec<Vec<f32>> = inputs.iter().map(|x| feature.forward_clamped(x)).collect();
    output.train(&hidden, config.epoch_out, Some(&feature.fire), rng);
    LensModel {
        n_input: config.feature.n_in,
        n_feature: config.feature.n_out,
        n_output: config.output.n_out,
        w_feature: feature.w,
        thr_feature: feature.thr,
        w_output: output.w,
        thr_output: output.thr,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dot_matches_a_plain_sum_on_exact_values() {
        let a: Vec<f32> = (0..19).map(|i| i as f32 * 0.5).collect();
        let b: Vec<f32> = (0..19).map(|i| (i % 3) as f32).collect();
        let naive: f32 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
        assert_eq!(dot(&a, &b), naive);
    }

    fn tiny(n_in: usize, n_out: usize, w: Vec<f32>, forcing: bool) -> Layer {
        let cfg = LayerConfig {
            n_in,
            n_out,
            thr_range: (0.0, 0.0),
            fire_range: (0.4, 0.6),
            ip_rate: 0.02,
            stdp_rate: 0.01,
            p_exc: 1.0,
            p_inh: 1.0,
            spike_forcing: forcing,
        };
        let mut l = Layer::new(cfg, &mut Rng::new(1, 1));
        l.sign = w
            .iter()
            .map(|&v| (v > 0.0) as i8 - (v < 0.0) as i8)
            .collect();
        l.has_weights = true;
        l.w = w;
        l
    }

    /// One step of each rule, recomputed entry by entry from UPSTREAM.md MM1.4.
    #[test]
    fn one_stdp_step_matches_the_rule() {
        let w0 = vec![0.5f32, -0.25, 0.0, 0.75, 0.5, -0.5];
        let mut l = tiny(3, 2, w0.clone(), false);
        l.thr = vec![0.1, 0.2];
        let (fire, eta, eta_ip) = (l.fire.clone(), l.eta_stdp, l.eta_ip);
        let pre = [1.0f32, 0.5, 0.0];
        l.step(&pre, 0, None);
        for j in 0..2 {
            let row = &w0[j * 3..j * 3 + 3];
            let noclp = row[0] * pre[0] + row[1] * pre[1] + row[2] * pre[2];
            let post = (noclp - [0.1f32, 0.2][j]).clamp(0.0, 1.0);
            for i in 0..3 {
                let mut w = row[i];
                if pre[i] > 0.0 && post > 0.0 {
                    if w > 0.0 {
                        w += (0.5 - post) * eta;
                    } else if w < 0.0 {
                        w -= (0.5 - post) * eta;
                    }
                }
                if w0[j * 3 + i] > 0.0 {
                    w = w.clamp(1e-6, 10.0);
                } else if w0[j * 3 + i] < 0.0 {
                    w = w.clamp(-10.0, -1e-6);
                }
                w += ((noclp * w.min(0.0)) * eta) * 50.0;
                assert_eq!(l.w[j * 3 + i], w, "w[{j}][{i}]");
            }
            // The feature layer's target stays 0: ITP only lowers thresholds, floored at 0.
            let thr = ([0.1f32, 0.2][j] + eta_ip * (0.0 - fire[j])).max(0.0);
            assert_eq!(l.thr[j], thr);
        }
        assert_eq!(l.w[2], 0.0, "a missing synapse stays missing");
    }

    #[test]
    fn one_spike_forcing_step_matches_the_rule() {
        let w0 = vec![0.25f32, -0.5, 0.125, 0.5, -0.25, -0.125];
        let mut l = tiny(2, 3, w0.clone(), true);
        l.thr = vec![0.0, 0.1, 0.3];
        l.fire = vec![0.5; 3];
        let (eta, eta_ip) = (l.eta_stdp, l.eta_ip);
        let pre = [0.5f32, 1.0];
        let prev_fire = [0.4f32, 0.5];
        let label = 1;
        l.step(&pre, label, Some(&prev_fire));
        for j in 0..3 {
            let row = &w0[j * 2..j * 2 + 2];
            let noclp = row[0] * pre[0] + row[1] * pre[1];
            let post = (noclp - [0.0f32, 0.1, 0.3][j]).clamp(0.0, 1.0);
            let target = if j == label { 0.5f32 } else { 0.0 };
            let xdiff = (target - post).clamp(0.0, 1.0);
            for i in 0..2 {
                // Both signs move by +eta·(pre/fire)·xdiff, then clamp, then homeostasis.
                let mut w = row[i] + ((pre[i] / prev_fire[i]) * xdiff) * eta;
                w = if row[i] > 0.0 {
                    w.clamp(1e-6, 10.0)
                } else {
                    w.clamp(-10.0, -1e-6)
                };
                w += ((noclp * w.min(0.0)) * eta) * 50.0;
                assert_eq!(l.w[j * 2 + i], w, "w[{j}][{i}]");
            }
            let thr = ([0.0f32, 0.1, 0.3][j] + eta_ip * (target - 0.5)).max(0.0);
            assert_eq!(l.thr[j], thr, "thr[{j}]");
        }
        // Only the forced neuron gets xdiff > 0; its weights moved.
        assert_ne!(l.w[2], w0[2]);
    }

    #[test]
    fn initial_weights_follow_addweights() {
        let cfg = LayerConfig {
            n_in: 50,
            n_out: 40,
            thr_range: (0.0, 0.75),
            fire_range: (0.4, 0.6),
            ip_rate: 0.02,
            stdp_rate: 0.01,
            p_exc: 0.35,
            p_inh: 0.75,
            spike_forcing: false,
        };
        let l = Layer::new(cfg, &mut Rng::new(5, 1));
        assert!(l.thr.iter().all(|&t| (0.0..0.75).contains(&t)));
        assert!((l.fire[0] - 0.405).abs() < 1e-6 && (l.fire[39] - 0.6).abs() < 1e-6);
        let pos = l.sign.iter().filter(|&&s| s > 0).count() as f64 / 2000.0;
        let neg = l.sign.iter().filter(|&&s| s < 0).count() as f64 / 2000.0;
        // About p_exc·(1 − p_inh) + overlaps won by the excitatory side, and vice versa.
        assert!(
            pos > 0.1 && pos < 0.45 && neg > 0.45 && neg < 0.85,
            "{pos} {neg}"
        );
    }
}
