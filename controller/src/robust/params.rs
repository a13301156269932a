//! One uncertain plant of the robustness study: factors on Table 7.1's twelve nominal values,
//! applied to the plant FMU (its FMI parameters) and to a prediction model (with the
//! quantities derived from them). Derivations: docs/robustness.md.

use super::TABLE_7_1;
use crate::models::VehicleParams;
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

/// A parameter set: the factor on each of Table 7.1's parameters, in its order
/// (Ms, Mu, Izz, Lf, hCG, Pc, Pd, Pdz, Pe, Pez, Pk, Pkz). A factor multiplies the signed
/// nominal value, so 0.7 on Pk = -10.289 gives -7.20.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParamSet {
    pub factors: [f64; 12],
}

/// The plant's FMI parameter behind each of Table 7.1's, in its order. The plant's nominal
/// values are Table 7.1's (fmu-plant/src/params.rs): whole-vehicle yaw inertia and CoG height,
/// the sprung mass, the unsprung mass per corner, L_f with L_v fixed, and the seven lateral
/// Magic Formula coefficients of all four tires.
pub const FMI_NAMES: [&str; 12] =
    ["M_s", "M_u", "I_zz", "L_f", "h_CG", "pCy1", "pDy1", "pDy2", "pEy1", "pEy2", "pKy1", "pKy2"];

impl Default for ParamSet {
    fn default() -> Self {
        Self::NOMINAL
    }
}

impl ParamSet {
    /// S0, the nominal plant.
    pub const NOMINAL: Self = Self { factors: [1.0; 12] };

    /// Factors checked against Table 7.1's bounds (a factor outside nominal (1 +- e) is refused,
    /// with a small tolerance for values written to a file and read back).
    pub fn new(factors: [f64; 12]) -> Result<Self> {
        for (f, p) in factors.iter().zip(&TABLE_7_1) {
            if !f.is_finite() || (f - 1.0).abs() > p.bound + 1e-9 {
                bail!("factor {f} on {} is outside Table 7.1's bound 1 +- {}", p.name, p.bound);
            }
        }
        Ok(Self { factors })
    }

    /// The set of a design sample u in [0, 1)^12 (Sec. 7.2).
    pub fn from_sample(u: &[f64]) -> Result<Self> {
        if u.len() != 12 {
            bail!("a design sample has 12 coordinates, not {}", u.len());
        }
        Self::new(super::factors(u))
    }

    /// The parameter values themselves, in Table 7.1's order and units.
    pub fn values(&self) -> [f64; 12] {
        let mut v = [0.0; 12];
        for ((v, f), p) in v.iter_mut().zip(&self.factors).zip(&TABLE_7_1) {
            *v = f * p.nominal;
        }
        v
    }

    /// Whether this is the nominal plant (every factor exactly 1).
    pub fn is_nominal(&self) -> bool {
        self.factors == [1.0; 12]
    }

    /// The plant's FMI parameters for this set, by name: each of [`FMI_NAMES`] at the factor
    /// times the plant's nominal value (the FMU's defaults are Table 7.1's nominal values). The
    /// nominal set gives the FMU's defaults, so it sets nothing.
    pub fn fmi_params(&self) -> Vec<(String, f64)> {
        if self.is_nominal() {
            return Vec::new();
        }
        FMI_NAMES.iter().zip(self.values()).map(|(n, v)| (n.to_string(), v)).collect()
    }

