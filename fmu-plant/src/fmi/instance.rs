//! One FMU instance: the model, the FMI state, the experiment times and the logger, with
//! every FMI 2.0 Co-Simulation and Model Exchange operation as a safe Rust method (the
//! interface is chosen by `fmi2Instantiate`'s `fmuType`). The `extern "C"` layer
//! (`exports.rs`) only converts pointers into slices and calls these methods.
//!
//! Every method checks the call-sequence state first ("illegal call sequence"), then its
//! arguments. Any `fmi2Error` is logged and moves the instance to the `Error` state
//! (FMI 2.0 section 2.1.3: the simulation cannot continue; the host may `fmi2SetFMUstate`
//! a state saved earlier, `fmi2Reset` or `fmi2FreeInstance`). Setters check every value
//! before applying any, so a refused call changes nothing.

use std::fmt::Display;

use fmi_sys::fmi2Status::{self, fmi2Discard, fmi2Error, fmi2OK};

use super::logging::Logger;
use super::snapshot::Snapshot;
use super::state::{self, FmiState, Mask};
use super::vars::{self, Causality, StartValue, VarInfo, VarType};
use crate::model_api::{CoSimModel, ModelExchangeModel};

/// Status kinds of `fmi2Get*Status` (`fmi2StatusKind`), as raw C values.
pub const STATUS_DO_STEP: i32 = 0;
pub const STATUS_PENDING: i32 = 1;
pub const STATUS_LAST_SUCCESSFUL_TIME: i32 = 2;
pub const STATUS_TERMINATED: i32 = 3;

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Interface {
    CoSimulation,
    ModelExchange,
}

/// An instance of the FMU around a model `M`.
pub struct Instance<M: CoSimModel> {
    pub(crate) log: Logger,
    pub(crate) interface: Interface,
    /// Model Exchange: the host changed time, states or inputs since the outputs were computed.
    outputs_stale: bool,
    pub(crate) state: FmiState,
    pub(crate) model: M,
    /// Current communication point.
    pub(crate) time: f64,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) last_successful_time: f64,
    /// In Initialization Mode: inputs or parameters changed since the model last ran
    /// `initialize`, so the initial outputs must be recomputed before they are read.
    init_dirty: bool,
    resource_dir: Option<String>,
}

/// `M::new()` with every start value of the model description applied (inputs and
/// parameters), so the XML is the single source of start values.
pub fn fresh_model<M: CoSimModel>() -> Result<M, String> {
    let mut m = M::new();
    for v in vars::VARIABLES {
        if !matches!(v.causality, Causality::Input | Causality::Parameter) {
            continue;
        }
        let r = match v.start {
            Some(StartValue::Real(x)) => m.set_real(v.vr, x),
            Some(StartValue::Integer(i)) => m.set_integer(v.vr, i),
            Some(StartValue::Boolean(b)) => m.set_boolean(v.vr, b),
            Some(StartValue::String(_)) => Err("String variables are not supported by the model API".into()),
            None => Ok(()),
        };
        r.map_err(|e| format!("start value of {} refused by the model: {e}", v.name))?;
    }
    Ok(m)
}

/// The local directory of a `file:` resource URI (`file:///p`, `file:/p`,
/// `file://localhost/p`), percent-decoded; `None` for any other URI.
pub fn resource_dir(uri: &str) -> Option<String> {
    let path = ["file://localhost/", "file:///"].iter().find_map(|p| uri.strip_prefix(p)).or_else(|| {
        // `file:/p` has no authority; `file://host/p` names another host.
        uri.strip_prefix("file:/").filter(|rest| !rest.starts_with('/'))
    })?;
    let bytes = format!("/{path}").into_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).ok()
}

/// A value type of `fmi2Get*`/`fmi2Set*`, bridging the C value to the model API.
pub trait FmiValue: Copy + std::fmt::Debug {
    const TYPE: VarType;
    fn get<M: CoSimModel>(m: &M, vr: u32) -> Option<Self>;
    fn set<M: CoSimModel>(m: &mut M, vr: u32, v: Self) -> Result<(), String>;
    /// Why `v` may not be set into `info`, if it may not (non-finite, out of [min, max]).
    fn invalid(v: Self, info: &VarInfo) -> Option<String>;
}

