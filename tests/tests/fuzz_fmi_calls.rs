//! Fuzzing of the plant FMU's C interface (issue 23 item 4): random sequences of FMI 2.0
//! calls, legal and illegal, with random arguments (NULL pointers, wrong state counts,
//! unknown and wrongly typed value references, NaN and infinite values and times, foreign
//! FMU states, corrupted serialized states), on up to four Co-Simulation and Model Exchange
//! instances at once, calling the exported functions in process.
//!
//! The oracle is written here from the FMI 2.0 standard (the Co-Simulation and Model
//! Exchange state machines of sections 4.2.4 and 3.2.3, the settability rules of section
//! 2.2.7, the capability flags) and the variable table parsed from modelDescription.xml by
//! the importer, not from the FMU's own tables. It says whether a call is illegal; the
//! properties are that nothing crashes, that every illegal call is refused (`fmi2Error` or
//! `fmi2Fatal`, a NULL instance for `fmi2Instantiate`), and that every status is one of the
//! six of the standard.
//!
//! Every `fmi2Error` puts the instance in the standard's error state (section 2.1.3), where
//! only reset, free, restoring an FMU state, the FMU-state functions and reads for debugging
//! are allowed, so the oracle checks that the FMU refuses the rest there too. An accepted
//! corrupted serialized state leaves the instance in an unknown state that the oracle does
//! not judge until a reset. `fmi2Fatal` (the FMU's sign of an internal panic) fails the test.
//!
//! Case count: `FUZZ_CASES` (sequences), else a CI-sized default.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::ptr::{null, null_mut};

use agv::fmu::description::{Causality, Initial, ModelDescription, VarType, Variability};
use agv_plant::fmi::exports as fmi;
use fmi_sys::fmi2Status::{self, *};
use fmi_sys::*;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

fn config(default: u32) -> Config {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default);
    Config { cases, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..Config::default() }
}

const XML: &str = include_str!("../../modelDescription/modelDescription.xml");

// ---- a silent logger ----------------------------------------------------------------------

/// The FMU calls its logger as `logger(env, name, status, category, "%s", message)`; a
/// function with that one extra pointer argument is ABI-compatible with the variadic type
/// on x86_64 System V and AArch64 Linux for this call.
unsafe extern "C" fn quiet_logger(
    _env: fmi2ComponentEnvironment,
    _name: fmi2String,
    _status: fmi2Status,
    category: fmi2String,
    _fmt: fmi2String,
    message: *const c_char,
) {
    // Read both strings: a dangling pointer from the FMU would show here.
    for p in [category, message] {
        if !p.is_null() {
            // SAFETY: the FMU passes NUL-terminated strings.
            let _ = unsafe { CStr::from_ptr(p) }.to_bytes().len();
        }
    }
}

fn callbacks() -> Box<fmi2CallbackFunctions> {
    type Fixed =
        unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, *const c_char);
    // SAFETY: see quiet_logger.
    let logger = unsafe {
        std::mem::transmute::<
            Fixed,
            unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...),
        >(quiet_logger)
    };
    Box::new(fmi2CallbackFunctions {
        logger: Some(logger),
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    })
}

// ---- the oracle ---------------------------------------------------------------------------

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Iface {
    Cs,
    Me,
}

/// The states of FMI 2.0's two machines (StepInProgress and StepCanceled are never reached:
/// the FMU declares no asynchronous stepping).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum S {
    Instantiated,
    Init,
    StepComplete,
    StepFailed,
    EventMode,
    ContinuousTime,
    Terminated,
    /// After any fmi2Error (section 2.1.3: the instance may only be reset, freed, restored
    /// from an FMU state, or read for debugging).
    Error,
    /// After an accepted corrupted FMU state: nothing is known, nothing is judged until a
    /// reset.
    Unknown,
}

/// A variable as the oracle sees it.
#[derive(Debug, Clone, Copy)]
struct Var {
    vr: u32,
    ty: VarType,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
}

impl Var {
    /// FMI 2.0 section 2.2.7: the default of `initial` when the description omits it.
    fn initial(&self) -> Option<Initial> {
        self.initial.or(match (self.causality, self.variability) {
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output | Causality::Local, Variability::Constant) => Some(Initial::Exact),
            (Causality::Output | Causality::Local, _) => Some(Initial::Calculated),
            _ => None,
        })
    }

    /// May it be set in state `s` (section 2.2.7)?
    fn settable(&self, s: S) -> bool {
        let input = self.causality == Causality::Input;
        let initial = self.initial();
        match s {
            S::Instantiated => {
                input
                    || (self.variability != Variability::Constant
                        && matches!(initial, Some(Initial::Exact | Initial::Approx)))
            }
            S::Init => input || (self.variability != Variability::Constant && initial == Some(Initial::Exact)),
            S::StepComplete | S::EventMode => {
                input || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
            }
            S::ContinuousTime => input && self.variability == Variability::Continuous && self.ty == VarType::Real,
            _ => false,
        }
    }
}

struct Model {
    vars: Vec<Var>,
    nx: usize,
    nz: usize,
    guid: String,
}

fn model() -> Model {
    let md = ModelDescription::parse(XML).unwrap();
    let vars = md
        .variables
        .iter()
        .map(|v| Var {
            vr: v.value_reference,
            ty: v.var_type,
            causality: v.causality,
            variability: v.variability,
            initial: v.initial,
        })
        .collect();
    let nx = md.variables.iter().filter(|v| v.name.starts_with("der_state_")).count();
    Model { vars, nx, nz: md.number_of_event_indicators.unwrap_or(0) as usize, guid: md.guid.clone() }
}

