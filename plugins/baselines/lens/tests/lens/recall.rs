//! On a synthetic route (query = reference places plus noise) LENS finds the right place far
//! more often than chance.

use eventlab_baseline_lens::run;

use crate::support::{recall_at_1, small_params, synthetic_route};

#[test]
fn recall_at_1_is_far_above_chance() {
    let n = 16;
    let (mut reference, mut query) = synthetic_route(n, 24, 5);
    let params = eventlab_baseline_lens::LensParams {
        dims: [12, 12],
        timebin: 100,
        epoch_feat: 20,
        epoch_out: 20,
        ..small_params()
    };
    let out = run(&mut reference, &mut query, &params, None).unwrap();
    let r1 = recall_at_1(&out.raw.data, out.raw.n_ref, out.raw.n_query);
    let chance = 1.0 / n as f64;
    assert!(r1 >= 0.75, "Recall@1 {r1} (chance {chance})");
    // The sequence-filtered matrix: complete runs of 3, labelled with the centre place.
    let seq = out.sequence.unwrap();
    assert_eq!((seq.n_ref, seq.n_query), (n - 2, n - 2));
    assert_eq!(seq.ref_place_ids, (1..n as u32 - 1).collect::<Vec<_>>());
    assert_eq!(
        seq.query_place_ids,
        (1001..1000 + n as u32 - 1).collect::<Vec<_>>()
    );
    let r1_seq = recall_at_1(&seq.data, seq.n_ref, seq.n_query);
    assert!(r1_seq >= 0.75, "sequence Recall@1 {r1_seq}");
}
