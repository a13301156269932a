//! A safe wrapper around one FMI 2.0 instance (Co-Simulation, or the common functions of a
//! Model Exchange one): instantiate, set up, initialise, get/set by value reference or by
//! name, step, save/restore/serialise the FMU state, terminate, reset, and free on drop.
//!
//! Every `fmi2Status` is checked: `fmi2Warning` is logged and the call succeeds;
//! `fmi2Discard`, `fmi2Error`, `fmi2Fatal` and `fmi2Pending` become an [`FmuError`] that
//! carries the last message the FMU logged. After `fmi2Fatal` the FMI standard forbids
//! any further call into the FMU, so the wrapper refuses them all and does not even call
//! `fmi2FreeInstance` on drop.
//!
//! FMU log messages reach the `log` crate (target `agv::fmu::log`) through a small C
//! trampoline (`csrc/fmi2_logger.c`) that formats the variadic message with `vsnprintf`.
//!
//! Thread safety: an instance is `Send` and `Sync`. Every call into the FMU holds a
//! per-instance lock, so the instance and its [`FmuState`] handles (which free
//! themselves through the same instance) never call the FMU concurrently. Mutating
//! methods take `&mut self`. Different instances are independent and may run in
//! parallel, as FMI 2.0 allows.

use std::ffi::{CStr, CString};
use std::os::raw::{c_char, c_int, c_void};
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};

use fmi_sys::*;
use thiserror::Error;

use super::archive::ExtractedFmu;
use super::description::{Causality, Interface, ModelDescription, ScalarVariable, VarType, Variability};
use super::library::{Fmi2Functions, Library};

/// The `log` target FMU messages are sent to.
pub const LOG_TARGET: &str = "agv::fmu::log";

/// Errors of FMU calls and of name-based access.
#[derive(Debug, Error)]
pub enum FmuError {
    /// An FMI function returned Discard, Error, Fatal or Pending.
    #[error("{function} failed with {}{}", status_name(*.status), message.as_ref().map(|m| format!(": {m}")).unwrap_or_default())]
    Status {
        /// The FMI function.
        function: &'static str,
        /// What it returned.
        status: fmi2Status,
        /// The last message the FMU logged during the call, if any.
        message: Option<String>,
    },
    /// `fmi2Instantiate` returned NULL.
    #[error("fmi2Instantiate returned NULL for instance {name:?}{}", message.as_ref().map(|m| format!(": {m}")).unwrap_or_default())]
    Instantiate {
        /// The instance name.
        name: String,
        /// The last message the FMU logged, if any.
        message: Option<String>,
    },
    /// The instance returned fmi2Fatal earlier; no call is allowed any more.
    #[error("{function} refused: the FMU returned fmi2Fatal earlier and may not be called again")]
    AfterFatal {
        /// The function that was not called.
        function: &'static str,
    },
    /// No variable of that name.
    #[error("the FMU has no variable named {name:?}")]
    UnknownVariable {
        /// The name.
        name: String,
    },
    /// The variable has another type than the access asked for.
    #[error("variable {name:?} is {actual}, not {expected}")]
    WrongType {
        /// The name.
        name: String,
        /// What the call expected.
        expected: VarType,
        /// What the variable is.
        actual: VarType,
    },
    /// The variable cannot be set (an output, a calculated parameter, a constant...).
    #[error("variable {name:?} cannot be set: it has causality {causality} and variability {variability} (only inputs and parameters can be set)")]
    NotSettable {
        /// The name.
        name: String,
        /// Its causality.
        causality: Causality,
        /// Its variability.
        variability: Variability,
    },
    /// A NaN or infinite real value was refused before reaching the FMU.
    #[error("refusing non-finite value {value} for {name:?}")]
    NonFinite {
        /// The variable name.
        name: String,
        /// The value.
        value: f64,
    },
    /// A textual value could not be parsed for the variable's type.
    #[error("cannot parse {text:?} as a {var_type} value for {name:?}{}", hint(*.var_type))]
    Parse {
        /// The variable name.
        name: String,
        /// The type expected.
        var_type: VarType,
        /// The text.
        text: String,
    },
    /// Value-reference and value slices have different lengths.
    #[error("{function}: {vrs} value references but {values} values")]
    LengthMismatch {
        /// The function.
        function: &'static str,
        /// Number of value references.
        vrs: usize,
        /// Number of values.
        values: usize,
    },
    /// The FMU does not export the function or does not declare the capability.
    #[error("{function} is not available: {reason}")]
    Unsupported {
        /// The function.
        function: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// A string holds an interior NUL byte.
    #[error("string value for value reference {vr} contains a NUL byte")]
    NulInString {
        /// The value reference.
        vr: u32,
    },
    /// An FMU state was used with an instance it does not belong to.
    #[error("the FMU state belongs to another instance")]
    ForeignState,
}

fn hint(t: VarType) -> &'static str {
    match t {
        VarType::Boolean => " (use true/false or 1/0)",
        VarType::Integer | VarType::Enumeration => " (expected an integer)",
        VarType::Real => " (expected a real number)",
        VarType::String => "",
    }
}

