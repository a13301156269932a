//! The `extern "C"` functions of the FMU: all 44 functions of FMI 2.0, the 25 common ones of
//! section 2.1, the 10 of Model Exchange (section 3.2) and the 9 of Co-Simulation (section
//! 4.2). One library serves both interfaces; `fmi2Instantiate`'s `fmuType` picks the state
//! machine, and a function of the other interface is an illegal call sequence.
//!
//! Each function turns raw pointers into slices (NULL with a non-zero count is an error),
//! runs the safe method of [`Instance`] inside `catch_unwind` (a panic becomes `fmi2Fatal`
//! and a log line, never an unwind into C), and returns the status. A NULL component is
//! answered by `fmi2Error` (there is no logger to tell).
//!
//! `fmi2Instantiate` and the `fmi2Get*Status` functions take their C enum arguments
//! (`fmi2Type`, `fmi2StatusKind`) as `c_int`, which is ABI-identical, so that an out-of-range
//! value from the host is a checked error instead of an invalid Rust enum.
//!
//! # Safety
//!
//! The contract of every function is the FMI 2.0 C API: the component is NULL or a pointer
//! returned by `fmi2Instantiate` and not yet freed, used by one thread at a time; array
//! arguments are NULL or hold at least `n` elements; strings are NULL or NUL-terminated.
//! NULL is checked everywhere; the rest cannot be checked from inside the FMU.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use std::ffi::CStr;
use std::os::raw::{c_char, c_int};
use std::panic::{catch_unwind, AssertUnwindSafe};

use fmi_sys::fmi2Status::{fmi2Error, fmi2Fatal, fmi2OK};
use fmi_sys::*;

use super::instance::{FmiValue, Instance, Interface};
use super::logging::{Logger, CAT_ERROR};
use super::snapshot::Snapshot;
use super::state::{self, FmiState};
use super::vars::GUID;
use crate::model_api::CoSimModel;

type Inst = Instance<crate::ExportedModel>;

/// A boxed snapshot behind an `fmi2FMUstate` pointer; the tag catches (on a best-effort
/// basis) pointers that are not FMU states of this FMU or were already freed.
struct StateBox {
    tag: u64,
    snapshot: Snapshot<crate::ExportedModel>,
}

const STATE_TAG: u64 = 0x4147_5653_5441_5445; // "AGVSTATE"

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// [`guarded_model`] for the exported model.
unsafe fn guarded(c: fmi2Component, func: &str, f: impl FnOnce(&mut Inst) -> fmi2Status) -> fmi2Status {
    guarded_model(c, func, f)
}

/// Run `f` on the instance behind `c`, containing any panic: the instance goes to `Fatal`,
/// the panic message is logged and the call answers `fmi2Fatal`.
unsafe fn guarded_model<M: CoSimModel>(
    c: fmi2Component,
    func: &str,
    f: impl FnOnce(&mut Instance<M>) -> fmi2Status,
) -> fmi2Status {
    if c.is_null() {
        return fmi2Error;
    }
    let inst = c as *mut Instance<M>;
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(status) => status,
        Err(payload) => {
            let msg = panic_message(payload.as_ref());
            let _ = catch_unwind(AssertUnwindSafe(|| {
                let inst = &mut *inst;
                inst.state = FmiState::Fatal;
                inst.log.log(fmi2Fatal, CAT_ERROR, &format!("{func}: internal error (panic): {msg}"));
            }));
            fmi2Fatal
        }
    }
}

/// `n` elements at `p`; `None` if `p` is NULL and `n > 0`.
unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts(p, n))
    }
}

unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

unsafe fn string(p: fmi2String) -> Option<String> {
    (!p.is_null()).then(|| CStr::from_ptr(p).to_string_lossy().into_owned())
}

/// The snapshot behind an `fmi2FMUstate`, if the pointer carries our tag.
unsafe fn state_box<'a>(p: fmi2FMUstate) -> Option<&'a mut StateBox> {
    let b = (p as *mut StateBox).as_mut()?;
    (b.tag == STATE_TAG).then_some(b)
}

// ---- version, platform, logging --------------------------------------------------------

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetDebugLogging";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::SET_DEBUG_LOGGING) {
            return s;
        }
        let Some(cats) = slice(categories, nCategories) else { return inst.null_argument(F, "categories[]") };
        let mut names = Vec::with_capacity(cats.len());
        for &p in cats {
            match string(p) {
                Some(s) => names.push(s),
                None => return inst.null_argument(F, "categories[i]"),
            }
        }
        inst.set_debug_logging(loggingOn != fmi2False, &names)
    })
}

