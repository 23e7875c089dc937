//! Statistics functions against reference values computed with scipy 1.17
//! (`scipy.stats.mannwhitneyu`, `scipy.special.erfc`) and numpy (`std(ddof=1)`,
//! `quantile`), and against a hand count of the exact U distribution.

use egc::learn::stats::{
    Method, erfc, mann_whitney_u, mann_whitney_u_with, mean, median, normal_sf, quartiles, std_dev,
    summary,
};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(f64::MIN_POSITIVE)
}

#[test]
fn erfc_matches_scipy() {
    let reference = [
        (0.0, 1.0),
        (0.3, 0.6713732405408726),
        (1.0, 0.15729920705028516),
        (2.0, 0.004677734981047266),
        (2.9, 4.109787809945884e-05),
        (3.0, 2.2090496998585445e-05),
        (3.5, 7.430983723414129e-07),
        (5.0, 1.5374597944280347e-12),
        (10.0, 2.0884875837625446e-45),
        (-1.5, 1.9661051464753108),
    ];
    for (x, want) in reference {
        let got = erfc(x);
        assert!(close(got, want, 1e-12), "erfc({x}) = {got}, scipy {want}");
    }
    // the two branches meet at 2 without a jump
    assert!(close(erfc(2.0 - 1e-12), erfc(2.0), 1e-9));
    assert!(close(erfc(1.9), 0.007209570764742531, 1e-13));
    assert!(close(normal_sf(1.959963984540054), 0.025, 1e-12));
}

#[test]
fn moments_and_quantiles_match_numpy() {
    let x = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0, 5.0, 3.0, 5.0];
    assert!(close(mean(&x), 44.0 / 11.0, 1e-15));
    assert!(close(std_dev(&x), 2.3664319132398464, 1e-14));
    assert_eq!(median(&x), 4.0);
    assert_eq!(quartiles(&x), (2.5, 5.0));
    // interpolation between order statistics (numpy: 2.125, 4.75, 7.25)
    let y = [2.5, 7.0, 1.0, 8.0];
    assert!(close(quartiles(&y).0, 2.125, 1e-15));
    assert!(close(median(&y), 4.75, 1e-15));
    assert!(close(quartiles(&y).1, 7.25, 1e-15));
    let s = summary(&y);
    assert_eq!((s.n, s.min, s.max), (4, 1.0, 8.0));
    assert!(mean(&[]).is_nan() && std_dev(&[1.0]).is_nan() && median(&[]).is_nan());
}

#[test]
fn rank_sum_small_samples_exact() {
    let x = [1.1, 3.4, 2.2, 5.9, 4.0];
    let y = [6.1, 7.3, 2.9, 8.8, 9.0, 5.5];
    let r = mann_whitney_u(&x, &y).expect("non-empty samples");
    assert!(r.exact);
    assert_eq!(r.u, 4.0);
    assert!(close(r.p_value, 0.05194805194805195, 1e-12), "{r:?}");
    let a = mann_whitney_u_with(&x, &y, Method::Asymptotic).expect("non-empty samples");
    assert!(!a.exact);
    assert!(close(a.p_value, 0.05523425371806383, 1e-10), "{a:?}");
    // one sample of 8 still gets the exact test (scipy: "less than or equal to 8")
    let x8 = [0.5, 1.7, 2.2, 3.8, 4.1, 6.3, 7.7, 9.4];
    let y12 = [
        1.2, 2.9, 3.3, 4.6, 5.0, 5.1, 6.8, 8.2, 8.8, 10.5, 11.1, 12.0,
    ];
    let r = mann_whitney_u(&x8, &y12).expect("non-empty samples");
    assert!(r.exact && r.u == 30.0);
    assert!(close(r.p_value, 0.18134476462649837, 1e-12), "{r:?}");
    let a = mann_whitney_u_with(&x8, &y12, Method::Asymptotic).expect("non-empty samples");
    assert!(close(a.p_value, 0.17696648983240626, 1e-10), "{a:?}");
}

#[test]
fn exact_distribution_by_hand() {
    // n1 = n2 = 2: the 6 arrangements have U = 0, 1, 2, 2, 3, 4, so with x entirely
    // below y (U = 0) the two-sided p is 2 * P(U >= 4) = 2/6.
    let r = mann_whitney_u(&[1.0, 2.0], &[3.0, 4.0]).expect("non-empty samples");
    assert_eq!(r.u, 0.0);
    assert!(close(r.p_value, 1.0 / 3.0, 1e-15));
    // U = 2 (interleaved) is the centre: p = 2 * P(U >= 2) = 2 * 4/6, capped at 1
    let r = mann_whitney_u(&[1.0, 4.0], &[2.0, 3.0]).expect("non-empty samples");
    assert_eq!(r.u, 2.0);
    assert_eq!(r.p_value, 1.0);
}

#[test]
fn rank_sum_large_samples_and_ties() {
    let x = [0.8, 1.3, 2.5, 3.1, 4.7, 5.2, 6.6, 7.4, 8.9, 9.5];
    let y = [2.0, 3.9, 5.8, 6.1, 7.7, 8.3, 10.2, 11.4, 12.6, 13.1, 14.0];
    let r = mann_whitney_u(&x, &y).expect("non-empty samples");
    assert!(!r.exact && r.u == 26.0);
    assert!(close(r.p_value, 0.044759294575572275, 1e-10), "{r:?}");
    assert!(r.z < 0.0, "x lies lower, so z is negative: {r:?}");
    let e = mann_whitney_u_with(&x, &y, Method::Exact).expect("non-empty samples");
    assert!(close(e.p_value, 0.0429637442021343, 1e-12), "{e:?}");

    let x: Vec<f64> = [1, 2, 2, 3, 3, 3, 4, 5, 5, 6, 7, 8].map(f64::from).to_vec();
    let y: Vec<f64> = [3, 4, 4, 5, 6, 6, 7, 8, 8, 9, 9, 10, 11]
        .map(f64::from)
        .to_vec();
    let r = mann_whitney_u(&x, &y).expect("non-empty samples");
    assert!(!r.exact, "ties force the normal approximation");
    assert_eq!(r.u, 30.0);
    assert!(close(r.p_value, 0.009371664169231873, 1e-10), "{r:?}");
    // swapping the samples mirrors U and keeps p
    let s = mann_whitney_u(&y, &x).expect("non-empty samples");
    assert_eq!(s.u, 12.0 * 13.0 - 30.0);
    assert!(close(s.p_value, r.p_value, 1e-14));
}

#[test]
fn failed_evaluations_rank_lowest_and_empty_samples_give_none() {
    // NaN counts as -inf: below every real value
    let r = mann_whitney_u(&[f64::NAN, f64::NAN], &[-1e300, 0.0]).expect("non-empty samples");
    assert_eq!(r.u, 0.0);
    assert!(mann_whitney_u(&[], &[1.0]).is_none());
    assert!(mann_whitney_u(&[1.0], &[]).is_none());
    // identical samples: all ties, no evidence of a difference
    let r = mann_whitney_u(&[2.0; 10], &[2.0; 10]).expect("non-empty samples");
    assert_eq!(r.p_value, 1.0);
}