// ---- the calls ------------------------------------------------------------------------------

/// A value reference: an index into the model's variables, or an unknown one.
#[derive(Debug, Clone, Copy)]
enum Vr {
    Known(usize),
    Unknown(u32),
}

/// Values: ordinary, or awkward.
fn real() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -50.0..50.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-0.0),
        1 => any::<f64>(),
    ]
}

/// Communication steps: ordinary ones, and sizes that must be refused or cost nothing
/// (long finite steps would only make the campaign slow).
fn step_size() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => 0.001..0.05f64,
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(-1.0),
            Just(0.0),
            Just(-0.0),
            Just(1e300),
            Just(1e-300)
        ],
    ]
}

fn vr() -> impl Strategy<Value = Vr> {
    prop_oneof![
        6 => any::<usize>().prop_map(Vr::Known),
        1 => prop_oneof![Just(u32::MAX), Just(999_999u32), 0..5000u32].prop_map(Vr::Unknown),
    ]
}

#[derive(Debug, Clone)]
enum Call {
    Instantiate { kind: c_int, guid: u8, null_name: bool, no_logger: bool },
    Free,
    Setup { tol: Option<f64>, start: f64, stop: Option<f64> },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    DebugLogging { on: bool, categories: u8 },
    GetReal { vrs: Vec<Vr>, null_vr: bool, null_value: bool },
    SetReal { vrs: Vec<Vr>, values: Vec<f64>, null_vr: bool, null_value: bool },
    GetInteger { vrs: Vec<Vr>, null_value: bool },
    SetInteger { vrs: Vec<Vr>, values: Vec<i32> },
    GetBoolean { vrs: Vec<Vr> },
    SetBoolean { vrs: Vec<Vr>, values: Vec<i32> },
    GetString { vrs: Vec<Vr> },
    SetString { vrs: Vec<Vr>, null_strings: bool },
    DoStep { at_own_time: bool, t: f64, h: f64 },
    GetState { slot: usize, null: bool },
    SetState { slot: usize, from_other: bool },
    FreeState { slot: usize, null: bool },
    Serialize { slot: usize },
    Deserialize { blob: usize, flip: Option<(usize, u8)>, cut: Option<usize> },
    EnterEventMode,
    NewDiscreteStates { null: bool },
    EnterContinuousTime,
    CompletedStep { null: bool },
    SetTime { t: f64 },
    SetStates { n: usize, null: bool, bad: Option<f64> },
    GetDerivatives { n: usize, null: bool },
    GetIndicators { n: usize, null: bool },
    GetStates { n: usize, null: bool },
    GetNominals { n: usize, null: bool },
    Status { which: u8, kind: c_int, null: bool },
    CancelStep,
    Capability { which: u8 },
    NullComponent { which: u8 },
}

fn count() -> impl Strategy<Value = usize> {
    prop_oneof![4 => Just(usize::MAX), 1 => 0usize..40]
}

