//! What the OCP examples share (`#[path]`-included; not an example of its own).

use agv::nlp::IpmSettings;

/// The interior point as the cross-check runs it: the MPC's barrier update
/// (`mpc_nlp_settings`, adaptive: the solver as the closed loop configures it), complementarity
/// and stationarity at 1e-8 (its objective is off by about the final barrier parameter times
/// the bound count), and IPOPT's acceptable test (overall error 1e-6 held for 15 iterations,
/// 3000 iterations at most) instead of the default's 1e-4, at which it stopped on Ch. 6
/// (1 x 8) 1.1e-4 above the optimum (docs/results/realtime.md, section 0).
pub fn crosscheck_ipm() -> IpmSettings {
    let mpc = agv::mpc::driver::mpc_nlp_settings().ipm;
    IpmSettings {
        mu_strategy: mpc.mu_strategy,
        mu_strategy_warm: mpc.mu_strategy_warm,
        tol_stationarity: 1e-8,
        tol_complementarity: 1e-8,
        acceptable_stationarity: 1e-6,
        acceptable_complementarity: 1e-6,
        acceptable_iter: 15,
        max_iter: 3000,
        ..IpmSettings::default()
    }
}
