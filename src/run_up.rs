//! Reading a run-up curve (dynamic coefficient or DTE against pinion speed) as an
//! engineer reads the paper's Figs. 4–6: resonance peaks by prominence, the top
//! critical speed, the maximum amplification and band means. One definition, used by
//! tests/paper.rs, `gearsweep calibrate`'s targets and the docs.
//!
//! - A **peak** is a grid point strictly higher than its left neighbour and at least as
//!   high as its right one (a plateau counts once, at its first point), not at either end
//!   of the grid (an end maximum cannot be told from a curve still rising out of the
//!   range), whose **topographic prominence** is at least `min_prominence`: the height
//!   above the higher of the two lowest points met walking left and right from it until
//!   the curve rises above it (or the grid ends).
//! - The **top critical speed** is the speed of the peak at the highest speed in the
//!   range (the paper's "highest critical speed"), not the tallest one.
//! - The **maximum amplification** is the largest value anywhere in the range.

/// Default minimum prominence of a resonance peak of the dynamic coefficient (−): 0.05,
/// five times the scatter of the shortened runs' peak values between neighbouring
/// 10 rad/s grid points away from resonances (≈ 0.01), half the paper's smallest
/// secondary peak (≈ 0.1 above its surroundings in Fig. 4a).
pub const DEFAULT_MIN_PROMINENCE: f64 = 0.05;

/// One resonance peak of a run-up curve.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Peak {
    /// Grid index.
    pub index: usize,
    /// Pinion speed (rad/s).
    pub speed_rad_s: f64,
    /// Curve value at the peak.
    pub value: f64,
    /// Topographic prominence (curve units).
    pub prominence: f64,
}

/// Peaks of `values` over the ascending `speeds` with prominence ≥ `min_prominence`,
/// ascending in speed. Non-finite values are treated as missing (never a peak, and
/// they break nothing: they are skipped when walking).
pub fn peaks(speeds: &[f64], values: &[f64], min_prominence: f64) -> Vec<Peak> {
    assert_eq!(speeds.len(), values.len(), "one value per speed");
    let pts: Vec<(f64, f64)> = speeds
        .iter()
        .zip(values)
        .filter(|(_, v)| v.is_finite())
        .map(|(&s, &v)| (s, v))
        .collect();
    let n = pts.len();
    let mut out = Vec::new();
    for i in 1..n.saturating_sub(1) {
        let v = pts[i].1;
        if !(v > pts[i - 1].1 && v >= pts[i + 1].1) {
            continue;
        }
        let mut left_min = v;
        for j in (0..i).rev() {
            if pts[j].1 > v {
                break;
            }
            left_min = left_min.min(pts[j].1);
        }
        let mut right_min = v;
        for p in &pts[i + 1..] {
            if p.1 > v {
                break;
            }
            right_min = right_min.min(p.1);
        }
        let prominence = v - left_min.max(right_min);
        if prominence >= min_prominence {
            let index = speeds.iter().position(|&s| s == pts[i].0).unwrap_or(i);
            out.push(Peak {
                index,
                speed_rad_s: pts[i].0,
                value: v,
                prominence,
            });
        }
    }
    out
}

/// The peak at the highest speed (the top critical speed), if any.
pub fn top_peak(speeds: &[f64], values: &[f64], min_prominence: f64) -> Option<Peak> {
    peaks(speeds, values, min_prominence).last().copied()
}

/// The largest finite value (the maximum amplification); NaN when there is none.
pub fn max_value(values: &[f64]) -> f64 {
    values
        .iter()
        .copied()
        .filter(|v| v.is_finite())
        .fold(f64::NAN, f64::max)
}

/// Mean of the finite values at speeds in [lo, hi] (rad/s); NaN when there are none.
pub fn band_mean(speeds: &[f64], values: &[f64], lo: f64, hi: f64) -> f64 {
    let (s, n) = speeds
        .iter()
        .zip(values)
        .filter(|(w, v)| **w >= lo && **w <= hi && v.is_finite())
        .fold((0.0, 0usize), |(s, n), (_, v)| (s + v, n + 1));
    if n == 0 {
        f64::NAN
    } else {
        s / n as f64
    }
}

/// Largest dynamic coefficient over the gauges of one case (NaN when none is finite).
pub fn gauge_max(dynamic_coefficient: &[f64]) -> f64 {
    max_value(dynamic_coefficient)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prominence_and_top_peak() {
        // Hand-built curve: peaks at 2 (1.6, prominence 1.6 − 1.0), 5 (1.2, a shoulder of
        // 0.03 above 1.17: dropped), 7 (1.4, base max(1.0, 1.1) = 1.1 → 0.3); the end rise at 9 is
        // no peak.
        let s: Vec<f64> = (0..10).map(|i| i as f64 * 10.0).collect();
        let v = [1.0, 1.2, 1.6, 1.0, 1.18, 1.2, 1.17, 1.4, 1.1, 1.5];
        let p = peaks(&s, &v, 0.05);
        assert_eq!(p.iter().map(|p| p.index).collect::<Vec<_>>(), vec![2, 7]);
        assert!((p[0].prominence - 0.6).abs() < 1e-12);
        assert!((p[1].prominence - 0.3).abs() < 1e-12);
        assert_eq!(top_peak(&s, &v, 0.05).unwrap().speed_rad_s, 70.0);
        assert_eq!(max_value(&v), 1.6);
        assert!((band_mean(&s, &v, 30.0, 50.0) - (1.0 + 1.18 + 1.2) / 3.0).abs() < 1e-12);
    }
}
