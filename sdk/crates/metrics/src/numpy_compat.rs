//! The few NumPy numerics the PR curve depends on, reproduced operation for operation.
//!
//! Why: the PR-AUC published by Event-LAB is `np.trapz` over points whose thresholds come
//! from `np.linspace`. Floating-point sums depend on the order of additions, and NumPy sums
//! pairwise (blocks of 8 partial sums, halving above 128 elements), not left to right. To
//! report the same digits for the same curve, the same operations run here in the same
//! order. The orders were checked against NumPy 1.26 and 2.4 by `tests/fixtures/
//! make_numpy_golden.py`, whose output the test `numpy_golden` compares bit for bit.

/// `np.linspace(start, stop, num)` in float64 (endpoint included): `i * step + start` with
/// `step = (stop - start) / (num - 1)`, the last value set to `stop`, and the `step == 0`
/// special case computed as `(i / (num - 1)) * delta + start`, as NumPy does.
pub fn linspace(start: f64, stop: f64, num: usize) -> Vec<f64> {
    if num == 0 {
        return Vec::new();
    }
    if num == 1 {
        // NumPy: div = 0, step undefined, y = [0] * delta + start.
        return vec![0.0 * (stop - start) + start];
    }
    let div = (num - 1) as f64;
    let delta = stop - start;
    let step = delta / div;
    let mut y: Vec<f64> = if step == 0.0 {
        (0..num).map(|i| (i as f64 / div) * delta + start).collect()
    } else {
        (0..num).map(|i| i as f64 * step + start).collect()
    };
    y[num - 1] = stop;
    y
}

/// NumPy's pairwise summation of float64 (`np.add.reduce` on a contiguous 1-D array,
/// starting from the identity 0).
pub fn pairwise_sum(values: &[f64]) -> f64 {
    0.0 + pairwise_block(values)
}

/// NumPy's `pairwise_sum` kernel: sequential below 8 elements, 8 interleaved partial sums up
/// to 128, otherwise split in two halves whose boundary is a multiple of 8.
fn pairwise_block(a: &[f64]) -> f64 {
    const BLOCK: usize = 128;
    let n = a.len();
    if n < 8 {
        let mut res = 0.0;
        for &v in a {
            res += v;
        }
        res
    } else if n <= BLOCK {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - (n % 8) {
            for (acc, &v) in r.iter_mut().zip(&a[i..i + 8]) {
                *acc += v;
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &a[i..] {
            res += v;
        }
        res
    } else {
        let mut n2 = n / 2;
        n2 -= n2 % 8;
        pairwise_block(&a[..n2]) + pairwise_block(&a[n2..])
    }
}

/// `np.trapz(y, x)` (`np.trapezoid` in NumPy 2): `sum(diff(x) * (y[1:] + y[:-1]) / 2.0)`
/// with NumPy's pairwise sum. Fewer than two points give 0. `x` and `y` must have the same
/// length.
pub fn trapezoid(y: &[f64], x: &[f64]) -> f64 {
    debug_assert_eq!(x.len(), y.len());
    let n = x.len().min(y.len());
    if n < 2 {
        return 0.0;
    }
    let terms: Vec<f64> = (0..n - 1)
        .map(|i| (x[i + 1] - x[i]) * (y[i + 1] + y[i]) / 2.0)
        .collect();
    pairwise_sum(&terms)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_endpoints_and_small_cases() {
        assert_eq!(linspace(1.0, 0.0, 5), vec![1.0, 0.75, 0.5, 0.25, 0.0]);
        assert_eq!(linspace(2.0, 2.0, 3), vec![2.0, 2.0, 2.0]);
        assert_eq!(linspace(3.0, 7.0, 1), vec![3.0]);
        assert!(linspace(3.0, 7.0, 0).is_empty());
        let y = linspace(0.9, 0.1, 100);
        assert_eq!((y[0], y[99], y.len()), (0.9, 0.1, 100));
    }

    #[test]
    fn pairwise_sum_differs_from_sequential_where_numpy_does() {
        // 1e16 + 1 + ... : a sequential sum loses every 1.0, the 8-lane sum keeps them in
        // lanes 1..8 (hand-checked: lane 0 holds 1e16, lanes 1..7 hold 1.0 each plus the
        // second round's 1.0 = 2.0 each, 14 in total, plus lane 0's lost ones).
        let mut a = vec![1.0f64; 16];
        a[0] = 1e16;
        let seq: f64 = a.iter().fold(0.0, |s, v| s + v);
        assert_eq!(seq, 1e16);
        assert_eq!(pairwise_sum(&a), 1e16 + 14.0);
        assert_eq!(pairwise_sum(&[]), 0.0);
        assert_eq!(pairwise_sum(&[1.5, 2.5]), 4.0);
    }

    #[test]
    fn trapezoid_of_a_unit_square_and_a_triangle() {
        assert_eq!(trapezoid(&[1.0, 1.0], &[0.0, 1.0]), 1.0);
        assert_eq!(trapezoid(&[0.0, 1.0, 0.0], &[0.0, 1.0, 2.0]), 1.0);
        assert_eq!(trapezoid(&[5.0], &[0.0]), 0.0);
    }
}
