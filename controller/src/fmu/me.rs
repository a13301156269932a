//! Model Exchange import: an FMU's `<ModelExchange>` interface (what `agv fmu info` shows of
//! it), a safe instance around the ten ME functions of FMI 2.0 section 3.2, and
//! [`simulate_me`], the integrator behind `agv fmu simulate --interface me`.
//!
//! # The integrator
//!
//! Dormand-Prince 5(4) (Hairer, Norsett & Wanner, Solving ODEs I, sec. II.5), adaptive:
//! - error per step from the embedded 4th-order solution, in the RMS norm with weights
//!   `atol_i + rtol max(|x_i|, |x_i'|)` and `atol_i = rtol * nominal_i`
//!   (`fmi2GetNominalsOfContinuousStates`, as fmpy does for CVODE); a step is accepted when
//!   the norm is at most 1, and the next step is `h 0.9 err^(-1/5)`, within [0.2 h, 5 h];
//! - steps end exactly on the output grid (`start + k step`), at input events (repeated time
//!   stamps of the input CSV) and at the time events the FMU announces, so no output is
//!   interpolated;
//! - the inputs are set at every stage's time (interpolated from the CSV; at an event's time,
//!   the values after it once it is handled), before the stage's `fmi2SetTime` /
//!   `fmi2SetContinuousStates` / `fmi2GetDerivatives`;
//! - state events: after every accepted step the event indicators are compared with those at
//!   its start; an indicator that changed domain (`z > 0` against `z <= 0`) is located by
//!   bisection on the step's cubic Hermite interpolant (from the states and derivatives at
//!   both ends) to a time interval of `1e-12 max(1, |t|)` s; the integration stops just after
//!   the crossing, where the event is handled;
//! - an event (state, time, input, or a step event asked for by
//!   `fmi2CompletedIntegratorStep`): `fmi2EnterEventMode`, the inputs after the event,
//!   `fmi2NewDiscreteStates` until no new discrete states are needed,
//!   `fmi2EnterContinuousTimeMode`, and the states read back if the FMU changed them;
//! - 100 state events in a row, each less than 1e-9 s after the one before, stop the run
//!   with an error (chattering: the solution slides along a discontinuity), not a hang.
//!
//! An explicit method: stiff FMUs need small steps (the plant's fastest real mode, the wheel
//! hop at about -150 1/s, allows about 20 ms; DOPRI5's stability boundary on the real axis
//! is 3.3).

use std::path::Path;
use std::sync::Arc;

use anyhow::{bail, ensure, Context, Result};
use fmi_sys::*;
use quick_xml::events::Event;

use super::description::{ModelDescription, VarType};
use super::input::{isclose, InputTable};
use super::instance::{FmuError, FmuInstance, InstantiateOptions, Value};
use super::library::MeFunctions;
use super::simulate::{apply_inputs, OutputPlan, SimulateOptions, SimulationResult};
use super::{archive, Fmu};

/// What the model description declares of Model Exchange.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MeStructure {
    /// `ModelExchange/@modelIdentifier`.
    pub model_identifier: String,
    /// Number of continuous states (`ModelStructure/Derivatives`).
    pub states: usize,
    /// `numberOfEventIndicators`.
    pub event_indicators: usize,
    /// `completedIntegratorStepNotNeeded`.
    pub completed_integrator_step_not_needed: bool,
}