/// The name of an FMI status, as in the standard.
pub fn status_name(s: fmi2Status) -> &'static str {
    match s {
        fmi2Status::fmi2OK => "fmi2OK",
        fmi2Status::fmi2Warning => "fmi2Warning",
        fmi2Status::fmi2Discard => "fmi2Discard",
        fmi2Status::fmi2Error => "fmi2Error",
        fmi2Status::fmi2Fatal => "fmi2Fatal",
        fmi2Status::fmi2Pending => "fmi2Pending",
    }
}

/// A typed variable value for name-based access.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Real.
    Real(f64),
    /// Integer or enumeration.
    Integer(i32),
    /// Boolean.
    Boolean(bool),
    /// String.
    String(String),
}

impl Value {
    /// Parse `text` for a variable of type `var`; booleans accept true/false/1/0.
    pub fn parse_for(var: &ScalarVariable, text: &str) -> Result<Self, FmuError> {
        let t = text.trim();
        let err = || FmuError::Parse { name: var.name.clone(), var_type: var.var_type, text: text.to_owned() };
        Ok(match var.var_type {
            VarType::Real => Value::Real(t.parse::<f64>().map_err(|_| err())?),
            VarType::Integer | VarType::Enumeration => Value::Integer(t.parse::<i32>().map_err(|_| err())?),
            VarType::Boolean => Value::Boolean(match t.to_ascii_lowercase().as_str() {
                "true" | "1" => true,
                "false" | "0" => false,
                _ => return Err(err()),
            }),
            VarType::String => Value::String(text.to_owned()),
        })
    }

    fn type_matches(&self, t: VarType) -> bool {
        matches!(
            (self, t),
            (Value::Real(_), VarType::Real)
                | (Value::Integer(_), VarType::Integer | VarType::Enumeration)
                | (Value::Boolean(_), VarType::Boolean)
                | (Value::String(_), VarType::String)
        )
    }

    fn var_type(&self) -> VarType {
        match self {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
            Value::String(_) => VarType::String,
        }
    }
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => f.write_str(v),
        }
    }
}

// ---- logging ----------------------------------------------------------------------------

extern "C" {
    /// The C trampoline (csrc/fmi2_logger.c) with the variadic FMI logger signature.
    fn agv_fmi2_logger(
        env: fmi2ComponentEnvironment,
        instance: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    fn agv_fmi2_allocate(nobj: usize, size: usize) -> *mut c_void;
    fn agv_fmi2_free(obj: *mut c_void);
}

type SinkFn = unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The componentEnvironment handed to the FMU. `#[repr(C)]` with the sink first: the C
/// trampoline reads only that field.
#[repr(C)]
struct LogEnv {
    sink: SinkFn,
    name: String,
    has_message: AtomicBool,
    last_message: Mutex<Option<String>>,
}

impl LogEnv {
    fn take_message(&self) -> Option<String> {
        if !self.has_message.swap(false, Ordering::Relaxed) {
            return None;
        }
        lock(&self.last_message).take()
    }

    fn clear(&self) {
        if self.has_message.swap(false, Ordering::Relaxed) {
            lock(&self.last_message).take();
        }
    }
}

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// Receives every formatted FMU log message.
unsafe extern "C" fn log_sink(
    env: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: env is the LogEnv we passed to fmi2Instantiate (the trampoline checked
        // it is non-NULL); strings are NULL or NUL-terminated per FMI.
        let env = unsafe { &*(env as *const LogEnv) };
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let instance = if instance.is_null() { env.name.clone() } else { text(instance) };
        let category = text(category);
        let message = text(message);
        let status = fmi2Status::from_raw(status);
        let level = match status {
            fmi2Status::fmi2OK | fmi2Status::fmi2Pending => log::Level::Info,
            fmi2Status::fmi2Warning | fmi2Status::fmi2Discard => log::Level::Warn,
            fmi2Status::fmi2Error | fmi2Status::fmi2Fatal => log::Level::Error,
        };
        log::log!(target: LOG_TARGET, level, "[{instance}] {category}: {message}");
        if status >= fmi2Status::fmi2Warning {
            *lock(&env.last_message) =
                Some(if category.is_empty() { message } else { format!("[{category}] {message}") });
            env.has_message.store(true, Ordering::Relaxed);
        }
    });
}

// ---- the instance -------------------------------------------------------------------------

/// What the shared core of an instance protects.
struct Guarded {
    fatal: bool,
}

