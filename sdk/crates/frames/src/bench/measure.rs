//! Timing of benchmark steps: the fastest of several runs, with the CPU time of that run and
//! the largest peak memory of all of them.
//!
//! Why round-robin: on a shared 2-core machine a slow spell (another tenant, the kernel
//! reclaiming memory) lasts about as long as a few runs. Timing one step's repeats back to
//! back lets such a spell fall on one step only, and the ratios between steps — the
//! numbers the goals are stated in — then move by a third between two benchmark runs.
//! Running every step once per round, the first step of each round rotating, spreads any
//! spell over all of them alike.

use std::time::Instant;

use super::memory;
use crate::FramesError;

/// A measured step: the fastest wall time of the repeats (the least disturbed by other
/// load on the machine), the CPU time of that same run, and the largest peak memory.
pub(super) struct Measured<T> {
    pub(super) seconds: f64,
    pub(super) cpu_s: Option<f64>,
    pub(super) rss: Option<f64>,
    pub(super) out: T,
}

impl<T> Measured<T> {
    /// Keeps the faster of `self` and `run`, with the larger peak memory of both.
    fn best_with(self, run: Measured<T>) -> Measured<T> {
        let rss = self.rss.into_iter().chain(run.rss).reduce(f64::max);
        if self.seconds <= run.seconds {
            Measured { rss, ..self }
        } else {
            Measured { rss, ..run }
        }
    }
}

/// Runs `f` once, with the peak-RSS counter reset first.
fn time_once<T>(f: impl FnOnce() -> Result<T, FramesError>) -> Result<Measured<T>, FramesError> {
    let resettable = memory::reset_peak_rss();
    let cpu0 = memory::process_cpu_s();
    let t0 = Instant::now();
    let out = f()?;
    let seconds = t0.elapsed().as_secs_f64();
    let cpu_s = match (cpu0, memory::process_cpu_s()) {
        (Some(a), Some(b)) => Some(b - a),
        _ => None,
    };
    let rss = if resettable {
        memory::peak_rss_mib()
    } else {
        None
    };
    Ok(Measured {
        seconds,
        cpu_s,
        rss,
        out,
    })
}

/// A step timed with others.
pub(super) type Step<'a, T> = Box<dyn FnMut() -> Result<T, FramesError> + 'a>;

/// Runs every step `repeats` times, round-robin (see the module doc): round `r` starts
/// at step `r % steps.len()`. Returns each step's [`Measured`], in the order of `steps`.
pub(super) fn measure_round_robin<T>(
    repeats: usize,
    steps: &mut [Step<'_, T>],
) -> Result<Vec<Measured<T>>, FramesError> {
    let n = steps.len();
    let mut best: Vec<Option<Measured<T>>> = (0..n).map(|_| None).collect();
    for round in 0..repeats.max(1) {
        for i in (0..n).map(|j| (round + j) % n) {
            let run = time_once(&mut steps[i])?;
            best[i] = Some(match best[i].take() {
                Some(b) => b.best_with(run),
                None => run,
            });
        }
    }
    best.into_iter()
        .map(|m| m.ok_or_else(|| FramesError::InvalidParams("no repeat ran".into())))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;

    #[test]
    fn round_robin_rotates_the_first_step_and_keeps_each_steps_output() {
        let order = RefCell::new(Vec::new());
        let mut steps: Vec<Step<'_, usize>> = (0..3)
            .map(|i| -> Step<'_, usize> {
                let order = &order;
                Box::new(move || {
                    order.borrow_mut().push(i);
                    Ok(i * 10)
                })
            })
            .collect();
        let measured = measure_round_robin(3, &mut steps).unwrap();
        assert_eq!(*order.borrow(), [0, 1, 2, 1, 2, 0, 2, 0, 1]);
        let outs: Vec<usize> = measured.iter().map(|m| m.out).collect();
        assert_eq!(outs, [0, 10, 20]);
    }

    #[test]
    fn the_fastest_run_is_kept_with_the_largest_peak() {
        let a = Measured {
            seconds: 2.0,
            cpu_s: Some(2.0),
            rss: Some(50.0),
            out: 'a',
        };
        let b = Measured {
            seconds: 1.0,
            cpu_s: Some(1.5),
            rss: Some(10.0),
            out: 'b',
        };
        let best = a.best_with(b);
        assert_eq!(
            (best.seconds, best.cpu_s, best.rss, best.out),
            (1.0, Some(1.5), Some(50.0), 'b')
        );
    }

    #[test]
    fn a_failing_step_fails_the_measurement() {
        let mut steps: Vec<Step<'_, ()>> = vec![
            Box::new(|| Ok(())),
            Box::new(|| Err(FramesError::InvalidParams("x".into()))),
        ];
        assert!(measure_round_robin(2, &mut steps).is_err());
    }
}
