//! Helpers for comparing time series with experiment, shared by the examples and the
//! validation tests (not part of the library's API): moving averages, crossings, peaks,
//! interpolation, RMS differences and the experimental tables' reader.
#![allow(dead_code)]

/// Centred moving average of `values` sampled at `times` over a window of `width`
/// seconds (the MPS pressure force is noisy from step to step; a short window removes
/// the noise without moving the peak much).
pub fn moving_average(times: &[f64], values: &[f64], width: f64) -> Vec<f64> {
    let (mut lo, mut hi, mut sum) = (0usize, 0usize, 0.0);
    let mut out = Vec::with_capacity(values.len());
    for &t in times {
        while hi < times.len() && times[hi] <= t + 0.5 * width {
            sum += values[hi];
            hi += 1;
        }
        while times[lo] < t - 0.5 * width {
            sum -= values[lo];
            lo += 1;
        }
        out.push(sum / (hi - lo) as f64);
    }
    out
}

/// The first time at which `values` reaches `threshold`, linearly interpolated.
pub fn first_crossing(times: &[f64], values: &[f64], threshold: f64) -> Option<f64> {
    (1..values.len()).find_map(|k| {
        (values[k - 1] < threshold && values[k] >= threshold).then(|| {
            let f = (threshold - values[k - 1]) / (values[k] - values[k - 1]);
            times[k - 1] + f * (times[k] - times[k - 1])
        })
    })
}

/// Linear interpolation of the series (`times` ascending) at `t`, clamped at the ends.
pub fn interpolate(times: &[f64], values: &[f64], t: f64) -> f64 {
    let k = times.partition_point(|&x| x < t);
    if k == 0 {
        return values[0];
    }
    if k >= times.len() {
        return values[values.len() - 1];
    }
    let f = (t - times[k - 1]) / (times[k] - times[k - 1]);
    values[k - 1] + f * (values[k] - values[k - 1])
}

/// The RMS difference between a model series (`times` ascending) and measured points,
/// √(mean of (model(tₖ − shift) − vₖ)²) over the measured points (tₖ, vₖ) with tₖ in
/// [`from`, `to`], each difference divided by vₖ when `relative`. Returns it with the
/// number of points used (NaN when none).
pub fn rms_difference(
    model: (&[f64], &[f64]),
    measured: (&[f64], &[f64]),
    shift: f64,
    (from, to): (f64, f64),
    relative: bool,
) -> (f64, usize) {
    let (mut sum, mut count) = (0.0, 0);
    for (&t, &v) in measured.0.iter().zip(measured.1) {
        if (from..=to).contains(&t) {
            let d = interpolate(model.0, model.1, t - shift) - v;
            sum += if relative { (d / v).powi(2) } else { d * d };
            count += 1;
        }
    }
    ((sum / count as f64).sqrt(), count)
}

/// The largest value and its time.
pub fn peak(times: &[f64], values: &[f64]) -> (f64, f64) {
    values.iter().zip(times).fold(
        (f64::NEG_INFINITY, 0.0),
        |a, (&v, &t)| if v > a.0 { (v, t) } else { a },
    )
}

/// Reads a two-column numeric table, skipping `#` comments; rows sorted by the first
/// column.
pub fn read_table(text: &str) -> (Vec<f64>, Vec<f64>) {
    let mut rows: Vec<(f64, f64)> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(|l| {
            let mut it = l.split_whitespace().map(|v| v.parse::<f64>().ok());
            Some((it.next()??, it.next()??))
        })
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    rows.into_iter().unzip()
}