fn call() -> impl Strategy<Value = Call> {
    let vrs = || prop::collection::vec(vr(), 0..4);
    prop_oneof![
        2 => (prop_oneof![4 => Just(1), 3 => Just(0), 1 => Just(2), 1 => Just(-1)], prop_oneof![6 => Just(0u8), 1 => Just(1), 1 => Just(2)], prop::bool::weighted(0.05), prop::bool::weighted(0.05))
            .prop_map(|(kind, guid, null_name, no_logger)| Call::Instantiate { kind, guid, null_name, no_logger }),
        1 => Just(Call::Free),
        2 => (prop::option::of(real()), real(), prop::option::of(real())).prop_map(|(tol, start, stop)| Call::Setup { tol, start, stop }),
        3 => Just(Call::EnterInit),
        3 => Just(Call::ExitInit),
        1 => Just(Call::Terminate),
        1 => Just(Call::Reset),
        1 => (any::<bool>(), 0u8..3).prop_map(|(on, categories)| Call::DebugLogging { on, categories }),
        3 => (vrs(), prop::bool::weighted(0.05), prop::bool::weighted(0.05)).prop_map(|(vrs, null_vr, null_value)| Call::GetReal { vrs, null_vr, null_value }),
        5 => (vrs(), prop::collection::vec(real(), 4), prop::bool::weighted(0.05), prop::bool::weighted(0.05))
            .prop_map(|(vrs, values, null_vr, null_value)| Call::SetReal { vrs, values, null_vr, null_value }),
        1 => (vrs(), prop::bool::weighted(0.1)).prop_map(|(vrs, null_value)| Call::GetInteger { vrs, null_value }),
        1 => (vrs(), prop::collection::vec(any::<i32>(), 4)).prop_map(|(vrs, values)| Call::SetInteger { vrs, values }),
        1 => vrs().prop_map(|vrs| Call::GetBoolean { vrs }),
        1 => (vrs(), prop::collection::vec(prop_oneof![Just(0), Just(1), any::<i32>()], 4)).prop_map(|(vrs, values)| Call::SetBoolean { vrs, values }),
        1 => vrs().prop_map(|vrs| Call::GetString { vrs }),
        1 => (vrs(), any::<bool>()).prop_map(|(vrs, null_strings)| Call::SetString { vrs, null_strings }),
        6 => (prop::bool::weighted(0.9), real(), step_size()).prop_map(|(at_own_time, t, h)| Call::DoStep { at_own_time, t, h }),
        2 => (0usize..4, prop::bool::weighted(0.05)).prop_map(|(slot, null)| Call::GetState { slot, null }),
        2 => (0usize..4, prop::bool::weighted(0.2)).prop_map(|(slot, from_other)| Call::SetState { slot, from_other }),
        1 => (0usize..4, prop::bool::weighted(0.05)).prop_map(|(slot, null)| Call::FreeState { slot, null }),
        1 => (0usize..4).prop_map(|slot| Call::Serialize { slot }),
        1 => (any::<usize>(), prop::option::weighted(0.3, (any::<usize>(), 1u8..=255)), prop::option::weighted(0.2, any::<usize>()))
            .prop_map(|(blob, flip, cut)| Call::Deserialize { blob, flip, cut }),
        2 => Just(Call::EnterEventMode),
        3 => prop::bool::weighted(0.05).prop_map(|null| Call::NewDiscreteStates { null }),
        3 => Just(Call::EnterContinuousTime),
        2 => prop::bool::weighted(0.05).prop_map(|null| Call::CompletedStep { null }),
        3 => real().prop_map(|t| Call::SetTime { t }),
        3 => (count(), prop::bool::weighted(0.05), prop::option::weighted(0.2, real())).prop_map(|(n, null, bad)| Call::SetStates { n, null, bad }),
        3 => (count(), prop::bool::weighted(0.05)).prop_map(|(n, null)| Call::GetDerivatives { n, null }),
        2 => (count(), prop::bool::weighted(0.05)).prop_map(|(n, null)| Call::GetIndicators { n, null }),
        2 => (count(), prop::bool::weighted(0.05)).prop_map(|(n, null)| Call::GetStates { n, null }),
        1 => (count(), prop::bool::weighted(0.05)).prop_map(|(n, null)| Call::GetNominals { n, null }),
        1 => (0u8..5, -1..5 as c_int, prop::bool::weighted(0.1)).prop_map(|(which, kind, null)| Call::Status { which, kind, null }),
        1 => Just(Call::CancelStep),
        1 => (0u8..3).prop_map(|which| Call::Capability { which }),
        1 => (0u8..8).prop_map(|which| Call::NullComponent { which }),
    ]
}

/// One instance under test and what the oracle knows of it.
struct Inst {
    c: fmi2Component,
    iface: Iface,
    s: S,
    time: f64,
    slots: [fmi2FMUstate; 4],
    /// The oracle state and interface each saved FMU state was taken in.
    slot_states: [Option<(S, Iface)>; 4],
    _callbacks: Box<fmi2CallbackFunctions>,
}

/// A serialized FMU state and the oracle state it was saved in.
struct Blob {
    bytes: Vec<u8>,
    s: S,
    iface: Iface,
}

/// The counts of one campaign.
#[derive(Default, Debug)]
struct Tally {
    calls: u64,
    illegal: u64,
    refused_legal: u64,
}

struct Run<'a> {
    m: &'a Model,
    insts: Vec<Inst>,
    blobs: Vec<Blob>,
    tally: &'a mut Tally,
}

fn ok(st: fmi2Status) -> bool {
    matches!(st, fmi2OK | fmi2Warning)
}

