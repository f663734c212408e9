//! Training reproduces the properties upstream's rules guarantee (UPSTREAM.md MM1.4).

use eventlab_baseline_lens::pipeline::{sample_traverse, training_config};
use eventlab_baseline_lens::preprocess::training_input;
use eventlab_baseline_lens::rng::{Rng, STREAM_TRAINING};
use eventlab_baseline_lens::train::{train, Layer};
use eventlab_baseline_lens::train_on;

use crate::support::{small_params, synthetic_route};

#[test]
fn thresholds_reach_zero_and_weight_signs_hold() {
    let (mut reference, _) = synthetic_route(10, 16, 3);
    // 10 places x 40 epochs = 400 steps: enough for ITP to pull every threshold (initially
    // up to 0.75) down to 0 under the annealed rate 0.02·((T-t)/T)² with targets >= 0.4.
    let params = eventlab_baseline_lens::LensParams {
        epoch_feat: 40,
        epoch_out: 40,
        ..small_params()
    };
    let sampled = sample_traverse(&mut reference, &params, "reference").unwrap();
    let inputs: Vec<Vec<f32>> = sampled.pixels.iter().map(|p| training_input(p)).collect();
    let config = training_config(&params, sampled.grid.n_inputs(), inputs.len());

    // Train the layers by hand, keeping their initial weights.
    let mut rng = Rng::new(params.seed(), STREAM_TRAINING);
    let mut feature = Layer::new(config.feature, &mut rng);
    let mut output = Layer::new(config.output, &mut rng);
    let (w_f0, w_o0) = (feature.w.clone(), output.w.clone());
    assert!(feature.thr.iter().any(|&t| t > 0.1) && output.thr.iter().any(|&t| t > 0.1));
    feature.train(&inputs, params.epoch_feat, None, &mut rng);
    let hidden: Vec<Vec<f32>> = inputs.iter().map(|x| feature.forward_clamped(x)).collect();
    output.train(&hidden, params.epoch_out, Some(&feature.fire), &mut rng);

    // ITP drives both layers' thresholds to exactly 0 (the shipped model's all-zero thr).
    assert!(feature.thr.iter().all(|&t| t == 0.0), "{:?}", feature.thr);
    assert!(output.thr.iter().all(|&t| t == 0.0), "{:?}", output.thr);

    for (w0, w) in [(&w_f0, &feature.w), (&w_o0, &output.w)] {
        let mut changed = 0;
        for (&a, &b) in w0.iter().zip(w.iter()) {
            if a == 0.0 {
                assert_eq!(b, 0.0, "a zero weight changed");
            } else if a > 0.0 {
                assert!(
                    (1e-6..=10.0).contains(&b),
                    "excitatory weight left [1e-6, 10]: {b}"
                );
            } else {
                assert!(b < 0.0, "inhibitory weight changed sign: {a} -> {b}");
            }
            changed += usize::from(a != b);
        }
        assert!(
            changed > w0.len() / 10,
            "training changed only {changed} of {} weights",
            w0.len()
        );
    }
    // Both layers have both kinds of synapse (feature p = 0.35/0.75; output p = 1/1).
    assert!(feature.sign.iter().any(|&s| s > 0) && feature.sign.iter().any(|&s| s < 0));
    assert!(output.sign.iter().any(|&s| s > 0) && output.sign.iter().any(|&s| s < 0));

    // The library's `train` is exactly this sequence of draws and updates.
    let model = train(
        &inputs,
        &config,
        &mut Rng::new(params.seed(), STREAM_TRAINING),
    );
    assert_eq!(model.w_feature, feature.w);
    assert_eq!(model.w_output, output.w);
    assert_eq!(model, train_on(&sampled, &params).unwrap());
    assert_eq!(
        (model.n_input, model.n_feature, model.n_output),
        (64, 128, 10)
    );
}