impl MeStructure {
    /// Read from the text of a modelDescription.xml; `None` if it has no `<ModelExchange>`.
    pub fn from_xml(xml: &str) -> Result<Option<Self>> {
        let mut reader = quick_xml::Reader::from_str(xml);
        let mut id = None;
        let mut not_needed = false;
        let mut events = 0;
        let mut states = 0;
        let mut in_derivatives = false;
        loop {
            let (e, start) = match reader.read_event().context("malformed modelDescription.xml")? {
                Event::Start(e) => (e, true),
                Event::Empty(e) => (e, false),
                Event::End(e) => {
                    if e.name().as_ref() == "Derivatives" {
                        in_derivatives = false;
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let attr = |k: &str| -> Option<String> {
                e.attributes()
                    .flatten()
                    .find(|a| a.key.as_ref() == k)
                    .and_then(|a| a.normalized_value(quick_xml::XmlVersion::Implicit1_0).ok().map(|v| v.into_owned()))
            };
            match e.name().as_ref() {
                "fmiModelDescription" => {
                    if let Some(n) = attr("numberOfEventIndicators") {
                        events = n
                            .trim()
                            .parse()
                            .with_context(|| format!("numberOfEventIndicators {n:?} is not an unsigned integer"))?;
                    }
                }
                "ModelExchange" => {
                    id = Some(attr("modelIdentifier").context("<ModelExchange> without modelIdentifier")?);
                    not_needed = attr("completedIntegratorStepNotNeeded").is_some_and(|v| v == "true");
                }
                // `<Derivatives/>` (empty) has no children.
                "Derivatives" => in_derivatives = start,
                "Unknown" if in_derivatives => states += 1,
                _ => {}
            }
        }
        Ok(id.map(|model_identifier| MeStructure {
            model_identifier,
            states,
            event_indicators: events,
            completed_integrator_step_not_needed: not_needed,
        }))
    }

    /// Read from an `.fmu` (extracts it).
    pub fn of_fmu(path: &Path) -> Result<Option<Self>> {
        let dir = archive::extract(path).with_context(|| format!("cannot extract {}", path.display()))?;
        let xml = std::fs::read_to_string(dir.path().join("modelDescription.xml"))
            .with_context(|| format!("{} has no readable modelDescription.xml", path.display()))?;
        Self::from_xml(&xml)
    }
}

/// What `fmi2NewDiscreteStates` reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventInfo {
    /// Another `fmi2NewDiscreteStates` is needed.
    pub new_discrete_states_needed: bool,
    /// The FMU asks to stop.
    pub terminate: bool,
    /// The continuous states were changed by the event.
    pub values_changed: bool,
    /// The next time event, if any.
    pub next_event_time: Option<f64>,
}

/// A Model Exchange instance: the common functions through [`FmuInstance`], the ME ones here.
pub struct MeInstance {
    inst: FmuInstance,
    f: MeFunctions,
    nx: usize,
    nz: usize,
}

impl MeInstance {
    /// Instantiate `fmu`, opened for Model Exchange ([`Fmu::open_for`]).
    pub fn instantiate(fmu: &Fmu, name: &str) -> Result<Self> {
        let Some(f) = fmu.library().functions().me else {
            bail!(
                "{} was opened for {}; open it with Fmu::open_for(path, Interface::ModelExchange) to integrate it",
                fmu.path().display(),
                fmu.interface()
            );
        };
        let xml = std::fs::read_to_string(fmu.extracted_dir().join("modelDescription.xml"))
            .with_context(|| format!("cannot read the model description of {}", fmu.path().display()))?;
        let me = MeStructure::from_xml(&xml)?
            .with_context(|| format!("{} has no <ModelExchange> element", fmu.path().display()))?;
        let inst = FmuInstance::instantiate(
            Arc::clone(fmu.library()),
            Arc::clone(fmu.description()),
            Some(Arc::clone(&fmu.archive)),
            name,
            InstantiateOptions::default(),
        )?;
        Ok(Self { inst, f, nx: me.states, nz: me.event_indicators })
    }

    /// The common functions (values, initialisation, termination).
    pub fn common(&mut self) -> &mut FmuInstance {
        &mut self.inst
    }

    /// Number of continuous states.
    pub fn nx(&self) -> usize {
        self.nx
    }

    /// Number of event indicators.
    pub fn nz(&self) -> usize {
        self.nz
    }

    /// `fmi2SetTime`.
    pub fn set_time(&mut self, t: f64) -> Result<(), FmuError> {
        let f = self.f.set_time;
        // SAFETY: plain value on a live component.
        self.inst.call_raw("fmi2SetTime", |c| unsafe { f(c, t) })
    }

    /// `fmi2SetContinuousStates`.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> Result<(), FmuError> {
        let f = self.f.set_continuous_states;
        // SAFETY: x has x.len() elements.
        self.inst.call_raw("fmi2SetContinuousStates", |c| unsafe { f(c, x.as_ptr(), x.len()) })
    }

    /// `fmi2GetDerivatives`.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> Result<(), FmuError> {
        let f = self.f.get_derivatives;
        // SAFETY: dx has dx.len() elements.
        self.inst.call_raw("fmi2GetDerivatives", |c| unsafe { f(c, dx.as_mut_ptr(), dx.len()) })
    }

    /// `fmi2GetEventIndicators`.
    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> Result<(), FmuError> {
        if z.is_empty() {
            return Ok(());
        }
        let f = self.f.get_event_indicators;
        // SAFETY: z has z.len() elements.
        self.inst.call_raw("fmi2GetEventIndicators", |c| unsafe { f(c, z.as_mut_ptr(), z.len()) })
    }