    /// The prediction model's parameters for this set, from `nominal` (the nominal model,
    /// with the characterised load-transfer coefficients): M_s, M_u, I_zz, L_f, h_CG and the
    /// tire coefficients by their factors; then the derived quantities:
    /// - L_r = L_v - L_f (L_v exact, Table 7.1);
    /// - M_t = M_s + 4 M_u, as a ratio on the nominal M_t (Table 6.1 rounds 2688.7 to 2689);
    /// - the static axle loads F_z,f0, F_z,r0 follow from M_s, M_u, L_f, L_r (2.43)-(2.44);
    /// - K_zx, K_zyf, K_zyr scale with M_t h_CG: K_zx = M_t h_CG / L_v (2.45) with L_v fixed,
    ///   and every steady-state lateral transfer sums to M_t h_CG / L_t per unit a_y, so the
    ///   front and rear shares keep their nominal split (docs/robustness.md);
    /// - the acceleration limits (6.17)-(6.18) and F_z0 of the Magic Formula are unchanged.
    ///
    /// The nominal set returns `nominal` unchanged.
    pub fn prediction_params(&self, nominal: &VehicleParams) -> VehicleParams {
        if self.is_nominal() {
            return nominal.clone();
        }
        let f = &self.factors;
        let mut p = nominal.clone();
        let wheelbase = nominal.wheelbase();
        p.sprung_mass = nominal.sprung_mass * f[0];
        p.unsprung_mass = nominal.unsprung_mass * f[1];
        p.izz = nominal.izz * f[2];
        p.lf = nominal.lf * f[3];
        p.lr = wheelbase - p.lf;
        p.h_cg = nominal.h_cg * f[4];
        let mt_nom = nominal.sprung_mass + 4.0 * nominal.unsprung_mass;
        let mt_ratio = (p.sprung_mass + 4.0 * p.unsprung_mass) / mt_nom;
        p.mass = nominal.mass * mt_ratio;
        let k_ratio = mt_ratio * f[4];
        p.k_zx = nominal.k_zx * k_ratio;
        p.k_zyf = nominal.k_zyf * k_ratio;
        p.k_zyr = nominal.k_zyr * k_ratio;
        let t = &mut p.tire;
        t.pcy1 *= f[5];
        t.pdy1 *= f[6];
        t.pdy2 *= f[7];
        t.pey1 *= f[8];
        t.pey2 *= f[9];
        t.pky1 *= f[10];
        t.pky2 *= f[11];
        p
    }
}

/// The worst-case scenarios of Tables 7.3 and 7.4 as the thesis prints them (factors on the
/// nominal values; the bounds of Table 7.1): S1 the stiffest trajectory, S2 the smallest
/// load, S3-S6 the less likely ones of Sec. 7.4.3.
pub const THESIS_WORST_CASES: [(&str, [f64; 12]); 6] = [
    ("S1", [0.9, 1.1, 1.1, 0.8, 1.2, 0.7, 0.7, 0.7, 1.3, 1.3, 0.7, 1.3]),
    ("S2", [0.9, 0.9, 0.9, 0.8, 1.2, 1.3, 1.3, 1.3, 0.7, 0.7, 1.3, 0.7]),
    ("S3", [0.9, 1.1, 1.1, 0.8, 0.8, 0.7, 0.7, 0.7, 1.3, 1.3, 0.7, 1.3]),
    ("S4", [1.1, 0.9, 0.9, 0.8, 1.2, 0.7, 0.7, 0.7, 1.3, 1.3, 1.3, 0.7]),
    ("S5", [1.1, 0.9, 0.9, 0.8, 1.2, 0.7, 0.7, 0.7, 1.3, 1.3, 1.3, 1.3]),
    ("S6", [1.1, 0.9, 0.9, 0.8, 1.2, 0.7, 0.7, 0.7, 1.3, 1.3, 0.7, 1.3]),
];

/// A worst case of [`THESIS_WORST_CASES`] by name ("S0" is the nominal plant).
pub fn thesis_worst_case(name: &str) -> Option<ParamSet> {
    if name.eq_ignore_ascii_case("s0") {
        return Some(ParamSet::NOMINAL);
    }
    THESIS_WORST_CASES.iter().find(|(n, _)| n.eq_ignore_ascii_case(name)).map(|(_, f)| ParamSet { factors: *f })
}

impl std::str::FromStr for ParamSet {
    type Err = anyhow::Error;

