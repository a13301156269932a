//! The robustness study of Ch. 7: the uncertain parameters of Table 7.1 and the optimised
//! Latin-hypercube design of Sec. 7.2 over them.

pub mod lhd;
pub mod manoeuvres;
pub mod params;
pub mod worst_case;

pub use params::{thesis_worst_case, ParamSet, THESIS_WORST_CASES};

/// One uncertain parameter of Table 7.1: uniform within nominal (1 +- bound).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uncertain {
    /// The thesis's symbol, also the column name of a design file.
    pub name: &'static str,
    pub nominal: f64,
    /// Relative error bound (0.1 for +-10 %).
    pub bound: f64,
}

/// Table 7.1's twelve uncertain parameters, in its order: masses and yaw inertia +-10 %, the
/// CoG position +-20 %, the lateral Magic Formula coefficients +-30 %. L_v = 3.30 m and
/// R_t = 0.55 m are exact (0 %) and not listed.
pub const TABLE_7_1: [Uncertain; 12] = [
    Uncertain { name: "Ms", nominal: 2251.5, bound: 0.1 },
    Uncertain { name: "Mu", nominal: 109.3, bound: 0.1 },
    Uncertain { name: "Izz", nominal: 4110.1, bound: 0.1 },
    Uncertain { name: "Lf", nominal: 1.58, bound: 0.2 },
    Uncertain { name: "hCG", nominal: 0.99, bound: 0.2 },
    Uncertain { name: "Pc", nominal: 1.5874, bound: 0.3 },
    Uncertain { name: "Pd", nominal: 0.73957, bound: 0.3 },
    Uncertain { name: "Pdz", nominal: -0.075004, bound: 0.3 },
    Uncertain { name: "Pe", nominal: 0.37562, bound: 0.3 },
    Uncertain { name: "Pez", nominal: -0.069325, bound: 0.3 },
    Uncertain { name: "Pk", nominal: -10.289, bound: 0.3 },
    Uncertain { name: "Pkz", nominal: 3.3343, bound: 0.3 },
];

/// The column names of Table 7.1, in order.
pub fn names() -> [&'static str; 12] {
    TABLE_7_1.map(|p| p.name)
}

/// The factors on the nominal values of a design sample `u` in [0, 1)^12: 1 + e (2u - 1)
/// (uniform in [1 - e, 1 + e]; the factor multiplies the signed nominal value).
pub fn factors(u: &[f64]) -> [f64; 12] {
    let mut f = [1.0; 12];
    for ((f, p), u) in f.iter_mut().zip(&TABLE_7_1).zip(u) {
        *f = 1.0 + p.bound * (2.0 * u - 1.0);
    }
    f
}

/// The seed `agv study design` uses by default.
pub const DEFAULT_DESIGN_SEED: u64 = 1;

/// Read a design file written by `agv study design` (the format of [`lhd::Design::to_csv`]
/// with Table 7.1's column names) and its parameter sets, one per row.
pub fn read_design(text: &str) -> anyhow::Result<(lhd::Design, Vec<ParamSet>)> {
    let d = lhd::Design::from_csv(text, &names())?;
    let sets = d
        .samples
        .iter()
        .enumerate()
        .map(|(k, u)| ParamSet::from_sample(u).map_err(|e| e.context(format!("design row {}", k + 1))))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((d, sets))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_samples_map_onto_the_error_bounds_of_table_7_1() {
        assert_eq!(factors(&[0.5; 12]), [1.0; 12]);
        let lo = factors(&[0.0; 12]);
        let hi = factors(&[1.0; 12]);
        for (k, p) in TABLE_7_1.iter().enumerate() {
            assert!((lo[k] - (1.0 - p.bound)).abs() < 1e-15 && (hi[k] - (1.0 + p.bound)).abs() < 1e-15);
        }
        let d = lhd::optimized(50, 12, 1, &lhd::LhdSettings::default()).unwrap();
        for s in &d.samples {
            for (f, p) in factors(s).iter().zip(&TABLE_7_1) {
                assert!((f - 1.0).abs() <= p.bound, "{} factor {f}", p.name);
            }
        }
        // The file round trip gives the same parameter sets, one per row.
        let (back, sets) = read_design(&d.to_csv(&names())).unwrap();
        assert_eq!(back.samples, d.samples);
        assert!(back.one_per_level() && back.min_distance() > 0.0);
        assert_eq!(sets.len(), 50);
        assert_eq!(sets[7], ParamSet::from_sample(&d.samples[7]).unwrap());
        assert!(read_design("# seed 1, phi_p 1, max |rho| 0\nMs\n0.5\n").is_err());
    }
}