// ---- creation, destruction, initialization ----------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: c_int,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(AssertUnwindSafe(|| {
        let Some(functions) = functions.as_ref() else { return std::ptr::null_mut() };
        if functions.logger.is_none() {
            return std::ptr::null_mut();
        }
        let name = string(instanceName).unwrap_or_default();
        let log = Logger::new(functions.logger, functions.componentEnvironment, &name, loggingOn != fmi2False);
        const F: &str = "fmi2Instantiate";
        if name.is_empty() {
            log.error(&format!("{F}: missing instance name"));
            return std::ptr::null_mut();
        }
        let interface = match fmuType {
            t if t == fmi2Type::fmi2CoSimulation as c_int => Interface::CoSimulation,
            t if t == fmi2Type::fmi2ModelExchange as c_int => Interface::ModelExchange,
            _ => {
                log.error(&format!(
                    "{F}: fmuType = {fmuType} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                ));
                return std::ptr::null_mut();
            }
        };
        match string(fmuGUID) {
            Some(g) if g == GUID => {}
            g => {
                let found = g.map_or_else(|| "NULL".to_owned(), |g| format!("{g:?}"));
                log.error(&format!("{F}: wrong GUID {found}, expected {GUID:?}"));
                return std::ptr::null_mut();
            }
        }
        let resources = string(fmuResourceLocation);
        log.call(|| {
            let location = resources.as_deref().map_or_else(|| "NULL".to_owned(), |r| format!("{r:?}"));
            format!("{F}(instanceName={name:?}, fmuResourceLocation={location})")
        });
        match Inst::with_interface(log, resources.as_deref(), interface) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as fmi2Component,
            Err(e) => {
                let log = Logger::new(functions.logger, functions.componentEnvironment, &name, false);
                log.error(&format!("{F}: {e}"));
                std::ptr::null_mut()
            }
        }
    }))
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    const F: &str = "fmi2FreeInstance";
    if c.is_null() {
        return;
    }
    let mut free = false;
    guarded(c, F, |inst| {
        if inst.allowed(F, state::FREE_INSTANCE).is_ok() {
            inst.log.call(|| F.to_string());
            free = true;
        }
        fmi2OK
    });
    if free {
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(c as *mut Inst))));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    guarded(c, "fmi2SetupExperiment", |inst| {
        inst.setup_experiment(
            (toleranceDefined != fmi2False).then_some(tolerance),
            startTime,
            (stopTimeDefined != fmi2False).then_some(stopTime),
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterInitializationMode", |inst| inst.enter_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2ExitInitializationMode", |inst| inst.exit_initialization_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Terminate", |inst| inst.terminate())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2Reset", |inst| inst.reset())
}

// ---- getting and setting variable values -------------------------------------------------

unsafe fn get_direct<T: FmiValue>(c: fmi2Component, f: &str, vr: *const u32, nvr: usize, value: *mut T) -> fmi2Status {
    guarded(c, f, |inst| {
        if let Err(s) = inst.allowed(f, state::GET_VALUES) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(f, "vr[]") };
        let Some(out) = slice_mut(value, nvr) else { return inst.null_argument(f, "value[]") };
        inst.get(f, vrs, out)
    })
}

unsafe fn set_direct<T: FmiValue>(
    c: fmi2Component,
    f: &str,
    mask: state::Mask,
    vr: *const u32,
    nvr: usize,
    value: *const T,
) -> fmi2Status {
    guarded(c, f, |inst| {
        if let Err(s) = inst.allowed(f, mask) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(f, "vr[]") };
        let Some(values) = slice(value, nvr) else { return inst.null_argument(f, "value[]") };
        inst.set(f, vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    get_direct(c, "fmi2GetReal", vr, nvr, value)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    get_direct(c, "fmi2GetInteger", vr, nvr, value)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2GetBoolean";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::GET_VALUES) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(F, "vr[]") };
        let Some(out) = slice_mut(value, nvr) else { return inst.null_argument(F, "value[]") };
        let mut b = vec![false; nvr];
        let s = inst.get(F, vrs, &mut b);
        if s == fmi2OK {
            for (o, &x) in out.iter_mut().zip(&b) {
                *o = if x { fmi2True } else { fmi2False };
            }
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2GetString";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::GET_VALUES) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(F, "vr[]") };
        if slice_mut(value, nvr).is_none() {
            return inst.null_argument(F, "value[]");
        }
        inst.strings(F, state::GET_VALUES, vrs)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    set_direct(c, "fmi2SetReal", state::SET_VALUES, vr, nvr, value)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    set_direct(c, "fmi2SetInteger", state::SET_DISCRETE_VALUES, vr, nvr, value)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2SetBoolean";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::SET_DISCRETE_VALUES) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(F, "vr[]") };
        let Some(values) = slice(value, nvr) else { return inst.null_argument(F, "value[]") };
        let b: Vec<bool> = values.iter().map(|&v| v != fmi2False).collect();
        inst.set(F, vrs, &b)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    const F: &str = "fmi2SetString";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::SET_DISCRETE_VALUES) {
            return s;
        }
        let Some(vrs) = slice(vr, nvr) else { return inst.null_argument(F, "vr[]") };
        if slice(value, nvr).is_none() {
            return inst.null_argument(F, "value[]");
        }
        inst.strings(F, state::SET_DISCRETE_VALUES, vrs)
    })
}