/// The part of an instance shared with its FMU states; frees the FMU instance last.
struct Core {
    component: fmi2Component,
    functions: Fmi2Functions,
    guarded: Mutex<Guarded>,
    log_env: Box<LogEnv>,
    // Must stay valid for the instance's life: FMUs may keep the pointer.
    _callbacks: Box<fmi2CallbackFunctions>,
    _library: Arc<Library>,
    _archive: Option<Arc<ExtractedFmu>>,
}

// SAFETY: every call into the FMU through `component` happens while `guarded` is locked,
// so the FMU never sees concurrent calls on one instance; the raw pointers are owned.
unsafe impl Send for Core {}
// SAFETY: as above.
unsafe impl Sync for Core {}

impl Core {
    /// Run one FMU call under the lock and check its status.
    fn call(
        &self,
        function: &'static str,
        f: impl FnOnce(&Fmi2Functions, fmi2Component) -> fmi2Status,
    ) -> Result<(), FmuError> {
        let mut g = lock(&self.guarded);
        if g.fatal {
            return Err(FmuError::AfterFatal { function });
        }
        let status = f(&self.functions, self.component);
        self.check(&mut g, function, status)
    }

    fn check(&self, g: &mut Guarded, function: &'static str, status: fmi2Status) -> Result<(), FmuError> {
        match status {
            fmi2Status::fmi2OK => {
                self.log_env.clear();
                Ok(())
            }
            fmi2Status::fmi2Warning => {
                let m = self.log_env.take_message();
                log::warn!(target: LOG_TARGET, "[{}] {function} returned fmi2Warning{}", self.log_env.name, m.map(|m| format!(": {m}")).unwrap_or_default());
                Ok(())
            }
            s => {
                if s == fmi2Status::fmi2Fatal {
                    g.fatal = true;
                }
                Err(FmuError::Status { function, status: s, message: self.log_env.take_message() })
            }
        }
    }
}

impl Drop for Core {
    fn drop(&mut self) {
        let g = lock(&self.guarded);
        if g.fatal {
            log::error!(target: LOG_TARGET, "[{}] not freeing the instance: it returned fmi2Fatal (FMI 2.0 forbids further calls)", self.log_env.name);
            return;
        }
        // SAFETY: component came from fmi2Instantiate of this library and is freed once.
        unsafe { (self.functions.free_instance)(self.component) };
    }
}

/// Where an instance is in the FMI 2.0 Co-Simulation life cycle, as far as the wrapper
/// tracks it (the FMU enforces the full state machine itself).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// After instantiate or reset.
    Instantiated,
    /// Between enter and exit initialisation mode.
    Initialization,
    /// Stepping.
    StepComplete,
    /// After terminate.
    Terminated,
}

/// Options for `fmi2Instantiate`.
#[derive(Debug, Clone, Copy, Default)]
pub struct InstantiateOptions {
    /// `visible` argument.
    pub visible: bool,
    /// `loggingOn`; `None` turns it on when debug logging is enabled for [`LOG_TARGET`].
    pub logging_on: Option<bool>,
}

/// One FMI 2.0 instance (Co-Simulation, or the common part of a Model Exchange one).
pub struct FmuInstance {
    core: Arc<Core>,
    description: Arc<ModelDescription>,
    interface: Interface,
    name: String,
    phase: Phase,
    time: f64,
}

impl std::fmt::Debug for FmuInstance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuInstance")
            .field("name", &self.name)
            .field("phase", &self.phase)
            .field("time", &self.time)
            .finish()
    }
}

/// A saved FMU state (`fmi2FMUstate`), freed with `fmi2FreeFMUstate` on drop. It belongs
/// to the instance that created it and keeps that instance's library loaded.
pub struct FmuState {
    core: Arc<Core>,
    ptr: fmi2FMUstate,
}

// SAFETY: the state pointer is only used under its core's lock.
unsafe impl Send for FmuState {}
// SAFETY: as above; shared references expose nothing.
unsafe impl Sync for FmuState {}

impl std::fmt::Debug for FmuState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuState").field("instance", &self.core.log_env.name).finish()
    }
}

impl Drop for FmuState {
    fn drop(&mut self) {
        if let Some(free) = self.core.functions.free_fmu_state {
            let core = &self.core;
            let ptr = &mut self.ptr;
            // SAFETY: ptr came from fmi2GetFMUstate/fmi2DeSerializeFMUstate of this instance.
            let r = core.call("fmi2FreeFMUstate", |_, c| unsafe { free(c, ptr) });
            if let Err(e) = r {
                log::warn!(target: LOG_TARGET, "[{}] {e}", core.log_env.name);
            }
        }
    }
}

/// Build a `file://` URI for a directory, percent-encoding what is not unreserved.
pub fn file_uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for b in path.to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    if !out.ends_with('/') {
        out.push('/');
    }
    out
}