    /// `fmi2GetContinuousStates`.
    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> Result<(), FmuError> {
        let f = self.f.get_continuous_states;
        // SAFETY: x has x.len() elements.
        self.inst.call_raw("fmi2GetContinuousStates", |c| unsafe { f(c, x.as_mut_ptr(), x.len()) })
    }

    /// `fmi2GetNominalsOfContinuousStates`.
    pub fn get_nominals(&mut self, n: &mut [f64]) -> Result<(), FmuError> {
        let f = self.f.get_nominals_of_continuous_states;
        // SAFETY: n has n.len() elements.
        self.inst.call_raw("fmi2GetNominalsOfContinuousStates", |c| unsafe { f(c, n.as_mut_ptr(), n.len()) })
    }

    /// `fmi2EnterEventMode`.
    pub fn enter_event_mode(&mut self) -> Result<(), FmuError> {
        let f = self.f.enter_event_mode;
        // SAFETY: live component.
        self.inst.call_raw("fmi2EnterEventMode", |c| unsafe { f(c) })
    }

    /// `fmi2NewDiscreteStates`.
    pub fn new_discrete_states(&mut self) -> Result<EventInfo, FmuError> {
        let f = self.f.new_discrete_states;
        let mut info = fmi2EventInfo::default();
        // SAFETY: info is a valid fmi2EventInfo.
        self.inst.call_raw("fmi2NewDiscreteStates", |c| unsafe { f(c, &mut info) })?;
        Ok(EventInfo {
            new_discrete_states_needed: info.newDiscreteStatesNeeded != fmi2False,
            terminate: info.terminateSimulation != fmi2False,
            values_changed: info.valuesOfContinuousStatesChanged != fmi2False,
            next_event_time: (info.nextEventTimeDefined != fmi2False).then_some(info.nextEventTime),
        })
    }

    /// `fmi2EnterContinuousTimeMode`.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), FmuError> {
        let f = self.f.enter_continuous_time_mode;
        // SAFETY: live component.
        self.inst.call_raw("fmi2EnterContinuousTimeMode", |c| unsafe { f(c) })
    }

    /// `fmi2CompletedIntegratorStep`: (enter event mode, terminate).
    pub fn completed_integrator_step(&mut self) -> Result<(bool, bool), FmuError> {
        let f = self.f.completed_integrator_step;
        let (mut enter, mut term) = (fmi2False, fmi2False);
        // SAFETY: both outputs are valid fmi2Boolean slots.
        self.inst.call_raw("fmi2CompletedIntegratorStep", |c| unsafe { f(c, fmi2True, &mut enter, &mut term) })?;
        Ok((enter != fmi2False, term != fmi2False))
    }
}

/// Counts of one Model Exchange run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct MeStats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (error test or a discarded derivative evaluation).
    pub rejected: u64,
    /// Derivative evaluations.
    pub evaluations: u64,
    /// State events (located indicator crossings).
    pub state_events: u64,
    /// Time events (announced by the FMU) and input events, and step events.
    pub time_events: u64,
}

// Dormand-Prince 5(4) tableau.
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// The 5th-order weights minus the embedded 4th-order ones.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// The running integration: the instance, the inputs and the work arrays.
struct Run<'a> {
    me: MeInstance,
    input: Option<&'a InputTable>,
    real_vrs: Vec<u32>,
    real_buf: Vec<f64>,
    stats: MeStats,
    /// The time of the last event handled: inputs there take their values after it.
    last_event: f64,
}

