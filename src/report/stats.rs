//! Small-sample statistics: means with Student-t 95% confidence intervals.

/// 0.975 quantiles of Student's t for 1..=10 degrees of freedom (tabulated).
const T975_TABLE: [f64; 10] = [
    12.706_204_736,
    4.302_652_730,
    3.182_446_305,
    2.776_445_105,
    2.570_581_836,
    2.446_911_851,
    2.364_624_252,
    2.306_004_135,
    2.262_157_163,
    2.228_138_852,
];

/// Two-sided 95% quantile of Student's t with `df` degrees of freedom: tabulated up to 10,
/// beyond that the Cornish-Fisher expansion (Abramowitz & Stegun 26.7.5), within 1e-4 there.
pub fn t975(df: usize) -> f64 {
    match df {
        0 => f64::INFINITY,
        1..=10 => T975_TABLE[df - 1],
        _ => {
            let z: f64 = 1.959_963_984_540;
            let v = df as f64;
            let g1 = (z.powi(3) + z) / 4.0;
            let g2 = (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / 96.0;
            let g3 = (3.0 * z.powi(7) + 19.0 * z.powi(5) + 17.0 * z.powi(3) - 15.0 * z) / 384.0;
            let g4 =
                (79.0 * z.powi(9) + 776.0 * z.powi(7) + 1482.0 * z.powi(5) - 1920.0 * z.powi(3) - 945.0 * z)
                    / 92160.0;
            z + g1 / v + g2 / v.powi(2) + g3 / v.powi(3) + g4 / v.powi(4)
        }
    }
}

/// Mean and 95% CI half-width.
#[derive(Clone, Debug, serde::Serialize)]
pub struct MeanCi {
    pub mean: f64,
    pub ci95: f64,
}

impl MeanCi {
    pub fn of(xs: &[f64]) -> MeanCi {
        let (mean, ci95) = mean_ci95(xs);
        MeanCi { mean, ci95 }
    }
}

/// Mean and half-width of the 95% t interval of `xs` (half-width 0 for fewer than two values).
pub fn mean_ci95(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, t975(n - 1) * (var / n as f64).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        for (df, t) in [
            (1, 12.7062),
            (2, 4.3027),
            (3, 3.1824),
            (5, 2.5706),
            (9, 2.2622),
            (11, 2.2010),
            (15, 2.1314),
            (29, 2.0452),
            (99, 1.9842),
        ] {
            assert!((t975(df) - t).abs() < 1e-4 + 1e-4, "df {df}: {} vs {t}", t975(df));
        }
    }

    #[test]
    fn interval_of_a_small_fixed_sample() {
        // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, s = 2.138090, t(7) = 2.364624, half = 1.787476.
        let (m, h) = mean_ci95(&[2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0]);
        assert!((m - 5.0).abs() < 1e-12);
        assert!((h - 1.787_476).abs() < 2e-3, "{h}");
    }
}