impl FmuInstance {
    /// Instantiate a loaded library for the interface it was loaded for
    /// ([`Library::interface`]: `fmi2CoSimulation` or `fmi2ModelExchange`; the common
    /// functions of the wrapper serve both, `fmu::me` adds the Model Exchange ones).
    ///
    /// `archive` (the extracted FMU, whose `resources/` is passed as resource location)
    /// is kept alive as long as the instance and its states.
    pub fn instantiate(
        library: Arc<Library>,
        description: Arc<ModelDescription>,
        archive: Option<Arc<ExtractedFmu>>,
        name: &str,
        options: InstantiateOptions,
    ) -> Result<Self, FmuError> {
        let interface = library.interface();
        let fmu_type = match interface {
            Interface::CoSimulation => fmi2Type::fmi2CoSimulation,
            Interface::ModelExchange => fmi2Type::fmi2ModelExchange,
        };
        let functions = *library.functions();
        let log_env = Box::new(LogEnv {
            sink: log_sink,
            name: name.to_owned(),
            has_message: AtomicBool::new(false),
            last_message: Mutex::new(None),
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(agv_fmi2_logger),
            allocateMemory: Some(agv_fmi2_allocate),
            freeMemory: Some(agv_fmi2_free),
            stepFinished: None,
            componentEnvironment: &*log_env as *const LogEnv as *mut c_void,
        });
        let c_name = cstring(name);
        let c_guid = cstring(&description.guid);
        let resources = archive.as_ref().map(|a| file_uri(&a.path().join("resources"))).unwrap_or_default();
        let c_resources = cstring(&resources);
        let logging_on = options.logging_on.unwrap_or_else(|| log::log_enabled!(target: LOG_TARGET, log::Level::Debug));
        // SAFETY: all pointers are valid NUL-terminated strings / a callback struct that
        // outlives the instance (boxed in Core).
        let component = unsafe {
            (functions.instantiate)(
                c_name.as_ptr(),
                fmu_type,
                c_guid.as_ptr(),
                c_resources.as_ptr(),
                &*callbacks,
                fmi_bool(options.visible),
                fmi_bool(logging_on),
            )
        };
        if component.is_null() {
            return Err(FmuError::Instantiate { name: name.to_owned(), message: log_env.take_message() });
        }
        let core = Arc::new(Core {
            component,
            functions,
            guarded: Mutex::new(Guarded { fatal: false }),
            log_env,
            _callbacks: callbacks,
            _library: library,
            _archive: archive,
        });
        let start = description.default_experiment.as_ref().and_then(|d| d.start_time).unwrap_or(0.0);
        Ok(Self { core, description, interface, name: name.to_owned(), phase: Phase::Instantiated, time: start })
    }

    /// One call of a function outside the common/CS table (the Model Exchange functions of
    /// `fmu::me`) under the instance lock, with the same status checking and log capture.
    pub(crate) fn call_raw(
        &self,
        function: &'static str,
        f: impl FnOnce(fmi2Component) -> fmi2Status,
    ) -> Result<(), FmuError> {
        self.core.call(function, |_, c| f(c))
    }

    /// The instance name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The model description.
    pub fn description(&self) -> &Arc<ModelDescription> {
        &self.description
    }

