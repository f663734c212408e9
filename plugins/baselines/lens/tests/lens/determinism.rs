//! The same seed gives bit-identical models and matrices; another seed does not.

use eventlab_baseline_lens::{run, LensParams};

use crate::support::{small_params, synthetic_route};

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn same_seed_same_bits() {
    let params = small_params();
    let go = |p: &LensParams| {
        let (mut r, mut q) = synthetic_route(8, 16, 11);
        run(&mut r, &mut q, p, None).unwrap()
    };
    let a = go(&params);
    let b = go(&params);
    assert_eq!(bits(&a.model.w_feature), bits(&b.model.w_feature));
    assert_eq!(bits(&a.model.w_output), bits(&b.model.w_output));
    assert_eq!(bits(&a.raw.data), bits(&b.raw.data));
    let (sa, sb) = (a.sequence.unwrap(), b.sequence.unwrap());
    assert_eq!(bits(&sa.data), bits(&sb.data));
    assert_eq!(a.seed, params.seed());

    // Thread count does not matter (rows are updated independently).
    let single = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| go(&params));
    assert_eq!(bits(&single.model.w_feature), bits(&a.model.w_feature));
    assert_eq!(bits(&single.raw.data), bits(&a.raw.data));

    // Resetting the membranes per frame instead of carrying them is also deterministic,
    // and runs frames in parallel.
    let reset = LensParams {
        carry_membrane: false,
        ..params.clone()
    };
    assert_eq!(bits(&go(&reset).raw.data), bits(&go(&reset).raw.data));

    let other = go(&LensParams {
        seed: Some(params.seed() + 1),
        ..params
    });
    assert_ne!(bits(&other.model.w_feature), bits(&a.model.w_feature));
}