impl Run<'_> {
    /// Resolve value references for a call of base type `want` (Enumeration is accessed as
    /// Integer): the list, and whether every one is a variable of that type.
    fn vrs(&self, vrs: &[Vr], want: VarType) -> (Vec<u32>, bool, Vec<Option<Var>>) {
        let mut out = Vec::with_capacity(vrs.len());
        let mut vars = Vec::with_capacity(vrs.len());
        let mut all_match = true;
        for v in vrs {
            match *v {
                Vr::Known(i) => {
                    let var = self.m.vars[i % self.m.vars.len()];
                    let ty = if var.ty == VarType::Enumeration { VarType::Integer } else { var.ty };
                    all_match &= ty == want;
                    out.push(var.vr);
                    vars.push(Some(var));
                }
                Vr::Unknown(u) => {
                    // An "unknown" reference may collide with a real one: judge it by the table.
                    let var = self.m.vars.iter().find(|x| x.vr == u).copied();
                    let ty = var.map(|x| if x.ty == VarType::Enumeration { VarType::Integer } else { x.ty });
                    all_match &= ty == Some(want);
                    out.push(u);
                    vars.push(var);
                }
            }
        }
        (out, all_match, vars)
    }

    /// Run one call on instance `k` (or create one); check the oracle's verdict.
    fn step(&mut self, k: usize, call: &Call) {
        use S::*;
        if let Call::Instantiate { kind, guid, null_name, no_logger } = call {
            if self.insts.len() >= 4 {
                return;
            }
            let name = CString::new(format!("fuzz{}", self.insts.len())).unwrap();
            let good_guid = CString::new(self.m.guid.as_str()).unwrap();
            let bad_guid = CString::new("{not-the-guid}").unwrap();
            let resources = CString::new("file:///tmp/agv-fuzz/resources").unwrap();
            let mut cb = callbacks();
            if *no_logger {
                cb.logger = None;
            }
            let g = match guid {
                0 => good_guid.as_ptr(),
                1 => bad_guid.as_ptr(),
                _ => null(),
            };
            let n = if *null_name { null() } else { name.as_ptr() };
            // SAFETY: valid strings or NULL; the callbacks outlive the instance (kept in Inst).
            let c = unsafe { fmi::fmi2Instantiate(n, *kind, g, resources.as_ptr(), &*cb, fmi2False, fmi2False) };
            self.tally.calls += 1;
            let illegal = *guid != 0 || !(*kind == 0 || *kind == 1);
            if illegal {
                self.tally.illegal += 1;
                assert!(c.is_null(), "fmi2Instantiate accepted {call:?}");
            }
            if !c.is_null() {
                let iface = if *kind == 0 { Iface::Me } else { Iface::Cs };
                self.insts.push(Inst {
                    c,
                    iface,
                    s: Instantiated,
                    time: 0.0,
                    slots: [null_mut(); 4],
                    slot_states: [None; 4],
                    _callbacks: cb,
                });
            }
            return;
        }
        if self.insts.is_empty() {
            return;
        }
        let k = k % self.insts.len();
        let (m, nx, nz) = (self.m, self.m.nx, self.m.nz);
        let (s, iface, c) = (self.insts[k].s, self.insts[k].iface, self.insts[k].c);
        let cs = iface == Iface::Cs;
        let me = !cs;
        let get_states =
            matches!(s, Init | StepComplete | StepFailed | EventMode | ContinuousTime | Terminated | Error);
        let set_states = matches!(s, Instantiated | Init | StepComplete | EventMode | ContinuousTime);
        // Some(true): illegal, must be refused; Some(false): legal; None: not judged.
        let judge = |illegal: bool| if s == Unknown { None } else { Some(illegal) };
        let mut next = s;
        let (verdict, st): (Option<bool>, fmi2Status) = match call {
            Call::Instantiate { .. } => unreachable!(),
            Call::Free => {
                let inst = self.insts.remove(k);
                for mut p in inst.slots {
                    if !p.is_null() {
                        // SAFETY: a state of this instance, freed once.
                        unsafe { fmi::fmi2FreeFMUstate(inst.c, &mut p) };
                    }
                }
                // SAFETY: a live instance, freed once (removed from the pool).
                unsafe { fmi::fmi2FreeInstance(inst.c) };
                self.tally.calls += 1;
                return;
            }
            Call::Setup { tol, start, stop } => {
                let st = unsafe {
                    fmi::fmi2SetupExperiment(
                        c,
                        tol.is_some() as fmi2Boolean,
                        tol.unwrap_or(0.0),
                        *start,
                        stop.is_some() as fmi2Boolean,
                        stop.unwrap_or(0.0),
                    )
                };
                if ok(st) {
                    self.insts[k].time = *start;
                }
                (judge(s != Instantiated), st)
            }
            Call::EnterInit => {
                next = Init;
                (judge(s != Instantiated), unsafe { fmi::fmi2EnterInitializationMode(c) })
            }
            Call::ExitInit => {
                next = if cs { StepComplete } else { EventMode };
                (judge(s != Init), unsafe { fmi::fmi2ExitInitializationMode(c) })
            }
            Call::Terminate => {
                next = Terminated;
                let legal =
                    if cs { matches!(s, StepComplete | StepFailed) } else { matches!(s, EventMode | ContinuousTime) };
                (judge(!legal), unsafe { fmi::fmi2Terminate(c) })
            }
            Call::Reset => {
                next = Instantiated;
                // Allowed everywhere but Fatal; after it the oracle judges again.
                let st = unsafe { fmi::fmi2Reset(c) };
                if ok(st) {
                    self.insts[k].time = 0.0;
                }
                (Some(false), st)
            }
            Call::DebugLogging { on, categories } => {
                let cat = CString::new("logAll").unwrap();
                let cats = [cat.as_ptr()];
                let (n, p) = match categories {
                    0 => (0, null()),
                    1 => (1, cats.as_ptr()),
                    _ => (1, null()),
                };
                let st = unsafe { fmi::fmi2SetDebugLogging(c, *on as fmi2Boolean, n, p) };
                (judge(n > 0 && p.is_null()), st)
            }
            Call::GetReal { vrs, null_vr, null_value } => {
                let (v, typed, _) = self.vrs(vrs, VarType::Real);
                let mut out = vec![0.0; v.len()];
                let vp = if *null_vr { null() } else { v.as_ptr() };
                let op = if *null_value { null_mut() } else { out.as_mut_ptr() };
                let st = unsafe { fmi::fmi2GetReal(c, vp, v.len(), op) };
                let bad_ptr = !v.is_empty() && (*null_vr || *null_value);
                (judge(!get_states || !typed || bad_ptr), st)
            }
            Call::SetReal { vrs, values, null_vr, null_value } => {
                let (v, typed, vars) = self.vrs(vrs, VarType::Real);
                let vals: Vec<f64> = (0..v.len()).map(|i| values[i % values.len()]).collect();
                let vp = if *null_vr { null() } else { v.as_ptr() };
                let op = if *null_value { null() } else { vals.as_ptr() };
                let st = unsafe { fmi::fmi2SetReal(c, vp, v.len(), op) };
                let bad_ptr = !v.is_empty() && (*null_vr || *null_value);
                let not_settable = vars.iter().any(|x| x.is_some_and(|x| !x.settable(s)));
                (judge(!set_states || !typed || bad_ptr || not_settable), st)
            }
            Call::GetInteger { vrs, null_value } => {
                let (v, typed, _) = self.vrs(vrs, VarType::Integer);
                let mut out = vec![0; v.len()];
                let op = if *null_value { null_mut() } else { out.as_mut_ptr() };
                let st = unsafe { fmi::fmi2GetInteger(c, v.as_ptr(), v.len(), op) };
                (judge(!get_states || !typed || (!v.is_empty() && *null_value)), st)
            }
            Call::SetInteger { vrs, values } => {
                let (v, typed, vars) = self.vrs(vrs, VarType::Integer);
                let vals: Vec<i32> = (0..v.len()).map(|i| values[i % values.len()]).collect();
                let st = unsafe { fmi::fmi2SetInteger(c, v.as_ptr(), v.len(), vals.as_ptr()) };
                let not_settable = vars.iter().any(|x| x.is_some_and(|x| !x.settable(s)));
                // Continuous-time mode admits only continuous (Real) inputs.
                let state_ok = set_states && s != ContinuousTime;
                (judge(!state_ok || !typed || not_settable), st)
            }
            Call::GetBoolean { vrs } => {
                let (v, typed, _) = self.vrs(vrs, VarType::Boolean);
                let mut out = vec![0; v.len()];
                let st = unsafe { fmi::fmi2GetBoolean(c, v.as_ptr(), v.len(), out.as_mut_ptr()) };
                (judge(!get_states || !typed), st)
            }
            Call::SetBoolean { vrs, values } => {
                let (v, typed, vars) = self.vrs(vrs, VarType::Boolean);
                let vals: Vec<i32> = (0..v.len()).map(|i| values[i % values.len()]).collect();
                let st = unsafe { fmi::fmi2SetBoolean(c, v.as_ptr(), v.len(), vals.as_ptr()) };
                let not_settable = vars.iter().any(|x| x.is_some_and(|x| !x.settable(s)));
                let state_ok = set_states && s != ContinuousTime;
                (judge(!state_ok || !typed || not_settable), st)
            }
            Call::GetString { vrs } => {
                let (v, typed, _) = self.vrs(vrs, VarType::String);
                let mut out: Vec<fmi2String> = vec![null(); v.len()];
                let st = unsafe { fmi::fmi2GetString(c, v.as_ptr(), v.len(), out.as_mut_ptr()) };
                if ok(st) {
                    for p in out.iter().filter(|p| !p.is_null()) {
                        // SAFETY: the FMU returns NUL-terminated strings valid until the next call.
                        let _ = unsafe { CStr::from_ptr(*p) }.to_bytes().len();
                    }
                }
                (judge(!get_states || !typed), st)
            }
            Call::SetString { vrs, null_strings } => {
                let (v, typed, vars) = self.vrs(vrs, VarType::String);
                let text = CString::new("fuzz").unwrap();
                let vals: Vec<fmi2String> =
                    v.iter().map(|_| if *null_strings { null() } else { text.as_ptr() }).collect();
                let st = unsafe { fmi::fmi2SetString(c, v.as_ptr(), v.len(), vals.as_ptr()) };
                let not_settable = vars.iter().any(|x| x.is_some_and(|x| !x.settable(s)));
                let state_ok = set_states && s != ContinuousTime;
                (judge(!state_ok || !typed || not_settable), st)
            }
            Call::DoStep { at_own_time, t, h } => {
                let t0 = if *at_own_time { self.insts[k].time } else { *t };
                let st = unsafe { fmi::fmi2DoStep(c, t0, *h, fmi2False) };
                if ok(st) {
                    self.insts[k].time = t0 + h;
                }
                if st == fmi2Discard {
                    next = StepFailed;
                }
                // A step needs a positive, finite size (section 4.2.2).
                (judge(!cs || s != StepComplete || !(*h > 0.0) || !h.is_finite() || !t0.is_finite()), st)
            }
            Call::GetState { slot, null } => {
                let inst = &mut self.insts[k];
                let p: *mut fmi2FMUstate = if *null { null_mut() } else { &mut inst.slots[*slot] };
                let st = unsafe { fmi::fmi2GetFMUstate(c, p) };
                if ok(st) && !*null {
                    inst.slot_states[*slot] = Some((s, iface));
                }
                (judge(*null), st)
            }
            Call::SetState { slot, from_other } => {
                let owner = if *from_other { (k + 1) % self.insts.len() } else { k };
                let (p, saved) = (self.insts[owner].slots[*slot], self.insts[owner].slot_states[*slot]);
                let st = unsafe { fmi::fmi2SetFMUstate(c, p) };
                if ok(st) {
                    // The state machine's state travels with the FMU state.
                    next = saved.map_or(Unknown, |x| x.0);
                }
                // A state taken by an instance of the other interface in a state of that
                // interface's machine only (stepping, event or continuous-time mode) cannot
                // describe this one (the standard is silent on the rest; the FMU takes them).
                let foreign = saved.is_some_and(|(ss, si)| {
                    si != iface && matches!(ss, StepComplete | StepFailed | EventMode | ContinuousTime)
                });
                (judge(p.is_null() || foreign), st)
            }
            Call::FreeState { slot, null } => {
                let inst = &mut self.insts[k];
                let p: *mut fmi2FMUstate = if *null { null_mut() } else { &mut inst.slots[*slot] };
                let st = unsafe { fmi::fmi2FreeFMUstate(c, p) };
                if !*null && inst.slots[*slot].is_null() {
                    inst.slot_states[*slot] = None;
                }
                // Not judged: freeing what is not there is a no-op for most FMUs.
                (None, st)
            }
            Call::Serialize { slot } => {
                let (p, saved) = (self.insts[k].slots[*slot], self.insts[k].slot_states[*slot]);
                let mut size = 0usize;
                let st = unsafe { fmi::fmi2SerializedFMUstateSize(c, p, &mut size) };
                if ok(st) {
                    assert!(size < 1 << 24, "serialized size {size}");
                    let mut buf = vec![0u8; size];
                    let st2 = unsafe { fmi::fmi2SerializeFMUstate(c, p, buf.as_mut_ptr() as *mut fmi2Byte, size) };
                    if ok(st2) && self.blobs.len() < 16 {
                        let (bs, biface) = saved.unwrap_or((Unknown, iface));
                        self.blobs.push(Blob { bytes: buf, s: bs, iface: biface });
                    }
                }
                (judge(p.is_null()), st)
            }
            Call::Deserialize { blob, flip, cut } => {
                if self.blobs.is_empty() {
                    return;
                }
                let b = &self.blobs[blob % self.blobs.len()];
                let mut bytes = b.bytes.clone();
                let pristine = flip.is_none() && cut.is_none();
                if let Some((at, x)) = flip {
                    if !bytes.is_empty() {
                        let n = bytes.len();
                        bytes[at % n] ^= x;
                    }
                }
                if let Some(cut) = cut {
                    bytes.truncate(cut % (bytes.len() + 1));
                }
                let (bs, biface) = (b.s, b.iface);
                let slot = blob % 4;
                let inst = &mut self.insts[k];
                // Into a fresh slot: free what is there first (legal, checked above).
                if !inst.slots[slot].is_null() {
                    unsafe { fmi::fmi2FreeFMUstate(c, &mut inst.slots[slot]) };
                    inst.slot_states[slot] = None;
                }
                let mut p: fmi2FMUstate = null_mut();
                let st =
                    unsafe { fmi::fmi2DeSerializeFMUstate(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut p) };
                if ok(st) {
                    inst.slots[slot] = p;
                    // A corrupted state that was accepted restores an unknown state.
                    inst.slot_states[slot] = Some((if pristine { bs } else { Unknown }, biface));
                }
                // Deserialising only makes a state; whether it fits is decided when it is set.
                (None, st)
            }
            Call::EnterEventMode => {
                next = EventMode;
                (judge(!me || !matches!(s, EventMode | ContinuousTime)), unsafe { fmi::fmi2EnterEventMode(c) })
            }
            Call::NewDiscreteStates { null } => {
                let mut info = fmi2EventInfo::default();
                let p: *mut fmi2EventInfo = if *null { null_mut() } else { &mut info };
                (judge(!me || s != EventMode || *null), unsafe { fmi::fmi2NewDiscreteStates(c, p) })
            }
            Call::EnterContinuousTime => {
                next = ContinuousTime;
                (judge(!me || s != EventMode), unsafe { fmi::fmi2EnterContinuousTimeMode(c) })
            }
            Call::CompletedStep { null } => {
                let (mut a, mut b) = (fmi2False, fmi2False);
                let (pa, pb): (*mut fmi2Boolean, *mut fmi2Boolean) =
                    if *null { (null_mut(), null_mut()) } else { (&mut a, &mut b) };
                let st = unsafe { fmi::fmi2CompletedIntegratorStep(c, fmi2True, pa, pb) };
                (judge(!me || s != ContinuousTime || *null), st)
            }
            Call::SetTime { t } => {
                (judge(!me || !matches!(s, EventMode | ContinuousTime)), unsafe { fmi::fmi2SetTime(c, *t) })
            }
            Call::SetStates { n, null, bad } => {
                let n = if *n == usize::MAX { nx } else { *n };
                let mut x = vec![1.0; n.max(nx)];
                if let Some(b) = bad {
                    x[0] = *b;
                }
                let p = if *null { std::ptr::null() } else { x.as_ptr() };
                let st = unsafe { fmi::fmi2SetContinuousStates(c, p, n) };
                (judge(!me || s != ContinuousTime || *null || n != nx), st)
            }
            Call::GetDerivatives { n, null } => {
                me_get(s, me, nx, *n, *null, judge, |p, n| unsafe { fmi::fmi2GetDerivatives(c, p, n) })
            }
            Call::GetIndicators { n, null } => {
                me_get(s, me, nz, *n, *null, judge, |p, n| unsafe { fmi::fmi2GetEventIndicators(c, p, n) })
            }
            Call::GetStates { n, null } => {
                me_get(s, me, nx, *n, *null, judge, |p, n| unsafe { fmi::fmi2GetContinuousStates(c, p, n) })
            }
            Call::GetNominals { n, null } => {
                let n = if *n == usize::MAX { nx } else { *n };
                let mut x = vec![0.0; n.max(nx)];
                let p = if *null { null_mut() } else { x.as_mut_ptr() };
                let st = unsafe { fmi::fmi2GetNominalsOfContinuousStates(c, p, n) };
                // Nominals may be asked for from instantiation on.
                (judge(!me || *null || n != nx), st)
            }
            Call::Status { which, kind, null } => {
                let st = unsafe {
                    match which {
                        0 => {
                            let mut v = fmi2OK;
                            fmi::fmi2GetStatus(c, *kind, if *null { null_mut() } else { &mut v })
                        }
                        1 => {
                            let mut v = 0.0;
                            fmi::fmi2GetRealStatus(c, *kind, if *null { null_mut() } else { &mut v })
                        }
                        2 => {
                            let mut v = 0;
                            fmi::fmi2GetIntegerStatus(c, *kind, if *null { null_mut() } else { &mut v })
                        }
                        3 => {
                            let mut v = 0;
                            fmi::fmi2GetBooleanStatus(c, *kind, if *null { null_mut() } else { &mut v })
                        }
                        _ => {
                            let mut v: fmi2String = std::ptr::null();
                            let st = fmi::fmi2GetStringStatus(c, *kind, if *null { null_mut() } else { &mut v });
                            if ok(st) && !v.is_null() {
                                let _ = CStr::from_ptr(v).to_bytes().len();
                            }
                            st
                        }
                    }
                };
                // Status queries are Co-Simulation functions of an initialised instance.
                (if s == Error { None } else { judge(!cs || matches!(s, Instantiated | Init) || *null) }, st)
            }
            Call::CancelStep => (judge(true), unsafe { fmi::fmi2CancelStep(c) }),
            Call::Capability { which } => {
                // providesDirectionalDerivative, canInterpolateInputs and
                // maxOutputDerivativeOrder are false/0: these may never be called.
                let vr = [m.vars[0].vr];
                let (mut out, one, order) = ([0.0], [1.0], [1 as fmi2Integer]);
                let st = unsafe {
                    match which {
                        0 => fmi::fmi2GetDirectionalDerivative(
                            c,
                            vr.as_ptr(),
                            1,
                            vr.as_ptr(),
                            1,
                            one.as_ptr(),
                            out.as_mut_ptr(),
                        ),
                        1 => fmi::fmi2SetRealInputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), one.as_ptr()),
                        _ => fmi::fmi2GetRealOutputDerivatives(c, vr.as_ptr(), 1, order.as_ptr(), out.as_mut_ptr()),
                    }
                };
                (judge(true), st)
            }
            Call::NullComponent { which } => {
                let n: fmi2Component = null_mut();
                let st = unsafe {
                    match which {
                        0 => fmi::fmi2DoStep(n, 0.0, 0.01, fmi2False),
                        1 => fmi::fmi2SetupExperiment(n, 0, 0.0, 0.0, 0, 0.0),
                        2 => fmi::fmi2GetReal(n, null(), 0, null_mut()),
                        3 => fmi::fmi2Terminate(n),
                        4 => fmi::fmi2Reset(n),
                        5 => fmi::fmi2SetTime(n, 0.0),
                        6 => {
                            let mut info = fmi2EventInfo::default();
                            fmi::fmi2NewDiscreteStates(n, &mut info)
                        }
                        _ => {
                            fmi::fmi2FreeInstance(n);
                            fmi2Error
                        }
                    }
                };
                self.tally.calls += 1;
                self.tally.illegal += 1;
                assert!(matches!(st, fmi2Error | fmi2Fatal), "a NULL instance was accepted ({which}): {st:?}");
                return;
            }
        };
        self.tally.calls += 1;
        assert!(
            matches!(st, fmi2OK | fmi2Warning | fmi2Discard | fmi2Error | fmi2Fatal | fmi2Pending),
            "status out of range"
        );
        assert!(st != fmi2Fatal, "fmi2Fatal (an internal error of the FMU) from {call:?} in {s:?}");
        let inst = &mut self.insts[k];
        match verdict {
            Some(true) => {
                self.tally.illegal += 1;
                assert!(
                    st == fmi2Error,
                    "accepted an illegal call: {call:?} on a {iface:?} instance in {s:?} returned {st:?}"
                );
            }
            Some(false) if ok(st) => inst.s = next,
            Some(false) if st == fmi2Discard && next == S::StepFailed => inst.s = next,
            Some(false) if st == fmi2Error => self.tally.refused_legal += 1,
            Some(false) => {}
            None if ok(st) && matches!(call, Call::Reset | Call::SetState { .. }) => inst.s = next,
            None => {}
        }
        if st == fmi2Error && inst.s != S::Unknown {
            inst.s = S::Error;
        }
    }
}