fn out_of_range(x: f64, info: &VarInfo) -> Option<String> {
    if info.min.is_some_and(|lo| x < lo) || info.max.is_some_and(|hi| x > hi) {
        // A missing bound is unbounded: printed as -inf / inf, never as Rust's None/Some(..).
        let (lo, hi) = (info.min.unwrap_or(f64::NEG_INFINITY), info.max.unwrap_or(f64::INFINITY));
        Some(format!("value {x} of {} is outside [min, max] = [{lo}, {hi}]", info.name))
    } else {
        None
    }
}

impl FmiValue for f64 {
    const TYPE: VarType = VarType::Real;
    fn get<M: CoSimModel>(m: &M, vr: u32) -> Option<Self> {
        m.get_real(vr)
    }
    fn set<M: CoSimModel>(m: &mut M, vr: u32, v: Self) -> Result<(), String> {
        m.set_real(vr, v)
    }
    fn invalid(v: Self, info: &VarInfo) -> Option<String> {
        if !v.is_finite() {
            return Some(format!("value {v} of {} is not finite", info.name));
        }
        out_of_range(v, info)
    }
}

impl FmiValue for i32 {
    const TYPE: VarType = VarType::Integer;
    fn get<M: CoSimModel>(m: &M, vr: u32) -> Option<Self> {
        m.get_integer(vr)
    }
    fn set<M: CoSimModel>(m: &mut M, vr: u32, v: Self) -> Result<(), String> {
        m.set_integer(vr, v)
    }
    fn invalid(v: Self, info: &VarInfo) -> Option<String> {
        out_of_range(v as f64, info)
    }
}

impl FmiValue for bool {
    const TYPE: VarType = VarType::Boolean;
    fn get<M: CoSimModel>(m: &M, vr: u32) -> Option<Self> {
        m.get_boolean(vr)
    }
    fn set<M: CoSimModel>(m: &mut M, vr: u32, v: Self) -> Result<(), String> {
        m.set_boolean(vr, v)
    }
    fn invalid(_: Self, _: &VarInfo) -> Option<String> {
        None
    }
}

impl<M: CoSimModel> Instance<M> {
    /// A new Co-Simulation instance in state `Instantiated` holding the start values.
    pub fn new(log: Logger, resource_location: Option<&str>) -> Result<Self, String> {
        Self::with_interface(log, resource_location, Interface::CoSimulation)
    }

    /// A new instance of `interface` in state `Instantiated` holding the start values.
    pub fn with_interface(log: Logger, resource_location: Option<&str>, interface: Interface) -> Result<Self, String> {
        let resource_dir = match resource_location {
            None | Some("") => None,
            Some(uri) => {
                let dir = resource_dir(uri);
                if dir.is_none() {
                    log.warning(&format!(
                        "fmi2Instantiate: resource location {uri:?} is not a local file URI; this FMU reads no resources"
                    ));
                }
                dir
            }
        };
        Ok(Instance {
            model: fresh_model()?,
            log,
            interface,
            outputs_stale: false,
            state: FmiState::Instantiated,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            last_successful_time: 0.0,
            init_dirty: false,
            resource_dir,
        })
    }

    /// The resource directory given to `fmi2Instantiate`, if it was a local file URI.
    pub fn resource_dir(&self) -> Option<&str> {
        self.resource_dir.as_deref()
    }

    pub fn state(&self) -> FmiState {
        self.state
    }

    pub fn model(&self) -> &M {
        &self.model
    }

    /// Log `func: msg` as an error and enter the `Error` state (unless `Fatal`).
    pub fn fail(&mut self, func: &str, msg: impl Display) -> fmi2Status {
        self.log.error(&format!("{func}: {msg}"));
        if self.state != FmiState::Fatal {
            self.state = FmiState::Error;
        }
        fmi2Error
    }

