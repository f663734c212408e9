//! The synthetic traverses behave like real ones under the simplest count-frame method
//! (pooled count frames, SAD matcher, Recall@1 against true positions): a random matrix is
//! far worse than count frames, longer time windows help, night is harder than day. These
//! are the orderings the Event-LAB paper reports on real data; each assertion can fail.
//!
//! The full 1 km presets are used (not a shortened route) so that Recall@1 at 1000 ms rests
//! on ~70 queries rather than ~35.

mod common;
use common::*;

/// Ground-truth tolerance, metres.
const TOL_M: f64 = 25.0;

#[test]
fn count_frames_beat_random_longer_windows_help_and_night_is_harder() {
    let windows = [100, 1000];
    let (day, day_drive) = frames_of(&preset("day", None), &windows);
    let (day2, day2_drive) = frames_of(&preset("day2", None), &windows);
    let (night, night_drive) = frames_of(&preset("night", None), &windows);
    let mut r_day2 = Vec::new();
    let mut r_night = Vec::new();
    let mut r_random = Vec::new();
    for i in 0..windows.len() {
        let rp = positions(&day[i], &day_drive);
        let qp = positions(&day2[i], &day2_drive);
        let np = positions(&night[i], &night_drive);
        r_day2.push(recall_at_1(&sad_matrix(&day[i], &day2[i]), &rp, &qp, TOL_M));
        r_night.push(recall_at_1(
            &sad_matrix(&day[i], &night[i]),
            &rp,
            &np,
            TOL_M,
        ));
        r_random.push(recall_at_1(
            &random_matrix(rp.len(), qp.len(), 7),
            &rp,
            &qp,
            TOL_M,
        ));
        println!(
            "window {:>4} ms ({} refs): R@1 day2 {:.3}, night {:.3}, random {:.3}",
            windows[i],
            rp.len(),
            r_day2[i],
            r_night[i],
            r_random[i]
        );
    }
    for i in 0..windows.len() {
        assert!(r_random[i] < 0.1, "random matrix scores {:.3}", r_random[i]);
        assert!(
            r_day2[i] > 5.0 * r_random[i].max(0.02),
            "count frames {:.3} vs random {:.3}",
            r_day2[i],
            r_random[i]
        );
        assert!(
            r_night[i] + 0.15 < r_day2[i],
            "night {:.3} is not harder than day {:.3}",
            r_night[i],
            r_day2[i]
        );
    }
    assert!(
        r_day2[1] >= r_day2[0] + 0.05,
        "1000 ms ({:.3}) does not beat 100 ms ({:.3})",
        r_day2[1],
        r_day2[0]
    );
}