/// The ME getters of arrays of known length: legal from initialisation on, with exactly that
/// many elements and a non-NULL array.
fn me_get(
    s: S,
    me: bool,
    expected: usize,
    n: usize,
    null: bool,
    judge: impl Fn(bool) -> Option<bool>,
    f: impl FnOnce(*mut f64, usize) -> fmi2Status,
) -> (Option<bool>, fmi2Status) {
    let n = if n == usize::MAX { expected } else { n };
    let mut x = vec![0.0; n.max(expected)];
    let p = if null { null_mut() } else { x.as_mut_ptr() };
    let st = f(p, n);
    // An empty array (no event indicators) needs no pointer.
    let bad_ptr = null && expected > 0;
    (judge(!me || s == S::Instantiated || bad_ptr || n != expected), st)
}

#[test]
fn fuzz_fmi_call_sequences() {
    let m = model();
    assert_eq!((m.nx, m.nz), (37, 16), "the model's sizes from the description");
    let mut total = Tally::default();
    let started = std::time::Instant::now();
    let sequences = std::cell::Cell::new(0u64);
    let tally = std::cell::RefCell::new(&mut total);
    proptest!(config(3000), |(prefix in 0u8..8, calls in prop::collection::vec((any::<usize>(), call()), 1..60))| {
        let r = catch_unwind(AssertUnwindSafe(|| {
            let mut t = tally.borrow_mut();
            let mut run = Run { m: &m, insts: Vec::new(), blobs: Vec::new(), tally: &mut t };
            // Start with an instance of each interface, often initialised (so that random
            // calls also reach stepping, event and continuous-time mode).
            run.step(0, &Call::Instantiate { kind: 1, guid: 0, null_name: false, no_logger: false });
            run.step(0, &Call::Instantiate { kind: 0, guid: 0, null_name: false, no_logger: false });
            let init = [Call::Setup { tol: None, start: 0.0, stop: None }, Call::EnterInit, Call::ExitInit];
            for (bit, k) in [(1u8, 0usize), (2, 1)] {
                if prefix & bit != 0 {
                    init.iter().for_each(|c| run.step(k, c));
                }
            }
            if prefix & 4 != 0 {
                run.step(1, &Call::EnterContinuousTime);
            }
            for (k, c) in &calls {
                run.step(*k, c);
            }
            while !run.insts.is_empty() {
                run.step(0, &Call::Free);
            }
        }));
        prop_assert!(r.is_ok(), "failure on the sequence {calls:?}");
        sequences.set(sequences.get() + 1);
    });
    let t = tally.into_inner();
    println!(
        "FMI call sequences: {} sequences, {} calls, {} illegal (all refused), {} legal calls refused, {:.1} s",
        sequences.get(),
        t.calls,
        t.illegal,
        t.refused_legal,
        started.elapsed().as_secs_f64()
    );
    assert!(t.illegal > 0 && t.calls > t.illegal, "both legal and illegal calls were made");
}

