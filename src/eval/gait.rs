//! Gait metrics from per-foot contact time series (contact = ground force above a threshold),
//! sampled every policy step.
//!
//! - **duty factor**: fraction of samples a foot is in contact.
//! - **touchdown**: a sample where a foot's contact turns on (after short flickers are
//!   removed, see [`debounce`]).
//! - **phase** of foot i, in cycles relative to foot 0: every touchdown of foot i that falls in
//!   a stride of foot 0 (between two consecutive touchdowns of foot 0, at t0 and t1) gives a
//!   sample (t - t0) / (t1 - t0), i.e. the touchdown time modulo foot 0's stride period. The
//!   phase is the circular mean of the samples; its concentration (mean resultant length, 1 =
//!   every stride alike, 0 = no consistent phase) says how regular it is. Foot 0's phase is 0.
//! - **group phase spread**: the largest circular distance between the phases of two feet of
//!   the same gait group (0 for a perfect tripod or trot), the largest over all groups.
//! - **group offset**: the circular distance between the circular mean phases of two groups
//!   (0.5 for a perfect tripod or trot); with more than two groups, the smallest pairwise one.
//!
//! Circular distances are in [0, 0.5] cycles. Metrics that cannot be computed (a foot that
//! never lifts, fewer than two touchdowns of foot 0) are `None`.

use std::f64::consts::TAU;

/// Fraction of samples in contact (0 for an empty series).
pub fn duty_factor(contact: &[bool]) -> f64 {
    if contact.is_empty() {
        return 0.0;
    }
    contact.iter().filter(|&&c| c).count() as f64 / contact.len() as f64
}

/// Removes runs (of contact or of swing) shorter than `min_run` samples that lie strictly
/// inside the series, by giving them the value around them: a one-sample flicker of the force
/// across the threshold is no step. `min_run` <= 1 leaves the series as is.
pub fn debounce(contact: &[bool], min_run: usize) -> Vec<bool> {
    let mut out = contact.to_vec();
    if min_run <= 1 || out.len() < 3 {
        return out;
    }
    // Shortest runs first, so a flicker inside a flicker resolves sensibly; repeat until stable.
    for len in 1..min_run {
        let mut i = 0;
        while i < out.len() {
            let mut j = i;
            while j < out.len() && out[j] == out[i] {
                j += 1;
            }
            if i > 0 && j < out.len() && j - i <= len {
                let v = !out[i];
                out[i..j].fill(v);
                // Re-scan from the start of the merged run.
                let mut k = i;
                while k > 0 && out[k - 1] == v {
                    k -= 1;
                }
                i = k;
                continue;
            }
            i = j;
        }
    }
    out
}

/// Sample indices where contact turns on (not counting a series that starts in contact).
pub fn touchdowns(contact: &[bool]) -> Vec<usize> {
    (1..contact.len())
        .filter(|&k| contact[k] && !contact[k - 1])
        .collect()
}