    /// A set by name (S0, the nominal plant; S1-S6 of Tables 7.3-7.4), as twelve factors
    /// separated by commas in Table 7.1's order, or a JSON file `{"factors": [...]}`.
    fn from_str(spec: &str) -> Result<Self> {
        if let Some(s) = thesis_worst_case(spec.trim()) {
            return Ok(s);
        }
        if spec.contains(',') {
            let v: Vec<f64> = spec
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|e| anyhow::anyhow!("parameter set {spec:?}: {e}"))?;
            let f: [f64; 12] = v
                .try_into()
                .map_err(|v: Vec<f64>| anyhow::anyhow!("parameter set {spec:?}: 12 factors, not {}", v.len()))?;
            return Self::new(f);
        }
        let path = std::path::Path::new(spec);
        if path.extension().is_some_and(|e| e == "json") {
            let text = std::fs::read_to_string(path).map_err(|e| anyhow::anyhow!("cannot read {spec}: {e}"))?;
            let set: Self = serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{spec}: {e}"))?;
            return Self::new(set.factors);
        }
        bail!("parameter set {spec:?}: a name S0-S6, twelve factors separated by commas, or a .json file")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nominal_set_changes_nothing() {
        let nom = VehicleParams::default();
        assert_eq!(ParamSet::NOMINAL.prediction_params(&nom), nom);
        assert!(ParamSet::NOMINAL.fmi_params().is_empty());
    }

    #[test]
    fn derived_quantities_follow_the_factors() {
        let nom = VehicleParams::default();
        let s2 = thesis_worst_case("S2").unwrap();
        let p = s2.prediction_params(&nom);
        // L_v fixed, L_f 20 % forward of nominal: L_r = 3.30 - 1.264.
        assert!((p.wheelbase() - nom.wheelbase()).abs() < 1e-12);
        assert!((p.lf - 1.264).abs() < 1e-12 && (p.lr - (3.30 - 1.264)).abs() < 1e-12);
        // M_t = 0.9 M_s + 4 (0.9 M_u): 0.9 of nominal; K's scale with M_t h_CG = 0.9 x 1.2.
        assert!((p.mass / nom.mass - 0.9).abs() < 1e-12);
        for (k, k0) in [(p.k_zx, nom.k_zx), (p.k_zyf, nom.k_zyf), (p.k_zyr, nom.k_zyr)] {
            assert!((k / k0 - 1.08).abs() < 1e-12);
        }
        // Static loads (2.43)-(2.44) still sum to M_t g (M_s + 4 M_u) and the shorter L_f moves
        // load to the front.
        let sum = p.fz_f0() + p.fz_r0();
        assert!((sum - (p.sprung_mass + 4.0 * p.unsprung_mass) * p.g).abs() < 1e-9);
        assert!(p.fz_f0() / sum > nom.fz_f0() / (nom.fz_f0() + nom.fz_r0()));
        assert!((p.tire.pky1 - nom.tire.pky1 * 1.3).abs() < 1e-12 && p.tire.fz0 == nom.tire.fz0);
        // The FMU gets the values themselves.
        let fmi = s2.fmi_params();
        assert_eq!(fmi.len(), 12);
        assert_eq!(fmi[3].0, "L_f");
        assert!((fmi[3].1 - 1.264).abs() < 1e-12);
        assert!((fmi[10].1 - (-10.289 * 1.3)).abs() < 1e-12);
    }

    #[test]
    fn factors_outside_table_7_1_are_refused() {
        let mut f = [1.0; 12];
        f[0] = 1.2; // M_s is +-10 %
        assert!(ParamSet::new(f).is_err());
        f[0] = f64::NAN;
        assert!(ParamSet::new(f).is_err());
        for (_, f) in THESIS_WORST_CASES {
            assert!(ParamSet::new(f).is_ok());
        }
        assert!(ParamSet::from_sample(&[0.5; 11]).is_err());
    }

    #[test]
    fn sets_parse_from_names_factor_lists_and_files() {
        assert_eq!("s2".parse::<ParamSet>().unwrap(), thesis_worst_case("S2").unwrap());
        assert!("S0".parse::<ParamSet>().unwrap().is_nominal());
        let list = "1,1,1,0.8,1.2,1,1,1,1,1,1,1".parse::<ParamSet>().unwrap();
        assert_eq!(list.factors[3], 0.8);
        assert!("1,1,1".parse::<ParamSet>().is_err());
        assert!("1,1,1,0.5,1,1,1,1,1,1,1,1".parse::<ParamSet>().is_err()); // L_f is +-20 %
        assert!("S9".parse::<ParamSet>().is_err());
        let dir = std::env::temp_dir().join(format!("agv-paramset-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("s.json");
        std::fs::write(&f, serde_json::to_string(&list).unwrap()).unwrap();
        assert_eq!(f.to_str().unwrap().parse::<ParamSet>().unwrap(), list);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