/// Inputs the fuzzer once found accepted, kept as regressions: the Model Exchange getters on
/// a Co-Simulation instance in the states both machines share (here Error, after a refused
/// ME call; also Instantiated for the nominals), and the CS status queries on a terminated
/// ME instance. Both passed the FMU's state masks, which hold those shared states.
#[test]
fn regressions_interface_functions_on_the_other_interface() {
    let m = model();
    let mut tally = Tally::default();
    let mut run = Run { m: &m, insts: Vec::new(), blobs: Vec::new(), tally: &mut tally };
    run.step(0, &Call::Instantiate { kind: 1, guid: 0, null_name: false, no_logger: false });
    run.step(0, &Call::GetNominals { n: usize::MAX, null: false });
    run.step(0, &Call::EnterEventMode);
    assert_eq!(run.insts[0].s, S::Error);
    for call in [
        Call::GetDerivatives { n: usize::MAX, null: false },
        Call::GetIndicators { n: usize::MAX, null: false },
        Call::GetStates { n: usize::MAX, null: false },
        Call::GetNominals { n: usize::MAX, null: false },
    ] {
        run.step(0, &call);
    }
    run.step(0, &Call::Free);
    run.step(0, &Call::Instantiate { kind: 0, guid: 0, null_name: false, no_logger: false });
    for call in [Call::Setup { tol: None, start: 0.0, stop: None }, Call::EnterInit, Call::ExitInit, Call::Terminate] {
        run.step(0, &call);
    }
    assert_eq!(run.insts[0].s, S::Terminated);
    for which in 0..5 {
        run.step(0, &Call::Status { which, kind: 0, null: false });
        // Each refusal moves to Error; a reset-free way back to Terminated is not needed:
        // in Error the queries are not judged, so check the first one only from Terminated.
        if which == 0 {
            assert_eq!(run.insts[0].s, S::Error, "fmi2GetStatus on a terminated ME instance is refused");
        }
    }
    run.step(0, &Call::Free);
    assert_eq!(run.tally.illegal, 7, "{:?}", run.tally);
}

