//! Least-squares power-law fit `y = lambda a^alpha`, done as a straight
//! line in log-log space: `log y = log lambda + alpha log a`. The paper fits
//! Eq. 23, `H0/H ~ lambda1 a^alpha1` and `(L - L0)/L0 ~ lambda2 a^alpha2`,
//! on aspect ratios `a = H0/L0 >= 1` (Hurley & Andrade 2017, section
//! 4.2.1, Table 3).

/// Result of [`fit_power_law`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLawFit {
    /// Exponent alpha.
    pub alpha: f64,
    /// Prefactor lambda.
    pub lambda: f64,
    /// Coefficient of determination of the line in log-log space.
    pub r2: f64,
    /// Number of points used (those with `a >= a_min`).
    pub n: usize,
}

/// Fits `y = lambda a^alpha` to the points with `a >= a_min`. Those points
/// need `a > 0` and `y > 0`; at least two distinct `a` are needed.
pub fn fit_power_law(a: &[f64], y: &[f64], a_min: f64) -> Result<PowerLawFit, String> {
    if a.len() != y.len() {
        return Err(format!(
            "{} values of a for {} values of y",
            a.len(),
            y.len()
        ));
    }
    let mut points = Vec::new();
    for (i, (&ai, &yi)) in a.iter().zip(y).enumerate() {
        if ai >= a_min {
            if !(ai > 0.0 && yi > 0.0 && ai.is_finite() && yi.is_finite()) {
                return Err(format!(
                    "point {i} (a = {ai}, y = {yi}): a power-law fit needs finite a > 0 and y > 0"
                ));
            }
            points.push((ai.ln(), yi.ln()));
        }
    }
    let n = points.len();
    if n < 2 {
        return Err(format!(
            "{n} point(s) with a >= {a_min}; a fit needs at least 2"
        ));
    }
    let nf = n as f64;
    let xbar = points.iter().map(|p| p.0).sum::<f64>() / nf;
    let ybar = points.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = points.iter().map(|p| (p.0 - xbar).powi(2)).sum();
    let sxy: f64 = points.iter().map(|p| (p.0 - xbar) * (p.1 - ybar)).sum();
    if sxx <= 0.0 {
        return Err(format!("all {n} points with a >= {a_min} have the same a"));
    }
    let alpha = sxy / sxx;
    let log_lambda = ybar - alpha * xbar;
    let ss_tot: f64 = points.iter().map(|p| (p.1 - ybar).powi(2)).sum();
    let ss_res: f64 = points
        .iter()
        .map(|p| (p.1 - log_lambda - alpha * p.0).powi(2))
        .sum();
    // A constant y is fitted exactly by alpha = 0: r2 = 1 by convention.
    let r2 = if ss_tot > 0.0 {
        1.0 - ss_res / ss_tot
    } else {
        1.0
    };
    Ok(PowerLawFit {
        alpha,
        lambda: log_lambda.exp(),
        r2,
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_power_law_is_recovered() {
        let a = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0];
        // The point below a_min is far off the law and must be ignored.
        let y: Vec<f64> = a
            .iter()
            .map(|&ai: &f64| if ai < 1.0 { 100.0 } else { 2.5 * ai.powf(0.6) })
            .collect();
        let fit = fit_power_law(&a, &y, 1.0).expect("fit");
        assert_eq!(fit.n, 5);
        // Exact data: only the rounding of powf, ln and exp remains, a few
        // ulps of O(1) numbers.
        assert!((fit.alpha - 0.6).abs() < 1e-14, "{}", fit.alpha);
        assert!((fit.lambda - 2.5).abs() < 1e-13, "{}", fit.lambda);
        assert!((fit.r2 - 1.0).abs() < 1e-14, "{}", fit.r2);
    }

    #[test]
    fn noisy_points_give_the_textbook_line() {
        // log y = (0, 1, 1, 2) at log a = (0, 1, 2, 3): slope 0.6,
        // intercept 0.1, r2 = 0.9 (hand computation: sxx = 5, sxy = 3,
        // ss_tot = 2, ss_res = 0.2).
        let a: Vec<f64> = (0..4).map(|k| (k as f64).exp()).collect();
        let y: Vec<f64> = [0.0f64, 1.0, 1.0, 2.0].iter().map(|v| v.exp()).collect();
        let fit = fit_power_law(&a, &y, 0.0).expect("fit");
        assert!((fit.alpha - 0.6).abs() < 1e-14);
        assert!((fit.lambda - 0.1f64.exp()).abs() < 1e-14);
        assert!((fit.r2 - 0.9).abs() < 1e-14);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        assert!(fit_power_law(&[1.0], &[1.0, 2.0], 0.0)
            .unwrap_err()
            .contains("1 values of a"));
        assert!(fit_power_law(&[1.0, 2.0], &[1.0, 2.0], 1.5)
            .unwrap_err()
            .contains("at least 2"));
        assert!(fit_power_law(&[2.0, 2.0], &[1.0, 3.0], 1.0)
            .unwrap_err()
            .contains("same a"));
        assert!(fit_power_law(&[1.0, 2.0], &[1.0, 0.0], 1.0)
            .unwrap_err()
            .contains("y > 0"));
        let flat = fit_power_law(&[1.0, 2.0, 4.0], &[3.0, 3.0, 3.0], 1.0).expect("flat");
        assert_eq!((flat.alpha, flat.r2), (0.0, 1.0));
    }
}