/// The travel time from series `a` to series `b` (both sampled at `times`, ascending):
/// the lag τ ≥ 0 that maximises the cross-correlation Σ a(t) b(t + τ), both resampled
/// linearly on a 1 ms grid, over lags up to half the record; with `centred`, of the
/// series less their means, Σ (a(t) − ā)(b(t + τ) − b̄).
pub fn travel_time(times: &[f64], a: &[f64], b: &[f64], centred: bool) -> f64 {
    let dt = 1e-3;
    let t0 = times[0];
    let n = ((times[times.len() - 1] - t0) / dt) as usize;
    let resample = |v: &[f64]| -> Vec<f64> {
        let g: Vec<f64> = (0..n)
            .map(|i| interpolate(times, v, t0 + i as f64 * dt))
            .collect();
        let mean = if centred {
            g.iter().sum::<f64>() / n as f64
        } else {
            0.0
        };
        g.into_iter().map(|x| x - mean).collect()
    };
    let (ga, gb) = (resample(a), resample(b));
    let score = |lag: usize| (0..n - lag).map(|i| ga[i] * gb[i + lag]).sum::<f64>();
    let best = (0..n / 2)
        .max_by(|&p, &q| score(p).total_cmp(&score(q)))
        .unwrap_or(0);
    best as f64 * dt
}

/// A volume gauge in 2D: the area of the particles (`cell` each, l₀²) whose x lies within
/// `width`/2 of `x`, over `width`, the water level there. It averages the surface over
/// `width` and moves in steps of `cell`/`width`; unlike the highest particle it is not
/// lifted by one particle riding up.
pub fn column_level(xs: impl IntoIterator<Item = f64>, x: f64, width: f64, cell: f64) -> f64 {
    let count = xs
        .into_iter()
        .filter(|p| (p - x).abs() < 0.5 * width)
        .count();
    count as f64 * cell / width
}

/// The observed order of convergence: the least-squares slope p of log |e| against log l₀
/// (e ∝ l₀ᵖ) over the `(l₀, e)` points with a finite, non-zero error, or `None` with fewer
/// than `min_points` such points (or no spread in l₀).
pub fn observed_order(points: &[(f64, f64)], min_points: usize) -> Option<f64> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter(|(l, e)| e.is_finite() && *e != 0.0 && *l > 0.0)
        .map(|(l, e)| (l.ln(), e.abs().ln()))
        .collect();
    if p.len() < min_points.max(2) {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (
        p.iter().map(|q| q.0).sum::<f64>() / n,
        p.iter().map(|q| q.1).sum::<f64>() / n,
    );
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The times after `after` at which `values` changes sign, linearly interpolated; a
/// crossing within `min_gap` seconds of the one before is taken for noise and skipped.
pub fn zero_crossings(times: &[f64], values: &[f64], after: f64, min_gap: f64) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for k in 1..values.len() {
        if times[k] <= after || (values[k - 1] < 0.0) == (values[k] < 0.0) {
            continue;
        }
        let f = values[k - 1] / (values[k - 1] - values[k]);
        let t = times[k - 1] + f * (times[k] - times[k - 1]);
        if out.last().is_none_or(|&last| t - last > min_gap) {
            out.push(t);
        }
    }
    out
}

/// The largest |value| between each pair of neighbouring `crossings`: the height of each
/// half-oscillation.
pub fn half_wave_heights(times: &[f64], values: &[f64], crossings: &[f64]) -> Vec<f64> {
    crossings
        .windows(2)
        .map(|w| {
            times
                .iter()
                .zip(values)
                .filter(|(t, _)| (w[0]..w[1]).contains(*t))
                .map(|(_, v)| v.abs())
                .fold(0.0, f64::max)
        })
        .collect()
}

/// √(Σ (modelₖ − referenceₖ)² / Σ referenceₖ²) over the samples with tₖ in [`from`, `to`):
/// the RMS of the difference over the RMS of the reference, both sampled at `times`.
pub fn relative_rms(
    times: &[f64],
    model: &[f64],
    reference: &[f64],
    (from, to): (f64, f64),
) -> f64 {
    let (mut difference, mut size) = (0.0, 0.0);
    for k in 0..times.len() {
        if (from..to).contains(&times[k]) {
            difference += (model[k] - reference[k]).powi(2);
            size += reference[k].powi(2);
        }
    }
    (difference / size).sqrt()
}