/// Circular distance between two phases in cycles, in [0, 0.5].
pub fn circular_distance(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

/// Circular mean of phases in cycles, in [0, 1), and the mean resultant length in [0, 1].
/// `None` for no samples or samples that cancel out exactly.
pub fn circular_mean(phases: &[f64]) -> Option<(f64, f64)> {
    if phases.is_empty() {
        return None;
    }
    let (s, c) = phases.iter().fold((0.0, 0.0), |(s, c), p| {
        (s + (TAU * p).sin(), c + (TAU * p).cos())
    });
    let n = phases.len() as f64;
    let r = (s * s + c * c).sqrt() / n;
    if r < 1e-9 {
        return None;
    }
    Some(((s.atan2(c) / TAU).rem_euclid(1.0), r))
}

/// Per foot, the phase samples of its touchdowns relative to foot 0's strides (see the module
/// documentation). `contacts` is `[feet][samples]`, already debounced.
pub fn phase_samples(contacts: &[Vec<bool>]) -> Vec<Vec<f64>> {
    let Some(reference) = contacts.first() else {
        return Vec::new();
    };
    let td0 = touchdowns(reference);
    contacts
        .iter()
        .map(|c| {
            let mut out = Vec::new();
            for t in touchdowns(c) {
                // The stride of foot 0 containing t: td0[k] <= t < td0[k + 1].
                let k = td0.partition_point(|&s| s <= t);
                if k == 0 || k >= td0.len() {
                    continue;
                }
                let (t0, t1) = (td0[k - 1], td0[k]);
                out.push((t - t0) as f64 / (t1 - t0) as f64);
            }
            out
        })
        .collect()
}

/// Median of the intervals between consecutive touchdowns over all feet, in samples.
pub fn stride_samples(contacts: &[Vec<bool>]) -> Option<f64> {
    let mut intervals: Vec<usize> = contacts
        .iter()
        .flat_map(|c| {
            let td = touchdowns(c);
            td.windows(2).map(|w| w[1] - w[0]).collect::<Vec<_>>()
        })
        .collect();
    if intervals.is_empty() {
        return None;
    }
    intervals.sort_unstable();
    let n = intervals.len();
    Some(if n % 2 == 1 {
        intervals[n / 2] as f64
    } else {
        0.5 * (intervals[n / 2 - 1] + intervals[n / 2]) as f64
    })
}

/// Largest circular distance between two feet of one group, over all groups; `None` if a
/// grouped foot has no phase.
pub fn group_phase_spread(phase: &[Option<f64>], groups: &[Vec<usize>]) -> Option<f64> {
    let mut worst: f64 = 0.0;
    for g in groups {
        for (a, &i) in g.iter().enumerate() {
            for &j in &g[a + 1..] {
                worst = worst.max(circular_distance(phase[i]?, phase[j]?));
            }
        }
    }
    Some(worst)
}

/// Circular distance between the mean phases of two groups (the smallest pairwise one with
/// more groups); `None` with fewer than two groups or a grouped foot without a phase.
pub fn group_offset(phase: &[Option<f64>], groups: &[Vec<usize>]) -> Option<f64> {
    if groups.len() < 2 {
        return None;
    }
    let means: Vec<f64> = groups
        .iter()
        .map(|g| {
            let p: Option<Vec<f64>> = g.iter().map(|&i| phase[i]).collect();
            circular_mean(&p?).map(|(m, _)| m)
        })
        .collect::<Option<_>>()?;
    let mut best = f64::INFINITY;
    for a in 0..means.len() {
        for b in a + 1..means.len() {
            best = best.min(circular_distance(means[a], means[b]));
        }
    }
    Some(best)
}

/// Every gait metric of one or more contact windows (say, one per command, transients cut).
#[derive(Debug, Clone, PartialEq)]
pub struct GaitMetrics {
    /// Per foot.
    pub duty_factor: Vec<f64>,
    /// Per foot, cycles in [0, 1) relative to foot 0.
    pub phase: Vec<Option<f64>>,
    /// Per foot, mean resultant length of the phase samples.
    pub phase_concentration: Vec<Option<f64>>,
    pub group_phase_spread: Option<f64>,
    pub group_offset: Option<f64>,
    /// Median touchdown interval, samples.
    pub stride_samples: Option<f64>,
    /// Touchdowns per foot.
    pub touchdowns: Vec<usize>,
}

/// Metrics pooled over `windows` (each `[feet][samples]`, raw contact flags): duty factors over
/// all samples, phase samples from every window (phases are computed inside each window, so
/// a gap between windows never counts as a stride). `debounce_run` as in [`debounce`].
pub fn gait_metrics(
    windows: &[Vec<Vec<bool>>],
    groups: &[Vec<usize>],
    debounce_run: usize,
) -> GaitMetrics {
    let feet = windows.first().map_or(0, Vec::len);
    let mut on = vec![0usize; feet];
    let mut total = 0usize;
    let mut samples: Vec<Vec<f64>> = vec![Vec::new(); feet];
    let mut all_touchdowns = vec![0usize; feet];
    let mut strides = Vec::new();
    for w in windows {
        assert_eq!(w.len(), feet, "every window has one series per foot");
        let clean: Vec<Vec<bool>> = w.iter().map(|c| debounce(c, debounce_run)).collect();
        let len = clean.first().map_or(0, Vec::len);
        total += len;
        for (i, c) in clean.iter().enumerate() {
            assert_eq!(c.len(), len, "every foot has the same number of samples");
            on[i] += c.iter().filter(|&&x| x).count();
            all_touchdowns[i] += touchdowns(c).len();
        }
        for (i, s) in phase_samples(&clean).into_iter().enumerate() {
            samples[i].extend(s);
        }
        if let Some(s) = stride_samples(&clean) {
            strides.push(s);
        }
    }
    let duty_factor = on
        .iter()
        .map(|&n| {
            if total == 0 {
                0.0
            } else {
                n as f64 / total as f64
            }
        })
        .collect();
    let stats: Vec<Option<(f64, f64)>> = samples.iter().map(|s| circular_mean(s)).collect();
    let phase: Vec<Option<f64>> = stats.iter().map(|s| s.map(|(m, _)| m)).collect();
    // Round-off may put foot 0 at 0.999...; its phase is 0 by definition.
    let phase: Vec<Option<f64>> = phase
        .iter()
        .enumerate()
        .map(|(i, p)| if i == 0 { p.map(|_| 0.0) } else { *p })
        .collect();
    strides.sort_by(f64::total_cmp);
    GaitMetrics {
        group_phase_spread: group_phase_spread(&phase, groups),
        group_offset: group_offset(&phase, groups),
        phase_concentration: stats.iter().map(|s| s.map(|(_, r)| r)).collect(),
        phase,
        duty_factor,
        stride_samples: strides.get(strides.len() / 2).copied(),
        touchdowns: all_touchdowns,
    }
}

/// Root-mean-square of the planar (vx, vy) error and of the yaw-rate error between commanded
/// and measured velocities (each `[vx, vy, yaw_rate]`); (0, 0) for no samples.
pub fn tracking_rms(command: &[[f64; 3]], measured: &[[f64; 3]]) -> (f64, f64) {
    let n = command.len().min(measured.len());
    if n == 0 {
        return (0.0, 0.0);
    }
    let (mut lin, mut yaw) = (0.0, 0.0);
    for (c, m) in command.iter().zip(measured) {
        lin += (c[0] - m[0]).powi(2) + (c[1] - m[1]).powi(2);
        yaw += (c[2] - m[2]).powi(2);
    }
    ((lin / n as f64).sqrt(), (yaw / n as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Contact series of a clock gait: foot i is in stance while (k / period - offset_i) mod
    /// 1 < duty at sample k (period in samples), for `n` samples.
    fn clock_gait(offsets: &[f64], period: f64, duty: f64, n: usize) -> Vec<Vec<bool>> {
        offsets
            .iter()
            .map(|o| {
                (0..n)
                    .map(|k| (k as f64 / period - o).rem_euclid(1.0) < duty)
                    .collect()
            })
            .collect()
    }

    const TRIPOD: [f64; 6] = [0.0, 0.5, 0.0, 0.5, 0.0, 0.5];

    fn tripod_groups() -> Vec<Vec<usize>> {
        // LF, LM, LH, RF, RM, RH: {LF, RM, LH} and {RF, LM, RH}.
        vec![vec![0, 4, 2], vec![3, 1, 5]]
    }

    #[test]
    fn perfect_tripod() {
        // A 24-sample stride (0.48 s at 50 Hz): every touchdown falls on a sample.
        let c = clock_gait(&TRIPOD, 24.0, 0.5, 288);
        let m = gait_metrics(&[c], &tripod_groups(), 2);
        for d in &m.duty_factor {
            assert!((d - 0.5).abs() < 1e-9, "{d}");
        }
        for (i, p) in m.phase.iter().enumerate() {
            assert!(
                circular_distance(p.unwrap(), TRIPOD[i]) < 1e-9,
                "foot {i}: {p:?}"
            );
        }
        assert!(m.phase_concentration.iter().all(|r| r.unwrap() > 0.999));
        assert!(m.group_phase_spread.unwrap() < 1e-9);
        assert!((m.group_offset.unwrap() - 0.5).abs() < 1e-9);
        assert_eq!(m.stride_samples, Some(24.0));
    }

    #[test]
    fn trot_with_a_period_off_the_sample_grid_and_long_stance() {
        // Go1 order FR, FL, RR, RL; diagonal pairs {FR, RL} and {FL, RR}; 0.46 s stride is
        // 23 samples, duty 0.6.
        let offsets = [0.0, 0.5, 0.5, 0.0];
        let groups = vec![vec![0, 3], vec![1, 2]];
        let c = clock_gait(&offsets, 23.0, 0.6, 400);
        let m = gait_metrics(&[c], &groups, 2);
        for d in &m.duty_factor {
            assert!((d - 0.6).abs() < 0.02, "{d}");
        }
        assert!(
            m.group_phase_spread.unwrap() < 0.03,
            "{:?}",
            m.group_phase_spread
        );
        assert!(
            (m.group_offset.unwrap() - 0.5).abs() < 0.03,
            "{:?}",
            m.group_offset
        );
    }

    #[test]
    fn pronk_has_no_offset_between_tripods() {
        let c = clock_gait(&[0.0; 6], 20.0, 0.4, 300);
        let m = gait_metrics(std::slice::from_ref(&c), &tripod_groups(), 2);
        assert!(m.group_phase_spread.unwrap() < 1e-9);
        assert!(m.group_offset.unwrap() < 1e-9);
        // Everyone in one group: spread 0 and no offset to report.
        let all = vec![(0..6).collect::<Vec<_>>()];
        let m = gait_metrics(&[c], &all, 2);
        assert_eq!(m.group_offset, None);
        assert!(m.group_phase_spread.unwrap() < 1e-9);
    }

    #[test]
    fn a_wave_gait_spreads_the_groups() {
        // Metachronal wave: each foot one sixth of a cycle after the previous one.
        let offsets: Vec<f64> = (0..6).map(|i| i as f64 / 6.0).collect();
        let c = clock_gait(&offsets, 30.0, 0.8, 300);
        let m = gait_metrics(&[c], &tripod_groups(), 2);
        // Group {0, 4, 2}: phases 0, 4/6, 2/6 -> pairwise distances 1/3.
        assert!(
            (m.group_phase_spread.unwrap() - 1.0 / 3.0).abs() < 0.04,
            "{m:?}"
        );
    }

    #[test]
    fn noise_flickers_do_not_break_the_tripod() {
        let mut c = clock_gait(&TRIPOD, 25.0, 0.5, 500);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        // Flip 3% of the samples (single-sample flickers around the threshold).
        for foot in &mut c {
            for x in foot.iter_mut() {
                if rng.random_range(0.0..1.0) < 0.03 {
                    *x = !*x;
                }
            }
        }
        let m = gait_metrics(&[c.clone()], &tripod_groups(), 2);
        assert!(m.group_phase_spread.unwrap() < 0.05, "{m:?}");
        assert!((m.group_offset.unwrap() - 0.5).abs() < 0.05, "{m:?}");
        for d in &m.duty_factor {
            assert!((d - 0.5).abs() < 0.05, "{d}");
        }
        // Without debouncing, flickers are spurious touchdowns and the phases smear.
        let raw = gait_metrics(&[c], &tripod_groups(), 1);
        assert!(raw.touchdowns[0] > m.touchdowns[0]);
    }

    #[test]
    fn standing_still_has_no_phase() {
        let c = vec![vec![true; 100]; 6];
        let m = gait_metrics(&[c], &tripod_groups(), 2);
        assert_eq!(m.duty_factor, vec![1.0; 6]);
        assert!(m.phase.iter().all(Option::is_none));
        assert_eq!(m.group_phase_spread, None);
        assert_eq!(m.group_offset, None);
        assert_eq!(m.stride_samples, None);
    }

    #[test]
    fn windows_pool_without_bridging_the_gap() {
        // Two windows of the same tripod, the second shifted by an odd number of samples:
        // phases are computed inside each window, so the shift does not matter.
        let a = clock_gait(&TRIPOD, 24.0, 0.5, 150);
        let b: Vec<Vec<bool>> = clock_gait(&TRIPOD, 24.0, 0.5, 163)
            .into_iter()
            .map(|f| f[13..].to_vec())
            .collect();
        let m = gait_metrics(&[a, b], &tripod_groups(), 2);
        assert!(m.group_phase_spread.unwrap() < 1e-9);
        assert!((m.group_offset.unwrap() - 0.5).abs() < 1e-9);
    }

    #[test]
    fn circular_statistics() {
        assert!((circular_distance(0.95, 0.05) - 0.1).abs() < 1e-12);
        assert!((circular_distance(0.2, 0.7) - 0.5).abs() < 1e-12);
        let (m, r) = circular_mean(&[0.95, 0.05]).unwrap();
        assert!(circular_distance(m, 0.0) < 1e-12 && r > 0.95);
        assert_eq!(circular_mean(&[0.0, 0.5]), None);
        assert_eq!(debounce(&[true, false, true, true], 2), vec![true; 4]);
        assert_eq!(
            debounce(&[false, true, false, false, true, true], 2),
            vec![false, false, false, false, true, true]
        );
        // Runs at the ends are kept: the series may start or end mid-stance.
        assert_eq!(debounce(&[true, false, false], 2), vec![true, false, false]);
        assert_eq!(
            touchdowns(&[true, false, true, true, false, true]),
            vec![2, 5]
        );
        let (lin, yaw) = tracking_rms(&[[0.5, 0.0, 0.0]; 2], &[[0.2, 0.4, 0.1], [0.5, 0.0, -0.1]]);
        assert!((lin - (0.125f64).sqrt()).abs() < 1e-12);
        assert!((yaw - 0.1).abs() < 1e-12);
    }
}