// ---- FMU state ---------------------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2GetFMUstate";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        let Some(slot) = FMUstate.as_mut() else { return inst.null_argument(F, "FMUstate") };
        inst.log.call(|| F.to_string());
        let snapshot = inst.snapshot();
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(StateBox { tag: STATE_TAG, snapshot })) as fmi2FMUstate;
        } else {
            // FMI 2.0: a non-NULL *FMUstate is an earlier state of this FMU, to be reused.
            match state_box(*slot) {
                Some(b) => b.snapshot = snapshot,
                None => return inst.fail(F, "*FMUstate is neither NULL nor an FMU state of this FMU"),
            }
        }
        fmi2OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2SetFMUstate";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        if FMUstate.is_null() {
            return inst.null_argument(F, "FMUstate");
        }
        let Some(b) = state_box(FMUstate) else { return inst.fail(F, "FMUstate is not an FMU state of this FMU") };
        if !inst.accepts(&b.snapshot) {
            return inst.fail(F, "FMUstate was taken from an instance of the other interface (ME/CS)");
        }
        inst.log.call(|| F.to_string());
        inst.restore(&b.snapshot);
        fmi2OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) -> fmi2Status {
    const F: &str = "fmi2FreeFMUstate";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        let Some(slot) = FMUstate.as_mut() else { return inst.null_argument(F, "FMUstate") };
        if slot.is_null() {
            return fmi2OK;
        }
        let Some(b) = state_box(*slot) else { return inst.fail(F, "*FMUstate is not an FMU state of this FMU") };
        inst.log.call(|| F.to_string());
        b.tag = 0;
        drop(Box::from_raw(b as *mut StateBox));
        *slot = std::ptr::null_mut();
        fmi2OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializedFMUstateSize";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        let Some(b) = state_box(FMUstate) else {
            return inst.fail(F, "FMUstate is NULL or not an FMU state of this FMU");
        };
        let Some(size) = size.as_mut() else { return inst.null_argument(F, "size") };
        *size = b.snapshot.serialize().len();
        fmi2OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    const F: &str = "fmi2SerializeFMUstate";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        let Some(b) = state_box(FMUstate) else {
            return inst.fail(F, "FMUstate is NULL or not an FMU state of this FMU");
        };
        let bytes = b.snapshot.serialize();
        if size != bytes.len() {
            return inst.fail(
                F,
                format!("size = {size}, but the state needs {} bytes (fmi2SerializedFMUstateSize)", bytes.len()),
            );
        }
        let Some(out) = slice_mut(serializedState as *mut u8, size) else {
            return inst.null_argument(F, "serializedState");
        };
        out.copy_from_slice(&bytes);
        fmi2OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    const F: &str = "fmi2DeSerializeFMUstate";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::FMU_STATE) {
            return s;
        }
        let Some(bytes) = slice(serializedState as *const u8, size) else {
            return inst.null_argument(F, "serializedState");
        };
        let Some(slot) = FMUstate.as_mut() else { return inst.null_argument(F, "FMUstate") };
        if !slot.is_null() && state_box(*slot).is_none() {
            return inst.fail(F, "*FMUstate is neither NULL nor an FMU state of this FMU");
        }
        match Snapshot::deserialize(bytes) {
            // As in fmi2GetFMUstate (and fmpy's deSerializeFMUstate): a non-NULL *FMUstate is
            // an earlier state of this FMU, reused; NULL gets a new allocation.
            Ok(snapshot) => {
                match state_box(*slot) {
                    Some(b) => b.snapshot = snapshot,
                    None => *slot = Box::into_raw(Box::new(StateBox { tag: STATE_TAG, snapshot })) as fmi2FMUstate,
                }
                fmi2OK
            }
            Err(e) => inst.fail(F, e),
        }
    })
}