impl Run<'_> {
    /// Set time, inputs and states, and return the derivatives (`Ok(false)`: the FMU
    /// discarded the evaluation).
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<bool> {
        self.stats.evaluations += 1;
        self.me.set_time(t)?;
        if let Some(table) = self.input {
            let after = isclose(t, self.last_event);
            continuous_inputs(self.me.common(), table, t, after, &self.real_vrs, &mut self.real_buf)?;
        }
        self.me.set_continuous_states(x)?;
        match self.me.get_derivatives(dx) {
            Ok(()) => Ok(true),
            Err(FmuError::Status { status: fmi2Status::fmi2Discard, .. }) => Ok(false),
            Err(e) => Err(e.into()),
        }
    }

    fn indicators(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> Result<()> {
        self.me.set_time(t)?;
        if let Some(table) = self.input {
            let after = isclose(t, self.last_event);
            continuous_inputs(self.me.common(), table, t, after, &self.real_vrs, &mut self.real_buf)?;
        }
        self.me.set_continuous_states(x)?;
        self.me.get_event_indicators(z)?;
        Ok(())
    }

    /// Event mode at `t`: the inputs after the event, the event iteration, back to
    /// continuous time. Returns the next time event and whether to stop.
    fn event(&mut self, t: f64, x: &mut [f64]) -> Result<(Option<f64>, bool)> {
        self.last_event = t;
        self.me.set_time(t)?;
        self.me.set_continuous_states(x)?;
        self.me.enter_event_mode()?;
        if let Some(table) = self.input {
            apply_inputs(self.me.common(), table, t, true, &self.real_vrs, &mut self.real_buf)?;
        }
        let mut changed = false;
        for _ in 0..1000 {
            let info = self.me.new_discrete_states()?;
            changed |= info.values_changed;
            let next = info.next_event_time;
            if info.terminate {
                return Ok((None, true));
            }
            if !info.new_discrete_states_needed {
                self.me.enter_continuous_time_mode()?;
                if changed {
                    self.me.get_continuous_states(x)?;
                }
                return Ok((next, false));
            }
        }
        bail!("the event iteration at t = {t} s did not converge in 1000 fmi2NewDiscreteStates calls")
    }
}

/// Only the Real inputs, interpolated at `t` (continuous-time mode allows no others).
fn continuous_inputs(
    inst: &mut FmuInstance,
    table: &InputTable,
    t: f64,
    after_event: bool,
    vrs: &[u32],
    buf: &mut Vec<f64>,
) -> Result<()> {
    buf.clear();
    for (i, _) in table.columns.iter().enumerate().filter(|(_, c)| c.var_type == VarType::Real) {
        buf.push(table.value(i, t, after_event));
    }
    inst.set_real(vrs, buf).with_context(|| format!("setting the inputs at t = {t} s"))?;
    Ok(())
}

/// `y = h00 y0 + h10 h f0 + h01 y1 + h11 h f1`: the cubic Hermite interpolant at `theta`.
fn hermite(theta: f64, h: f64, y0: &[f64], f0: &[f64], y1: &[f64], f1: &[f64], out: &mut [f64]) {
    let (t2, t3) = (theta * theta, theta * theta * theta);
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + theta;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * h * f0[i] + h01 * y1[i] + h11 * h * f1[i];
    }
}

fn crossed(z0: &[f64], z1: &[f64]) -> bool {
    z0.iter().zip(z1).any(|(a, b)| (*a > 0.0) != (*b > 0.0))
}

/// Consecutive state events, each less than 1e-9 s after the previous, after which a run
/// stops as chattering.
const MAX_CHATTER: u32 = 100;