/// Found by the long campaign: a Model Exchange instance in continuous-time mode accepted
/// `fmi2SetInteger` with no values (the function is not allowed there at all). Found while
/// choosing the campaign's step sizes: a step of 1e300 s asked for usize::MAX substeps, a
/// loop without end. Both are refused now.
#[test]
fn regressions_discrete_set_in_continuous_time_and_a_huge_step() {
    let m = model();
    let mut tally = Tally::default();
    let mut run = Run { m: &m, insts: Vec::new(), blobs: Vec::new(), tally: &mut tally };
    run.step(0, &Call::Instantiate { kind: 0, guid: 0, null_name: false, no_logger: false });
    for c in [Call::EnterInit, Call::ExitInit, Call::EnterContinuousTime] {
        run.step(0, &c);
    }
    assert_eq!(run.insts[0].s, S::ContinuousTime);
    run.step(0, &Call::SetInteger { vrs: vec![], values: vec![0] });
    run.step(0, &Call::Free);
    run.step(0, &Call::Instantiate { kind: 1, guid: 0, null_name: false, no_logger: false });
    for c in [Call::EnterInit, Call::ExitInit] {
        run.step(0, &c);
    }
    let started = std::time::Instant::now();
    let c = run.insts[0].c;
    // SAFETY: a live, initialised CS instance.
    let st = unsafe { fmi::fmi2DoStep(c, 0.0, 1e300, fmi2False) };
    assert_eq!(st, fmi2Error, "a step of 1e300 s is refused");
    assert!(started.elapsed().as_secs_f64() < 1.0, "and at once");
    run.step(0, &Call::Free);
    assert_eq!(run.tally.illegal, 1, "{:?}", run.tally);
}