// ---- optional functions that this FMU does not provide -----------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _vUnknown_ref: *const fmi2ValueReference,
    _nUnknown: usize,
    _vKnown_ref: *const fmi2ValueReference,
    _nKnown: usize,
    _dvKnown: *const fmi2Real,
    _dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetDirectionalDerivative";
    guarded(c, F, |inst| inst.unsupported(F, state::DIRECTIONAL_DERIVATIVE, "providesDirectionalDerivative=\"false\""))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2SetRealInputDerivatives";
    guarded(c, F, |inst| {
        inst.unsupported(
            F,
            state::SET_REAL_INPUT_DERIVATIVES,
            "canInterpolateInputs=\"false\": inputs are held constant over a step",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    const F: &str = "fmi2GetRealOutputDerivatives";
    guarded(c, F, |inst| inst.unsupported(F, state::GET_REAL_OUTPUT_DERIVATIVES, "maxOutputDerivativeOrder=\"0\""))
}

// ---- Model Exchange (section 3.2) --------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterEventMode", |inst| inst.enter_event_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(c: fmi2Component, eventInfo: *mut fmi2EventInfo) -> fmi2Status {
    const F: &str = "fmi2NewDiscreteStates";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::NEW_DISCRETE_STATES) {
            return s;
        }
        let Some(info) = eventInfo.as_mut() else { return inst.null_argument(F, "fmi2eventInfo") };
        let (status, changed, next) = inst.new_discrete_states();
        if status == fmi2OK {
            let b = |x: bool| if x { fmi2True } else { fmi2False };
            *info = fmi2EventInfo {
                newDiscreteStatesNeeded: fmi2False,
                terminateSimulation: fmi2False,
                nominalsOfContinuousStatesChanged: fmi2False,
                valuesOfContinuousStatesChanged: b(changed),
                nextEventTimeDefined: b(next.is_some()),
                nextEventTime: next.unwrap_or(0.0),
            };
        }
        status
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2EnterContinuousTimeMode", |inst| inst.enter_continuous_time_mode())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    const F: &str = "fmi2CompletedIntegratorStep";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::COMPLETED_INTEGRATOR_STEP) {
            return s;
        }
        let Some(enter) = enterEventMode.as_mut() else { return inst.null_argument(F, "enterEventMode") };
        let Some(term) = terminateSimulation.as_mut() else { return inst.null_argument(F, "terminateSimulation") };
        let s = inst.completed_integrator_step();
        if s == fmi2OK {
            *enter = fmi2False;
            *term = fmi2False;
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    guarded(c, "fmi2SetTime", |inst| inst.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(c: fmi2Component, x: *const fmi2Real, nx: usize) -> fmi2Status {
    const F: &str = "fmi2SetContinuousStates";
    guarded(c, F, |inst| {
        if let Err(s) = inst.allowed(F, state::SET_CONTINUOUS_STATES) {
            return s;
        }
        let Some(x) = slice(x, nx) else { return inst.null_argument(F, "x[]") };
        inst.set_continuous_states(x)
    })
}

/// The common shape of the ME getters that fill an array of `n` reals.
unsafe fn get_array(
    c: fmi2Component,
    f: &str,
    mask: state::Mask,
    p: *mut fmi2Real,
    n: usize,
    get: impl FnOnce(&mut Inst, &mut [f64]) -> fmi2Status,
) -> fmi2Status {
    guarded(c, f, |inst| {
        if let Err(s) = inst.allowed_on(f, Interface::ModelExchange, mask) {
            return s;
        }
        let Some(out) = slice_mut(p, n) else { return inst.null_argument(f, "the value array") };
        get(inst, out)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(c: fmi2Component, derivatives: *mut fmi2Real, nx: usize) -> fmi2Status {
    get_array(c, "fmi2GetDerivatives", state::GET_DERIVATIVES, derivatives, nx, |i, o| i.get_derivatives(o))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    get_array(c, "fmi2GetEventIndicators", state::GET_EVENT_INDICATORS, eventIndicators, ni, |i, o| {
        i.get_event_indicators(o)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(c: fmi2Component, x: *mut fmi2Real, nx: usize) -> fmi2Status {
    get_array(c, "fmi2GetContinuousStates", state::GET_CONTINUOUS_STATES, x, nx, |i, o| i.get_continuous_states(o))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    get_array(c, "fmi2GetNominalsOfContinuousStates", state::GET_NOMINALS, x_nominal, nx, |i, o| i.get_nominals(o))
}

// ---- stepping and status -----------------------------------------------------------------

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    guarded(c, "fmi2DoStep", |inst| inst.do_step(currentCommunicationPoint, communicationStepSize))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    guarded(c, "fmi2CancelStep", |inst| inst.cancel_step())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: fmi2Component, s: c_int, value: *mut fmi2Status) -> fmi2Status {
    const F: &str = "fmi2GetStatus";
    guarded(c, F, |inst| {
        if let Err(st) = inst.allowed_on(F, Interface::CoSimulation, state::GET_STATUS) {
            return st;
        }
        if value.is_null() {
            return inst.null_argument(F, "value");
        }
        inst.get_status(s)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: fmi2Component, s: c_int, value: *mut fmi2Real) -> fmi2Status {
    const F: &str = "fmi2GetRealStatus";
    guarded(c, F, |inst| {
        if let Err(st) = inst.allowed_on(F, Interface::CoSimulation, state::GET_STATUS) {
            return st;
        }
        let Some(value) = value.as_mut() else { return inst.null_argument(F, "value") };
        inst.get_real_status(s, value)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: fmi2Component, s: c_int, value: *mut fmi2Integer) -> fmi2Status {
    const F: &str = "fmi2GetIntegerStatus";
    guarded(c, F, |inst| {
        if let Err(st) = inst.allowed_on(F, Interface::CoSimulation, state::GET_STATUS) {
            return st;
        }
        if value.is_null() {
            return inst.null_argument(F, "value");
        }
        inst.get_integer_status(s)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: fmi2Component, s: c_int, value: *mut fmi2Boolean) -> fmi2Status {
    const F: &str = "fmi2GetBooleanStatus";
    guarded(c, F, |inst| {
        if let Err(st) = inst.allowed_on(F, Interface::CoSimulation, state::GET_STATUS) {
            return st;
        }
        let Some(value) = value.as_mut() else { return inst.null_argument(F, "value") };
        let mut b = false;
        let st = inst.get_boolean_status(s, &mut b);
        if st == fmi2OK {
            *value = if b { fmi2True } else { fmi2False };
        }
        st
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: fmi2Component, s: c_int, value: *mut fmi2String) -> fmi2Status {
    const F: &str = "fmi2GetStringStatus";
    guarded(c, F, |inst| {
        if let Err(st) = inst.allowed_on(F, Interface::CoSimulation, state::GET_STATUS) {
            return st;
        }
        if value.is_null() {
            return inst.null_argument(F, "value");
        }
        inst.get_string_status(s)
    })
}

// The exported signatures are the fmi-sys typedefs (checked at compile time), except the
// ones that take a C enum as c_int (see the module documentation).
const _: [(); 0] = {
    let _: fmi2GetTypesPlatformTYPE = fmi2GetTypesPlatform;
    let _: fmi2GetVersionTYPE = fmi2GetVersion;
    let _: fmi2SetDebugLoggingTYPE = fmi2SetDebugLogging;
    let _: fmi2FreeInstanceTYPE = fmi2FreeInstance;
    let _: fmi2SetupExperimentTYPE = fmi2SetupExperiment;
    let _: fmi2EnterInitializationModeTYPE = fmi2EnterInitializationMode;
    let _: fmi2ExitInitializationModeTYPE = fmi2ExitInitializationMode;
    let _: fmi2TerminateTYPE = fmi2Terminate;
    let _: fmi2ResetTYPE = fmi2Reset;
    let _: fmi2GetRealTYPE = fmi2GetReal;
    let _: fmi2GetIntegerTYPE = fmi2GetInteger;
    let _: fmi2GetBooleanTYPE = fmi2GetBoolean;
    let _: fmi2GetStringTYPE = fmi2GetString;
    let _: fmi2SetRealTYPE = fmi2SetReal;
    let _: fmi2SetIntegerTYPE = fmi2SetInteger;
    let _: fmi2SetBooleanTYPE = fmi2SetBoolean;
    let _: fmi2SetStringTYPE = fmi2SetString;
    let _: fmi2GetFMUstateTYPE = fmi2GetFMUstate;
    let _: fmi2SetFMUstateTYPE = fmi2SetFMUstate;
    let _: fmi2FreeFMUstateTYPE = fmi2FreeFMUstate;
    let _: fmi2SerializedFMUstateSizeTYPE = fmi2SerializedFMUstateSize;
    let _: fmi2SerializeFMUstateTYPE = fmi2SerializeFMUstate;
    let _: fmi2DeSerializeFMUstateTYPE = fmi2DeSerializeFMUstate;
    let _: fmi2GetDirectionalDerivativeTYPE = fmi2GetDirectionalDerivative;
    let _: fmi2SetRealInputDerivativesTYPE = fmi2SetRealInputDerivatives;
    let _: fmi2GetRealOutputDerivativesTYPE = fmi2GetRealOutputDerivatives;
    let _: fmi2EnterEventModeTYPE = fmi2EnterEventMode;
    let _: fmi2NewDiscreteStatesTYPE = fmi2NewDiscreteStates;
    let _: fmi2EnterContinuousTimeModeTYPE = fmi2EnterContinuousTimeMode;
    let _: fmi2CompletedIntegratorStepTYPE = fmi2CompletedIntegratorStep;
    let _: fmi2SetTimeTYPE = fmi2SetTime;
    let _: fmi2SetContinuousStatesTYPE = fmi2SetContinuousStates;
    let _: fmi2GetDerivativesTYPE = fmi2GetDerivatives;
    let _: fmi2GetEventIndicatorsTYPE = fmi2GetEventIndicators;
    let _: fmi2GetContinuousStatesTYPE = fmi2GetContinuousStates;
    let _: fmi2GetNominalsOfContinuousStatesTYPE = fmi2GetNominalsOfContinuousStates;
    let _: fmi2DoStepTYPE = fmi2DoStep;
    let _: fmi2CancelStepTYPE = fmi2CancelStep;
    []
};

#[cfg(test)]
mod tests {
    //! A panic inside the model must not cross the C boundary.
    use super::*;
    use crate::fmi::instance::Instance;

    /// A model whose step panics.
    #[derive(Clone)]
    struct Panicky(crate::plant::Plant);

    impl CoSimModel for Panicky {
        fn new() -> Self {
            Panicky(crate::plant::Plant::new())
        }
        fn get_real(&self, vr: u32) -> Option<f64> {
            self.0.get_real(vr)
        }
        fn set_real(&mut self, vr: u32, value: f64) -> Result<(), String> {
            self.0.set_real(vr, value)
        }
        fn get_integer(&self, vr: u32) -> Option<i32> {
            self.0.get_integer(vr)
        }
        fn set_integer(&mut self, vr: u32, value: i32) -> Result<(), String> {
            self.0.set_integer(vr, value)
        }
        fn get_boolean(&self, vr: u32) -> Option<bool> {
            self.0.get_boolean(vr)
        }
        fn set_boolean(&mut self, vr: u32, value: bool) -> Result<(), String> {
            self.0.set_boolean(vr, value)
        }
        fn initialize(&mut self, t: f64) -> Result<(), String> {
            self.0.initialize(t)
        }
        fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), String> {
            panic!("model bug")
        }
        fn serialize(&self) -> Vec<u8> {
            self.0.serialize()
        }
        fn deserialize(&mut self, bytes: &[u8]) -> Result<(), String> {
            self.0.deserialize(bytes)
        }
    }

    #[test]
    fn a_panic_becomes_fmi2fatal_and_the_instance_is_fatal() {
        let log = Logger::new(None, std::ptr::null_mut(), "panicky", false);
        let inst: Box<Instance<Panicky>> = Box::new(Instance::new(log, None).unwrap());
        let c = Box::into_raw(inst) as fmi2Component;
        unsafe {
            let run = |f: &dyn Fn(&mut Instance<Panicky>) -> fmi2Status| guarded_model::<Panicky>(c, "test", f);
            assert_eq!(run(&|i| i.setup_experiment(None, 0.0, None)), fmi2OK);
            assert_eq!(run(&|i| i.enter_initialization_mode()), fmi2OK);
            assert_eq!(run(&|i| i.exit_initialization_mode()), fmi2OK);
            assert_eq!(run(&|i| i.do_step(0.0, 0.1)), fmi2Fatal);
            assert_eq!((*(c as *mut Instance<Panicky>)).state(), FmiState::Fatal);
            // In Fatal nothing but fmi2FreeInstance is allowed.
            assert_eq!(run(&|i| i.reset()), fmi2Error);
            assert_eq!(run(&|i| i.do_step(0.0, 0.1)), fmi2Error);
            drop(Box::from_raw(c as *mut Instance<Panicky>));
        }
    }
}