/// Run the FMU through Model Exchange with the integrator of the module documentation,
/// relative tolerance `rtol`. Outputs are recorded at the start, at every `step` and at
/// input events, as [`super::simulate::simulate`] does for Co-Simulation.
pub fn simulate_me(fmu: &Fmu, opts: &SimulateOptions, rtol: f64) -> Result<(SimulationResult, MeStats)> {
    ensure!(opts.step.is_finite() && opts.step > 0.0, "the step size must be positive and finite, got {}", opts.step);
    ensure!(rtol.is_finite() && rtol > 0.0 && rtol < 1.0, "the relative tolerance must be in (0, 1), got {rtol}");
    ensure!(
        opts.start_time.is_finite() && opts.stop_time.is_finite() && opts.stop_time > opts.start_time,
        "the stop time {} must be finite and after the start time {}",
        opts.stop_time,
        opts.start_time
    );
    let md: Arc<ModelDescription> = fmu.description().clone();
    let mut me =
        MeInstance::instantiate(fmu, "agv-simulate-me").context("cannot instantiate the FMU for Model Exchange")?;
    for (name, text) in &opts.params {
        let inst = me.common();
        let var = inst.variable(name)?;
        let value = Value::parse_for(var, text)?;
        inst.set(name, &value).with_context(|| format!("cannot set parameter {name}={text}"))?;
    }
    let real_vrs: Vec<u32> = opts
        .input
        .iter()
        .flat_map(|t| t.columns.iter().filter(|c| c.var_type == VarType::Real).map(|c| c.value_reference))
        .collect();
    let (nx, nz) = (me.nx(), me.nz());
    let mut run = Run {
        me,
        input: opts.input.as_ref(),
        real_vrs,
        real_buf: Vec::new(),
        stats: MeStats::default(),
        last_event: opts.start_time,
    };

    let t0 = opts.start_time;
    {
        let inst = run.me.common();
        inst.setup_experiment(Some(rtol), t0, Some(opts.stop_time)).context("fmi2SetupExperiment")?;
        inst.enter_initialization_mode().context("entering initialisation mode")?;
    }
    if let Some(table) = run.input {
        apply_inputs(run.me.common(), table, t0, false, &run.real_vrs, &mut run.real_buf)?;
    }
    run.me.common().exit_initialization_mode().context("exiting initialisation mode")?;
    // The initial event iteration (the FMU is in event mode after initialisation).
    let mut x = vec![0.0; nx];
    let mut next_time_event = None;
    loop {
        let info = run.me.new_discrete_states()?;
        next_time_event = info.next_event_time.or(next_time_event);
        ensure!(!info.terminate, "the FMU asked to terminate during the initial event iteration");
        if !info.new_discrete_states_needed {
            break;
        }
    }
    run.me.enter_continuous_time_mode()?;
    run.me.get_continuous_states(&mut x)?;
    let mut nominal = vec![1.0; nx];
    run.me.get_nominals(&mut nominal)?;
    ensure!(
        nominal.iter().all(|n| n.is_finite() && *n > 0.0),
        "fmi2GetNominalsOfContinuousStates returned a non-positive or non-finite nominal"
    );
    let atol: Vec<f64> = nominal.iter().map(|n| rtol * n).collect();

    let plan = OutputPlan::new(&md);
    let mut reals = vec![0.0; plan.real_vrs.len()];
    let mut ints = vec![0; plan.int_vrs.len()];
    let events = opts.input.as_ref().map(InputTable::events).unwrap_or_default();
    let mut rows = Vec::new();
    let mut t = t0;
    run.me.set_time(t)?;
    run.me.set_continuous_states(&x)?;
    rows.push(plan.record(run.me.common(), t, &mut reals, &mut ints)?);

    let mut k: Vec<Vec<f64>> = vec![vec![0.0; nx]; 7];
    let mut y = vec![0.0; nx];
    let mut x1 = vec![0.0; nx];
    let mut xe = vec![0.0; nx];
    let mut z0 = vec![0.0; nz];
    let mut z1 = vec![0.0; nz];
    let mut f0 = vec![0.0; nx];
    ensure!(run.rhs(t, &x, &mut f0)?, "the FMU discarded its derivatives at the start time");
    run.indicators(t, &x, &mut z0)?;
    let mut h = opts.step.min(1e-3);
    let mut n_out: u64 = 0;
    let mut stop = false;
    let (mut last_state_event, mut chatter) = (f64::NEG_INFINITY, 0u32);
    while !(stop || t > opts.stop_time || isclose(t, opts.stop_time)) {
        let next_regular = t0 + (n_out + 1) as f64 * opts.step;
        let next_input = InputTable::next_event(&events, t);
        let mut target = next_regular.min(opts.stop_time).min(next_input);
        if let Some(te) = next_time_event.filter(|&te| te > t && !isclose(te, t)) {
            target = target.min(te);
        }
        // Integrate from t to target, handling state events on the way.
        while t < target && !isclose(t, target) {
            let hs = h.min(target - t);
            ensure!(hs > 1e-12 * t.abs().max(1.0), "step size underflow at t = {t} s (h = {hs:e} s)");
            k[0].copy_from_slice(&f0);
            let mut ok = true;
            for s in 1..7 {
                for i in 0..nx {
                    y[i] = x[i] + hs * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
                }
                if !run.rhs(t + C[s] * hs, &y, &mut k[s])? {
                    ok = false;
                    break;
                }
            }
            // y is the 5th-order solution (stage 7's argument, FSAL).
            let err = if ok {
                let mut acc = 0.0;
                for i in 0..nx {
                    let e = hs * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
                    let w = atol[i] + rtol * x[i].abs().max(y[i].abs());
                    acc += (e / w) * (e / w);
                }
                (acc / nx.max(1) as f64).sqrt()
            } else {
                f64::INFINITY
            };
            if err.is_nan() || err > 1.0 {
                run.stats.rejected += 1;
                h = hs * if err.is_finite() { (0.9 * err.powf(-0.2)).clamp(0.2, 1.0) } else { 0.25 };
                continue;
            }
            run.stats.steps += 1;
            let t1 = t + hs;
            x1.copy_from_slice(&y);
            let f1 = k[6].clone();
            run.indicators(t1, &x1, &mut z1)?;
            if nz > 0 && crossed(&z0, &z1) {
                // Bisection for the first crossing on the Hermite interpolant.
                let (mut lo, mut hi) = (0.0, 1.0);
                while (hi - lo) * hs > 1e-12 * t1.abs().max(1.0) {
                    let mid = 0.5 * (lo + hi);
                    hermite(mid, hs, &x, &f0, &x1, &f1, &mut xe);
                    run.indicators(t + mid * hs, &xe, &mut z1)?;
                    if crossed(&z0, &z1) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let te = t + hi * hs;
                hermite(hi, hs, &x, &f0, &x1, &f1, &mut xe);
                run.indicators(te, &xe, &mut z1)?;
                if log::log_enabled!(log::Level::Debug) {
                    let which: Vec<usize> = (0..nz).filter(|&i| (z0[i] > 0.0) != (z1[i] > 0.0)).collect();
                    log::debug!("state event at t = {te} s: indicators {which:?} changed domain");
                }
                // Events that follow each other without time advancing are chattering (a
                // sliding mode of a discontinuous right-hand side): give up instead of hanging.
                if te - last_state_event < 1e-9 * te.abs().max(1.0) {
                    chatter += 1;
                    ensure!(
                        chatter < MAX_CHATTER,
                        "the FMU's event indicators chatter at t = {te} s: {MAX_CHATTER} state events without time \
                         advancing by 1e-9 s (a discontinuous right-hand side that the solution slides along)"
                    );
                } else {
                    chatter = 0;
                }
                last_state_event = te;
                x.copy_from_slice(&xe);
                t = te;
                run.stats.state_events += 1;
                let (next, end) = run.event(t, &mut x)?;
                next_time_event = next;
                stop = end;
                ensure!(run.rhs(t, &x, &mut f0)?, "the FMU discarded its derivatives after the event at t = {t} s");
                run.indicators(t, &x, &mut z0)?;
                h = hs;
                if stop {
                    break;
                }
                // A time event announced here may come before the present target.
                if let Some(te) = next_time_event.filter(|&te| te > t && !isclose(te, t)) {
                    target = target.min(te);
                }
                continue;
            }
            t = t1;
            x.copy_from_slice(&x1);
            f0.copy_from_slice(&f1);
            z0.copy_from_slice(&z1);
            h = hs * (0.9 * err.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
            h = h.min(opts.step);
            // The state of the FMU is (t, x) after `indicators`.
            let (enter, end) = run.me.completed_integrator_step()?;
            if end {
                stop = true;
                break;
            }
            if enter {
                run.stats.time_events += 1;
                let (next, end) = run.event(t, &mut x)?;
                next_time_event = next;
                stop = end;
                ensure!(
                    run.rhs(t, &x, &mut f0)?,
                    "the FMU discarded its derivatives after the step event at t = {t} s"
                );
                run.indicators(t, &x, &mut z0)?;
            }
        }
        if stop {
            break;
        }
        t = target;
        let is_regular = isclose(t, next_regular) || isclose(t, opts.stop_time);
        let is_input = next_input.is_finite() && isclose(t, next_input);
        if is_regular || is_input {
            run.me.set_time(t)?;
            run.me.set_continuous_states(&x)?;
            rows.push(plan.record(run.me.common(), t, &mut reals, &mut ints)?);
        }
        if isclose(t, next_regular) {
            n_out += 1;
        }
        let is_time_event = next_time_event.is_some_and(|te| isclose(te, t));
        if is_input || is_time_event {
            run.stats.time_events += 1;
            let (next, end) = run.event(t, &mut x)?;
            next_time_event = next;
            stop = end;
            ensure!(run.rhs(t, &x, &mut f0)?, "the FMU discarded its derivatives after the event at t = {t} s");
            run.indicators(t, &x, &mut z0)?;
        }
    }
    run.me.common().terminate().context("fmi2Terminate")?;
    log::info!(
        "Model Exchange run: {} steps ({} rejected), {} derivative evaluations, {} state events, {} time/input events",
        run.stats.steps,
        run.stats.rejected,
        run.stats.evaluations,
        run.stats.state_events,
        run.stats.time_events
    );
    Ok((SimulationResult { headers: plan.headers, names: plan.names, rows }, run.stats))
}