    /// `Err(fmi2Error)` with an "illegal call sequence" message unless `func` is allowed now.
    pub fn allowed(&mut self, func: &str, mask: Mask) -> Result<(), fmi2Status> {
        if mask.contains(self.state) {
            Ok(())
        } else {
            let (now, ok) = (self.state, mask.states());
            Err(self.fail(func, format!("illegal call sequence: not allowed in state {now:?} (allowed in {ok:?})")))
        }
    }

    /// As [`allowed`](Self::allowed), for a function of one interface only: the masks hold
    /// the states both machines share (Instantiated, Terminated, Error), so the interface is
    /// checked first (an ME getter on a terminated CS instance is an illegal call too).
    pub fn allowed_on(&mut self, func: &str, interface: Interface, mask: Mask) -> Result<(), fmi2Status> {
        if self.interface != interface {
            let now = self.interface;
            return Err(
                self.fail(func, format!("illegal call sequence: a {interface:?} function on a {now:?} instance"))
            );
        }
        self.allowed(func, mask)
    }

    /// `Err(fmi2Error)` for a NULL argument.
    pub fn null_argument(&mut self, func: &str, arg: &str) -> fmi2Status {
        self.fail(func, format!("invalid argument {arg} = NULL"))
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> fmi2Status {
        const F: &str = "fmi2SetDebugLogging";
        if let Err(s) = self.allowed(F, state::SET_DEBUG_LOGGING) {
            return s;
        }
        match self.log.set_debug_logging(on, categories) {
            Ok(()) => {
                self.log.call(|| format!("{F}(loggingOn={on}, categories={categories:?})"));
                fmi2OK
            }
            Err(e) => self.fail(F, e),
        }
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> fmi2Status {
        const F: &str = "fmi2SetupExperiment";
        if let Err(s) = self.allowed(F, state::SETUP_EXPERIMENT) {
            return s;
        }
        let or_none = |v: Option<f64>| v.map_or_else(|| "none".to_owned(), |v| v.to_string());
        self.log
            .call(|| format!("{F}(tolerance={}, startTime={start}, stopTime={})", or_none(tolerance), or_none(stop)));
        if !start.is_finite() {
            return self.fail(F, format!("startTime = {start} is not finite"));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return self.fail(F, format!("stopTime = {stop} must be finite and >= startTime = {start}"));
            }
        }
        if let Some(tol) = tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return self.fail(F, format!("tolerance = {tol} must be finite and > 0"));
            }
        }
        // The model integrates with its own fixed internal step: the tolerance is not used.
        self.start_time = start;
        self.time = start;
        self.last_successful_time = start;
        self.stop_time = stop;
        fmi2OK
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterInitializationMode";
        if let Err(s) = self.allowed(F, state::ENTER_INITIALIZATION_MODE) {
            return s;
        }
        self.log.call(|| F.to_string());
        self.state = FmiState::InitializationMode;
        self.init_dirty = true;
        fmi2OK
    }

    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2ExitInitializationMode";
        if let Err(s) = self.allowed(F, state::EXIT_INITIALIZATION_MODE) {
            return s;
        }
        self.log.call(|| F.to_string());
        if let Err(s) = self.refresh_initial(F) {
            return s;
        }
        self.time = self.start_time;
        self.last_successful_time = self.start_time;
        // Model Exchange continues in event mode (the initial event iteration).
        self.state = match self.interface {
            Interface::CoSimulation => FmiState::StepComplete,
            Interface::ModelExchange => FmiState::EventMode,
        };
        fmi2OK
    }

    pub fn terminate(&mut self) -> fmi2Status {
        const F: &str = "fmi2Terminate";
        if let Err(s) = self.allowed(F, state::TERMINATE) {
            return s;
        }
        self.log.call(|| F.to_string());
        self.state = FmiState::Terminated;
        fmi2OK
    }

    /// Back to the state just after `fmi2Instantiate` (start values, no experiment);
    /// the logging settings are kept.
    pub fn reset(&mut self) -> fmi2Status {
        const F: &str = "fmi2Reset";
        if let Err(s) = self.allowed(F, state::RESET) {
            return s;
        }
        self.log.call(|| F.to_string());
        match fresh_model() {
            Ok(m) => {
                self.model = m;
                self.outputs_stale = false;
                self.state = FmiState::Instantiated;
                self.time = 0.0;
                self.start_time = 0.0;
                self.stop_time = None;
                self.last_successful_time = 0.0;
                fmi2OK
            }
            Err(e) => self.fail(F, e),
        }
    }

    /// In Initialization Mode, run the model's `initialize` if inputs or parameters changed
    /// since it last ran, so that outputs read there are the initial values (the
    /// InitialUnknowns) for the current parameters. `initialize` is idempotent by contract.
    fn refresh_initial(&mut self, func: &str) -> Result<(), fmi2Status> {
        if self.state == FmiState::InitializationMode && self.init_dirty {
            if let Err(e) = self.model.initialize(self.start_time) {
                return Err(self.fail(func, format!("model initialization failed: {e}")));
            }
            self.init_dirty = false;
        }
        Ok(())
    }

    /// The variable behind `vr` if it exists and has type `ty`.
    fn variable(&mut self, func: &str, vr: u32, ty: VarType) -> Result<&'static VarInfo, fmi2Status> {
        match vars::lookup(vr) {
            None => Err(self.fail(func, format!("unknown value reference {vr}"))),
            Some(v) if v.ty != ty => {
                Err(self.fail(func, format!("variable {} (vr {vr}) is of type {:?}, not {ty:?}", v.name, v.ty)))
            }
            Some(v) if v.ty == VarType::String => {
                Err(self.fail(func, format!("String variable {} is not supported by the model API", v.name)))
            }
            Some(v) => Ok(v),
        }
    }

    /// `fmi2GetReal/Integer/Boolean`: `out[i]` = value of `vrs[i]`.
    pub fn get<T: FmiValue>(&mut self, func: &str, vrs: &[u32], out: &mut [T]) -> fmi2Status {
        if let Err(s) = self.allowed(func, state::GET_VALUES) {
            return s;
        }
        if let Err(s) = self.refresh_initial(func) {
            return s;
        }
        if self.outputs_stale {
            self.model.refresh_outputs();
            self.outputs_stale = false;
        }
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let v = match self.variable(func, vr, T::TYPE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match T::get(&self.model, vr) {
                Some(x) => *slot = x,
                None => return self.fail(func, format!("the model does not provide {} (vr {vr})", v.name)),
            }
        }
        fmi2OK
    }

    /// `fmi2SetReal/Integer/Boolean`: all-or-nothing. Every value reference, type,
    /// settability and value is checked before the first value is applied; if the model
    /// refuses one, the ones already applied are restored.
    pub fn set<T: FmiValue>(&mut self, func: &str, vrs: &[u32], values: &[T]) -> fmi2Status {
        if let Err(s) = self.allowed(func, state::SET_VALUES) {
            return s;
        }
        for (&vr, &x) in vrs.iter().zip(values) {
            let v = match self.variable(func, vr, T::TYPE) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if !state::settable(v, self.state) {
                let now = self.state;
                return self.fail(
                    func,
                    format!(
                        "variable {} ({:?}, {:?}) cannot be set in state {now:?}",
                        v.name, v.causality, v.variability
                    ),
                );
            }
            if let Some(why) = T::invalid(x, v) {
                return self.fail(func, format!("{why}; nothing was set"));
            }
        }
        let mut old: Vec<T> = Vec::with_capacity(vrs.len());
        for (k, (&vr, &x)) in vrs.iter().zip(values).enumerate() {
            let before = T::get(&self.model, vr);
            let result = match before {
                Some(b) => {
                    old.push(b);
                    T::set(&mut self.model, vr, x)
                }
                None => Err("the model does not provide its current value".into()),
            };
            if let Err(e) = result {
                let undo = vrs[..k].iter().zip(&old).rev().all(|(&vr, &b)| T::set(&mut self.model, vr, b).is_ok());
                let name = vars::lookup(vr).map_or("?", |v| v.name);
                let what = if undo { "nothing was set" } else { "the model could not restore the previous values" };
                return self.fail(func, format!("the model refused {name} = {x:?}: {e}; {what}"));
            }
        }
        if !vrs.is_empty() {
            self.init_dirty = true;
            self.outputs_stale = self.interface == Interface::ModelExchange;
        }
        fmi2OK
    }

    /// `fmi2GetString`/`fmi2SetString`: the model has no String variables, so any value
    /// reference is refused; zero references succeed.
    pub fn strings(&mut self, func: &str, mask: Mask, vrs: &[u32]) -> fmi2Status {
        if let Err(s) = self.allowed(func, mask) {
            return s;
        }
        match vrs.first() {
            None => fmi2OK,
            Some(&vr) => match self.variable(func, vr, VarType::String) {
                Err(s) => s,
                Ok(_) => fmi2Error,
            },
        }
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> fmi2Status {
        const F: &str = "fmi2DoStep";
        if let Err(s) = self.allowed(F, state::DO_STEP) {
            return s;
        }
        self.log.call(|| format!("{F}(currentCommunicationPoint={t}, communicationStepSize={h})"));
        if !(t.is_finite() && h.is_finite()) {
            return self
                .fail(F, format!("currentCommunicationPoint = {t} and communicationStepSize = {h} must be finite"));
        }
        if h <= 0.0 {
            return self.fail(F, format!("communicationStepSize = {h} must be > 0"));
        }
        let tol = 1e-9 * self.time.abs().max(1.0);
        if (t - self.time).abs() > tol {
            return self
                .fail(F, format!("currentCommunicationPoint = {t} is not the current time {} of the FMU", self.time));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + 1e-9 * stop.abs().max(1.0) {
                return self.fail(F, format!("step to {} goes beyond the stop time {stop}", t + h));
            }
        }
        if let Err(e) = self.model.do_step(t, h) {
            return self.fail(F, format!("model step from t = {t} with h = {h} failed: {e}"));
        }
        self.time = t + h;
        self.last_successful_time = self.time;
        fmi2OK
    }

    /// `fmi2CancelStep`: steps are synchronous, so there is never a step to cancel and the
    /// call is always an illegal call sequence (allowed only in `StepInProgress`).
    pub fn cancel_step(&mut self) -> fmi2Status {
        const F: &str = "fmi2CancelStep";
        if let Err(s) = self.allowed(F, state::CANCEL_STEP) {
            return s;
        }
        fmi2OK
    }

    /// Functions this FMU does not provide (not declared in the model description).
    pub fn unsupported(&mut self, func: &str, mask: Mask, why: &str) -> fmi2Status {
        if let Err(s) = self.allowed(func, mask) {
            return s;
        }
        self.fail(func, format!("not supported: {why}"))
    }

    /// The common part of `fmi2Get*Status`: the state check, then `fmi2Discard` with a log
    /// line for a kind that has no value of this type.
    fn status_query(&mut self, func: &str, kind: i32) -> Result<(), fmi2Status> {
        self.allowed_on(func, Interface::CoSimulation, state::GET_STATUS)?;
        self.log.call(|| format!("{func}(kind={kind})"));
        Ok(())
    }

    fn status_discard(&mut self, func: &str, kind: i32, why: &str) -> fmi2Status {
        self.log.warning(&format!("{func}: status kind {kind} not available: {why}"));
        fmi2Discard
    }

    /// `fmi2GetStatus`: `fmi2DoStepStatus` exists only after `fmi2DoStep` returned
    /// `fmi2Pending`, which never happens here: `fmi2Discard`.
    pub fn get_status(&mut self, kind: i32) -> fmi2Status {
        const F: &str = "fmi2GetStatus";
        if let Err(s) = self.status_query(F, kind) {
            return s;
        }
        self.status_discard(F, kind, "fmi2DoStep is synchronous and never returns fmi2Pending")
    }

    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` is the end of the last successful step.
    pub fn get_real_status(&mut self, kind: i32, value: &mut f64) -> fmi2Status {
        const F: &str = "fmi2GetRealStatus";
        if let Err(s) = self.status_query(F, kind) {
            return s;
        }
        if kind == STATUS_LAST_SUCCESSFUL_TIME {
            *value = self.last_successful_time;
            fmi2OK
        } else {
            self.status_discard(F, kind, "only fmi2LastSuccessfulTime is a Real status")
        }
    }

    pub fn get_integer_status(&mut self, kind: i32) -> fmi2Status {
        const F: &str = "fmi2GetIntegerStatus";
        if let Err(s) = self.status_query(F, kind) {
            return s;
        }
        self.status_discard(F, kind, "FMI 2.0 defines no Integer status")
    }

    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the slave never asks to
    /// terminate the simulation).
    pub fn get_boolean_status(&mut self, kind: i32, value: &mut bool) -> fmi2Status {
        const F: &str = "fmi2GetBooleanStatus";
        if let Err(s) = self.status_query(F, kind) {
            return s;
        }
        if kind == STATUS_TERMINATED {
            *value = false;
            fmi2OK
        } else {
            self.status_discard(F, kind, "only fmi2Terminated is a Boolean status")
        }
    }

    /// `fmi2GetStringStatus`: `fmi2PendingStatus` exists only during an asynchronous step.
    pub fn get_string_status(&mut self, kind: i32) -> fmi2Status {
        const F: &str = "fmi2GetStringStatus";
        if let Err(s) = self.status_query(F, kind) {
            return s;
        }
        let why = if kind == STATUS_PENDING {
            "no asynchronous step is pending"
        } else {
            "only fmi2PendingStatus is a String status"
        };
        self.status_discard(F, kind, why)
    }

    /// A snapshot of everything that defines the instance's future behaviour.
    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            model: self.model.clone(),
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_successful_time: self.last_successful_time,
        }
    }

    /// Whether `s` was taken from an instance of this one's interface (a CS state cannot be
    /// restored into an ME instance: their call-sequence states differ).
    pub fn accepts(&self, s: &Snapshot<M>) -> bool {
        use FmiState::*;
        match s.state {
            StepComplete | StepInProgress | StepFailed | StepCanceled => self.interface == Interface::CoSimulation,
            EventMode | ContinuousTimeMode => self.interface == Interface::ModelExchange,
            _ => true,
        }
    }

    /// Make the instance what it was when `s` was taken.
    pub fn restore(&mut self, s: &Snapshot<M>) {
        self.outputs_stale = self.interface == Interface::ModelExchange;
        self.model = s.model.clone();
        self.state = s.state;
        self.time = s.time;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        self.last_successful_time = s.last_successful_time;
        self.init_dirty = true;
    }
}

/// The Model Exchange operations (FMI 2.0 section 3.2).
impl<M: ModelExchangeModel> Instance<M> {
    /// The length check of the state and indicator arrays.
    fn count(&mut self, func: &str, what: &str, n: usize, expect: usize) -> Result<(), fmi2Status> {
        if n == expect {
            Ok(())
        } else {
            Err(self.fail(func, format!("{what} = {n}, but the model has {expect}")))
        }
    }

    pub fn set_time(&mut self, t: f64) -> fmi2Status {
        const F: &str = "fmi2SetTime";
        if let Err(s) = self.allowed(F, state::SET_TIME) {
            return s;
        }
        self.log.call(|| format!("{F}(time={t})"));
        if !t.is_finite() {
            return self.fail(F, format!("time = {t} is not finite"));
        }
        self.time = t;
        self.model.set_time(t);
        self.outputs_stale = true;
        fmi2OK
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> fmi2Status {
        const F: &str = "fmi2SetContinuousStates";
        if let Err(s) = self.allowed(F, state::SET_CONTINUOUS_STATES) {
            return s;
        }
        if let Err(s) = self.count(F, "nx", x.len(), M::N_STATES) {
            return s;
        }
        if let Err(e) = self.model.set_continuous_states(x) {
            return self.fail(F, e);
        }
        self.outputs_stale = true;
        fmi2OK
    }

    pub fn get_derivatives(&mut self, out: &mut [f64]) -> fmi2Status {
        const F: &str = "fmi2GetDerivatives";
        if let Err(s) = self.allowed(F, state::GET_DERIVATIVES) {
            return s;
        }
        if let Err(s) = self.count(F, "nx", out.len(), M::N_STATES) {
            return s;
        }
        self.model.derivatives(out);
        if out.iter().any(|v| !v.is_finite()) {
            // Section 3.2.4: fmi2Discard asks the integrator for a smaller step.
            self.log.warning(&format!("{F}: a derivative is not finite at t = {}", self.time));
            return fmi2Discard;
        }
        fmi2OK
    }

    pub fn get_event_indicators(&mut self, out: &mut [f64]) -> fmi2Status {
        const F: &str = "fmi2GetEventIndicators";
        if let Err(s) = self.allowed(F, state::GET_EVENT_INDICATORS) {
            return s;
        }
        if let Err(s) = self.count(F, "ni", out.len(), M::N_EVENT_INDICATORS) {
            return s;
        }
        if let Err(s) = self.refresh_initial(F) {
            return s;
        }
        self.model.event_indicators(out);
        fmi2OK
    }

    pub fn get_continuous_states(&mut self, out: &mut [f64]) -> fmi2Status {
        const F: &str = "fmi2GetContinuousStates";
        if let Err(s) = self.allowed(F, state::GET_CONTINUOUS_STATES) {
            return s;
        }
        if let Err(s) = self.count(F, "nx", out.len(), M::N_STATES) {
            return s;
        }
        if let Err(s) = self.refresh_initial(F) {
            return s;
        }
        self.model.continuous_states(out);
        fmi2OK
    }

    pub fn get_nominals(&mut self, out: &mut [f64]) -> fmi2Status {
        const F: &str = "fmi2GetNominalsOfContinuousStates";
        if let Err(s) = self.allowed(F, state::GET_NOMINALS) {
            return s;
        }
        if let Err(s) = self.count(F, "nx", out.len(), M::N_STATES) {
            return s;
        }
        self.model.nominals(out);
        fmi2OK
    }

    pub fn enter_event_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterEventMode";
        if let Err(s) = self.allowed(F, state::ENTER_EVENT_MODE) {
            return s;
        }
        self.log.call(|| format!("{F} at t = {}", self.time));
        self.state = FmiState::EventMode;
        fmi2OK
    }

    /// `fmi2NewDiscreteStates`: one step of the event iteration. Returns the status and
    /// (states changed, next time event).
    pub fn new_discrete_states(&mut self) -> (fmi2Status, bool, Option<f64>) {
        const F: &str = "fmi2NewDiscreteStates";
        if let Err(s) = self.allowed(F, state::NEW_DISCRETE_STATES) {
            return (s, false, None);
        }
        let (changed, next) = self.model.event_update();
        self.outputs_stale = true;
        self.log.call(|| format!("{F} at t = {}: states changed {changed}, next time event {next:?}", self.time));
        (fmi2OK, changed, next)
    }

    pub fn enter_continuous_time_mode(&mut self) -> fmi2Status {
        const F: &str = "fmi2EnterContinuousTimeMode";
        if let Err(s) = self.allowed(F, state::ENTER_CONTINUOUS_TIME_MODE) {
            return s;
        }
        self.log.call(|| F.to_string());
        self.state = FmiState::ContinuousTimeMode;
        fmi2OK
    }

    /// `fmi2CompletedIntegratorStep`: the model has no step events and never asks to stop.
    pub fn completed_integrator_step(&mut self) -> fmi2Status {
        const F: &str = "fmi2CompletedIntegratorStep";
        if let Err(s) = self.allowed(F, state::COMPLETED_INTEGRATOR_STEP) {
            return s;
        }
        self.last_successful_time = self.time;
        fmi2OK
    }
}

#[cfg(test)]
mod tests {
    use super::resource_dir;

    #[test]
    fn file_uris_become_local_directories() {
        assert_eq!(resource_dir("file:///tmp/agv%20plant/resources").as_deref(), Some("/tmp/agv plant/resources"));
        assert_eq!(resource_dir("file:/tmp/r").as_deref(), Some("/tmp/r"));
        assert_eq!(resource_dir("file://localhost/tmp/r").as_deref(), Some("/tmp/r"));
        assert_eq!(resource_dir("file:///a%2").as_deref(), Some("/a%2"));
        assert_eq!(resource_dir("http://example/r"), None);
        assert_eq!(resource_dir("file://otherhost/r"), None);
    }
}