    /// The interface the instance was instantiated for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// Why an optional function of the table is absent.
    fn absent_reason(&self) -> &'static str {
        match self.interface {
            Interface::CoSimulation => "the library does not export it",
            Interface::ModelExchange => "it belongs to Co-Simulation and the instance is a Model Exchange one",
        }
    }

    /// The life-cycle phase the wrapper believes the instance is in.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// The current communication point: start time after setup, then advanced by each
    /// successful [`do_step`](Self::do_step).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// `fmi2SetDebugLogging`.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), FmuError> {
        let owned: Vec<CString> = categories.iter().map(|c| cstring(c)).collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: ptrs holds ptrs.len() valid strings.
        self.core.call("fmi2SetDebugLogging", |f, c| unsafe {
            (f.set_debug_logging)(c, fmi_bool(on), ptrs.len(), ptrs.as_ptr())
        })
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), FmuError> {
        // SAFETY: plain values.
        self.core.call("fmi2SetupExperiment", |f, c| unsafe {
            (f.setup_experiment)(
                c,
                fmi_bool(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start_time,
                fmi_bool(stop_time.is_some()),
                stop_time.unwrap_or(0.0),
            )
        })?;
        self.time = start_time;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.core.call("fmi2EnterInitializationMode", |f, c| unsafe { (f.enter_initialization_mode)(c) })?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.core.call("fmi2ExitInitializationMode", |f, c| unsafe { (f.exit_initialization_mode)(c) })?;
        self.phase = Phase::StepComplete;
        Ok(())
    }

    /// Setup, enter and exit initialisation in one go (parameters must be set before).
    pub fn initialize(&mut self, start_time: f64, stop_time: Option<f64>) -> Result<(), FmuError> {
        self.setup_experiment(None, start_time, stop_time)?;
        self.enter_initialization_mode()?;
        self.exit_initialization_mode()
    }

    /// `fmi2DoStep` from `current_time` over `step`; on success the tracked time becomes
    /// `current_time + step`. `noSetFMUStatePriorToCurrentPoint` is false, so earlier
    /// states stay restorable.
    pub fn do_step(&mut self, current_time: f64, step: f64) -> Result<(), FmuError> {
        let do_step = self.core.functions.do_step.ok_or(FmuError::Unsupported {
            function: "fmi2DoStep",
            reason: "the instance is a Model Exchange one (the host integrates it)",
        })?;
        // SAFETY: plain values.
        self.core.call("fmi2DoStep", |_, c| unsafe { do_step(c, current_time, step, fmi2False) })?;
        self.time = current_time + step;
        Ok(())
    }

    /// `fmi2DoStep` from the tracked time.
    pub fn step(&mut self, step: f64) -> Result<(), FmuError> {
        self.do_step(self.time, step)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.core.call("fmi2Terminate", |f, c| unsafe { (f.terminate)(c) })?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the just-instantiated state.
    pub fn reset(&mut self) -> Result<(), FmuError> {
        // SAFETY: valid component.
        self.core.call("fmi2Reset", |f, c| unsafe { (f.reset)(c) })?;
        self.phase = Phase::Instantiated;
        self.time = self.description.default_experiment.as_ref().and_then(|d| d.start_time).unwrap_or(0.0);
        Ok(())
    }

    // ---- access by value reference ------------------------------------------------------

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), FmuError> {
        same_len("fmi2SetReal", vrs.len(), values.len())?;
        // SAFETY: both slices have vrs.len() elements.
        self.core.call("fmi2SetReal", |f, c| unsafe { (f.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    /// `fmi2GetReal` into a caller buffer (no allocation).
    pub fn get_real_into(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<(), FmuError> {
        same_len("fmi2GetReal", vrs.len(), out.len())?;
        // SAFETY: both slices have vrs.len() elements.
        self.core.call("fmi2GetReal", |f, c| unsafe { (f.get_real)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) })
    }

    /// `fmi2GetReal` into a new vector.
    pub fn get_real(&mut self, vrs: &[u32]) -> Result<Vec<f64>, FmuError> {
        let mut out = vec![0.0; vrs.len()];
        self.get_real_into(vrs, &mut out)?;
        Ok(out)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), FmuError> {
        same_len("fmi2SetInteger", vrs.len(), values.len())?;
        // SAFETY: both slices have vrs.len() elements.
        self.core.call("fmi2SetInteger", |f, c| unsafe { (f.set_integer)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    /// `fmi2GetInteger` into a caller buffer.
    pub fn get_integer_into(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<(), FmuError> {
        same_len("fmi2GetInteger", vrs.len(), out.len())?;
        // SAFETY: both slices have vrs.len() elements.
        self.core
            .call("fmi2GetInteger", |f, c| unsafe { (f.get_integer)(c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) })
    }

    /// `fmi2GetInteger` into a new vector.
    pub fn get_integer(&mut self, vrs: &[u32]) -> Result<Vec<i32>, FmuError> {
        let mut out = vec![0; vrs.len()];
        self.get_integer_into(vrs, &mut out)?;
        Ok(out)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), FmuError> {
        same_len("fmi2SetBoolean", vrs.len(), values.len())?;
        let raw: Vec<fmi2Boolean> = values.iter().map(|&b| fmi_bool(b)).collect();
        // SAFETY: both slices have vrs.len() elements.
        self.core.call("fmi2SetBoolean", |f, c| unsafe { (f.set_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) })
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vrs: &[u32]) -> Result<Vec<bool>, FmuError> {
        let mut raw = vec![fmi2False; vrs.len()];
        // SAFETY: both slices have vrs.len() elements.
        self.core
            .call("fmi2GetBoolean", |f, c| unsafe { (f.get_boolean)(c, vrs.as_ptr(), vrs.len(), raw.as_mut_ptr()) })?;
        Ok(raw.into_iter().map(|b| b != fmi2False).collect())
    }

    /// `fmi2SetString`.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<(), FmuError> {
        same_len("fmi2SetString", vrs.len(), values.len())?;
        let owned = vrs
            .iter()
            .zip(values)
            .map(|(&vr, s)| CString::new(*s).map_err(|_| FmuError::NulInString { vr }))
            .collect::<Result<Vec<_>, _>>()?;
        let ptrs: Vec<fmi2String> = owned.iter().map(|s| s.as_ptr()).collect();
        // SAFETY: both slices have vrs.len() elements; strings outlive the call.
        self.core.call("fmi2SetString", |f, c| unsafe { (f.set_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) })
    }

    /// `fmi2GetString` (the strings are copied before the next FMU call).
    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>, FmuError> {
        let mut ptrs: Vec<fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both slices have vrs.len() elements.
        self.core
            .call("fmi2GetString", |f, c| unsafe { (f.get_string)(c, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) })?;
        // SAFETY: the FMU returns NULL or valid strings that live until its next call.
        Ok(ptrs.into_iter().map(|p| unsafe { super::library::c_str_or_empty(p) }).collect())
    }

    // ---- access by name -------------------------------------------------------------------

    /// The variable with this name, or an error naming it.
    pub fn variable(&self, name: &str) -> Result<&ScalarVariable, FmuError> {
        self.description.variable(name).ok_or_else(|| FmuError::UnknownVariable { name: name.to_owned() })
    }

    /// The value reference of a variable, checking its type.
    pub fn value_reference(&self, name: &str, expected: VarType) -> Result<u32, FmuError> {
        let v = self.variable(name)?;
        let ok = v.var_type == expected || (expected == VarType::Integer && v.var_type == VarType::Enumeration);
        if !ok {
            return Err(FmuError::WrongType { name: name.to_owned(), expected, actual: v.var_type });
        }
        Ok(v.value_reference)
    }

    /// The value references of several variables of one type, in order (resolve once,
    /// then use the by-value-reference calls in the loop).
    pub fn value_references(&self, names: &[&str], expected: VarType) -> Result<Vec<u32>, FmuError> {
        names.iter().map(|n| self.value_reference(n, expected)).collect()
    }

    /// Check that a variable may be set (inputs and non-constant parameters).
    pub fn check_settable(var: &ScalarVariable) -> Result<(), FmuError> {
        let ok = match var.causality {
            Causality::Input => true,
            Causality::Parameter => var.variability != Variability::Constant,
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(FmuError::NotSettable {
                name: var.name.clone(),
                causality: var.causality,
                variability: var.variability,
            })
        }
    }

    /// Set a variable by name, with type, causality and finiteness checks.
    pub fn set(&mut self, name: &str, value: &Value) -> Result<(), FmuError> {
        let var = self.variable(name)?;
        if !value.type_matches(var.var_type) {
            return Err(FmuError::WrongType {
                name: name.to_owned(),
                expected: value.var_type(),
                actual: var.var_type,
            });
        }
        Self::check_settable(var)?;
        let vr = var.value_reference;
        match value {
            Value::Real(x) => {
                if !x.is_finite() {
                    return Err(FmuError::NonFinite { name: name.to_owned(), value: *x });
                }
                self.set_real(&[vr], &[*x])
            }
            Value::Integer(x) => self.set_integer(&[vr], &[*x]),
            Value::Boolean(x) => self.set_boolean(&[vr], &[*x]),
            Value::String(x) => self.set_string(&[vr], &[x.as_str()]),
        }
    }

    /// Get a variable by name as a typed value.
    pub fn get(&mut self, name: &str) -> Result<Value, FmuError> {
        let var = self.variable(name)?;
        let vr = var.value_reference;
        Ok(match var.var_type {
            VarType::Real => Value::Real(self.get_real(&[vr])?[0]),
            VarType::Integer | VarType::Enumeration => Value::Integer(self.get_integer(&[vr])?[0]),
            VarType::Boolean => Value::Boolean(self.get_boolean(&[vr])?[0]),
            VarType::String => Value::String(self.get_string(&[vr])?.remove(0)),
        })
    }

    /// Set a Real variable by name.
    pub fn set_real_by_name(&mut self, name: &str, value: f64) -> Result<(), FmuError> {
        self.set(name, &Value::Real(value))
    }

    /// Get a Real variable by name.
    pub fn get_real_by_name(&mut self, name: &str) -> Result<f64, FmuError> {
        let vr = self.value_reference(name, VarType::Real)?;
        let mut out = [0.0];
        self.get_real_into(&[vr], &mut out)?;
        Ok(out[0])
    }

    // ---- FMU state --------------------------------------------------------------------------

    fn state_fn<T>(
        &self,
        f: Option<T>,
        function: &'static str,
        declared: bool,
        capability: &'static str,
    ) -> Result<T, FmuError> {
        if !declared {
            return Err(FmuError::Unsupported { function, reason: capability });
        }
        f.ok_or(FmuError::Unsupported { function, reason: "the library does not export it" })
    }

    fn can_state(&self) -> bool {
        let caps = self.description.capabilities(self.interface);
        caps.can_get_and_set_fmu_state || caps.can_serialize_fmu_state
    }

    /// `fmi2GetFMUstate`: save the current state into a new handle.
    pub fn get_state(&mut self) -> Result<FmuState, FmuError> {
        let get = self.state_fn(
            self.core.functions.get_fmu_state,
            "fmi2GetFMUstate",
            self.can_state(),
            "canGetAndSetFMUstate is false",
        )?;
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: a NULL state asks the FMU to allocate a new one.
        self.core.call("fmi2GetFMUstate", |_, c| unsafe { get(c, &mut ptr) })?;
        Ok(FmuState { core: Arc::clone(&self.core), ptr })
    }

    /// `fmi2GetFMUstate` into an existing handle (overwrites it, no new allocation).
    pub fn update_state(&mut self, state: &mut FmuState) -> Result<(), FmuError> {
        self.own(state)?;
        let get = self.state_fn(
            self.core.functions.get_fmu_state,
            "fmi2GetFMUstate",
            self.can_state(),
            "canGetAndSetFMUstate is false",
        )?;
        let ptr = &mut state.ptr;
        // SAFETY: ptr is a state of this instance.
        self.core.call("fmi2GetFMUstate", |_, c| unsafe { get(c, ptr) })
    }

    /// `fmi2SetFMUstate`: restore a saved state of this instance.
    pub fn set_state(&mut self, state: &FmuState) -> Result<(), FmuError> {
        self.own(state)?;
        let set = self.state_fn(
            self.core.functions.set_fmu_state,
            "fmi2SetFMUstate",
            self.can_state(),
            "canGetAndSetFMUstate is false",
        )?;
        // SAFETY: the state belongs to this instance.
        self.core.call("fmi2SetFMUstate", |_, c| unsafe { set(c, state.ptr) })
    }

    /// Restore a state and set the tracked time to `time` (the time it was saved at).
    pub fn set_state_at(&mut self, state: &FmuState, time: f64) -> Result<(), FmuError> {
        self.set_state(state)?;
        self.time = time;
        Ok(())
    }

    /// `fmi2SerializedFMUstateSize` + `fmi2SerializeFMUstate`.
    pub fn serialize_state(&mut self, state: &FmuState) -> Result<Vec<u8>, FmuError> {
        self.own(state)?;
        let declared = self.description.capabilities(self.interface).can_serialize_fmu_state;
        let size_fn = self.state_fn(
            self.core.functions.serialized_fmu_state_size,
            "fmi2SerializedFMUstateSize",
            declared,
            "canSerializeFMUstate is false",
        )?;
        let ser = self.state_fn(
            self.core.functions.serialize_fmu_state,
            "fmi2SerializeFMUstate",
            declared,
            "canSerializeFMUstate is false",
        )?;
        let mut size = 0usize;
        // SAFETY: the state belongs to this instance.
        self.core.call("fmi2SerializedFMUstateSize", |_, c| unsafe { size_fn(c, state.ptr, &mut size) })?;
        let mut buf = vec![0u8; size];
        // SAFETY: buf has `size` bytes.
        self.core.call("fmi2SerializeFMUstate", |_, c| unsafe {
            ser(c, state.ptr, buf.as_mut_ptr() as *mut fmi2Byte, size)
        })?;
        Ok(buf)
    }

    /// `fmi2DeSerializeFMUstate`: a new state handle of this instance from bytes.
    pub fn deserialize_state(&mut self, bytes: &[u8]) -> Result<FmuState, FmuError> {
        let declared = self.description.capabilities(self.interface).can_serialize_fmu_state;
        let de = self.state_fn(
            self.core.functions.deserialize_fmu_state,
            "fmi2DeSerializeFMUstate",
            declared,
            "canSerializeFMUstate is false",
        )?;
        let mut ptr: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: bytes is a readable slice of bytes.len() bytes.
        self.core.call("fmi2DeSerializeFMUstate", |_, c| unsafe {
            de(c, bytes.as_ptr() as *const fmi2Byte, bytes.len(), &mut ptr)
        })?;
        Ok(FmuState { core: Arc::clone(&self.core), ptr })
    }

    // ---- optional functions -------------------------------------------------------------

    /// `fmi2GetDirectionalDerivative`: `dv_unknown = J * dv_known` for the given unknown
    /// and known value references (only when `providesDirectionalDerivative`).
    pub fn get_directional_derivative(
        &mut self,
        unknown: &[u32],
        known: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Result<(), FmuError> {
        const F: &str = "fmi2GetDirectionalDerivative";
        let declared = self.description.capabilities(self.interface).provides_directional_derivative;
        let f = self.state_fn(
            self.core.functions.get_directional_derivative,
            F,
            declared,
            "providesDirectionalDerivative is false",
        )?;
        same_len(F, known.len(), dv_known.len())?;
        same_len(F, unknown.len(), dv_unknown.len())?;
        // SAFETY: each slice has the length passed with it.
        self.core.call(F, |_, c| unsafe {
            f(
                c,
                unknown.as_ptr(),
                unknown.len(),
                known.as_ptr(),
                known.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        })
    }

    /// `fmi2CancelStep` (only meaningful for asynchronous FMUs).
    pub fn cancel_step(&mut self) -> Result<(), FmuError> {
        let f = self
            .core
            .functions
            .cancel_step
            .ok_or(FmuError::Unsupported { function: "fmi2CancelStep", reason: self.absent_reason() })?;
        // SAFETY: valid component.
        self.core.call("fmi2CancelStep", |_, c| unsafe { f(c) })
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)`: where the last step really ended,
    /// e.g. after `fmi2DoStep` returned fmi2Discard.
    pub fn last_successful_time(&mut self) -> Result<f64, FmuError> {
        let f = self
            .core
            .functions
            .get_real_status
            .ok_or(FmuError::Unsupported { function: "fmi2GetRealStatus", reason: self.absent_reason() })?;
        let mut v = 0.0;
        // SAFETY: v is a valid out pointer.
        self.core.call("fmi2GetRealStatus", |_, c| unsafe { f(c, fmi2StatusKind::fmi2LastSuccessfulTime, &mut v) })?;
        Ok(v)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU asks to end the simulation.
    pub fn terminated(&mut self) -> Result<bool, FmuError> {
        let f = self
            .core
            .functions
            .get_boolean_status
            .ok_or(FmuError::Unsupported { function: "fmi2GetBooleanStatus", reason: self.absent_reason() })?;
        let mut v = fmi2False;
        // SAFETY: v is a valid out pointer.
        self.core.call("fmi2GetBooleanStatus", |_, c| unsafe { f(c, fmi2StatusKind::fmi2Terminated, &mut v) })?;
        Ok(v != fmi2False)
    }

    fn own(&self, state: &FmuState) -> Result<(), FmuError> {
        if Arc::ptr_eq(&self.core, &state.core) {
            Ok(())
        } else {
            Err(FmuError::ForeignState)
        }
    }
}

fn same_len(function: &'static str, vrs: usize, values: usize) -> Result<(), FmuError> {
    if vrs == values {
        Ok(())
    } else {
        Err(FmuError::LengthMismatch { function, vrs, values })
    }
}

fn fmi_bool(b: bool) -> fmi2Boolean {
    if b {
        fmi2True
    } else {
        fmi2False
    }
}

/// A C string from Rust text, dropping interior NUL bytes (names and GUIDs have none).
fn cstring(s: &str) -> CString {
    CString::new(s.replace('\0', "")).unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::description::tests::FIXTURE;

    #[test]
    fn instances_states_and_fmus_can_move_between_threads() {
        fn send_sync<T: Send + Sync>() {}
        send_sync::<FmuInstance>();
        send_sync::<FmuState>();
        send_sync::<crate::fmu::Fmu>();
    }

    #[test]
    fn file_uris_are_percent_encoded() {
        assert_eq!(file_uri(Path::new("/tmp/fmu-1/resources")), "file:///tmp/fmu-1/resources/");
        assert_eq!(file_uri(Path::new("/tmp/a b/r%s")), "file:///tmp/a%20b/r%25s/");
    }

    #[test]
    fn values_parse_per_type_and_settability_follows_causality() {
        let md = ModelDescription::parse(FIXTURE).unwrap();
        let v = |n| md.variable(n).unwrap();
        assert_eq!(Value::parse_for(v("M_s"), " 2500.5 ").unwrap(), Value::Real(2500.5));
        assert_eq!(Value::parse_for(v("use_powertrain"), "FALSE").unwrap(), Value::Boolean(false));
        assert_eq!(Value::parse_for(v("use_powertrain"), "1").unwrap(), Value::Boolean(true));
        assert_eq!(Value::parse_for(v("mode"), "2").unwrap(), Value::Integer(2));
        assert_eq!(Value::parse_for(v("label"), "a b").unwrap(), Value::String("a b".into()));
        let e = Value::parse_for(v("mode"), "2.5").unwrap_err();
        assert!(e.to_string().contains("expected an integer"), "{e}");
        assert!(FmuInstance::check_settable(v("throttle")).is_ok());
        assert!(FmuInstance::check_settable(v("M_s")).is_ok());
        let e = FmuInstance::check_settable(v("x")).unwrap_err();
        assert!(e.to_string().contains("causality output"), "{e}");
        assert!(FmuInstance::check_settable(v("vx")).is_err(), "locals are not settable");
    }

    #[test]
    fn status_errors_carry_the_fmu_message() {
        let e = FmuError::Status {
            function: "fmi2DoStep",
            status: fmi2Status::fmi2Discard,
            message: Some("too big".into()),
        };
        assert_eq!(e.to_string(), "fmi2DoStep failed with fmi2Discard: too big");
    }
}
