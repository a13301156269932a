//! The FMI 2.0 call-sequence state machines, Co-Simulation (section 4.2.4) and Model Exchange
//! (section 3.2.3), in one: the states of an instance and, for every function, the set of
//! states in which it may be called. A CS instance never enters `EventMode` or
//! `ContinuousTimeMode` and an ME instance never enters the `Step*` states, so a mask that
//! holds states of both machines (`fmi2Terminate`, the getters) still admits each function
//! only where its own interface allows it, and a CS function on an ME instance (or the
//! reverse) is an illegal call sequence.

use super::vars::{Causality, Initial, VarInfo, Variability};

/// State of an instance. `StepInProgress` and `StepCanceled` exist in the standard but are
/// never entered: `fmi2DoStep` is synchronous and never returns `fmi2Pending`. `StepFailed`
/// is entered only after `fmi2Discard` from `fmi2DoStep`, which this FMU never returns (a
/// failed model step is `fmi2Error`, so the instance goes to `Error`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FmiState {
    Instantiated,
    InitializationMode,
    /// `slaveInitialized` with `stepComplete`: ready for `fmi2DoStep`.
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    /// Model Exchange: event mode (after initialization and at every event).
    EventMode,
    /// Model Exchange: continuous-time mode (the host integrates).
    ContinuousTimeMode,
}

impl FmiState {
    const fn bit(self) -> u16 {
        1 << self as u16
    }

    /// Stable numeric code, used in serialized FMU states.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// Inverse of [`FmiState::code`].
    pub fn from_code(code: u32) -> Option<Self> {
        use FmiState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepInProgress,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
            EventMode,
            ContinuousTimeMode,
        ]
        .into_iter()
        .find(|s| s.code() == code)
    }
}

/// A set of states.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mask(u16);

impl Mask {
    const fn of(states: &[FmiState]) -> Mask {
        let mut m = 0;
        let mut i = 0;
        while i < states.len() {
            m |= states[i].bit();
            i += 1;
        }
        Mask(m)
    }

    pub fn contains(self, s: FmiState) -> bool {
        self.0 & s.bit() != 0
    }

    /// The states of the set, for messages.
    pub fn states(self) -> Vec<FmiState> {
        (0..11).filter_map(FmiState::from_code).filter(|&s| self.contains(s)).collect()
    }
}

use FmiState::*;

/// Every state but `Fatal` and `StepInProgress` (FMI 2.0: "fmi2FreeInstance, fmi2Reset,
/// FMU-state functions").
pub const ANY_BUT_FATAL: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
pub const SET_DEBUG_LOGGING: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepInProgress,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
/// `fmi2FreeInstance` is also accepted in `Fatal`, so a host can always release memory.
pub const FREE_INSTANCE: Mask = Mask::of(&[
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    Fatal,
    EventMode,
    ContinuousTimeMode,
]);
pub const SETUP_EXPERIMENT: Mask = Mask::of(&[Instantiated]);
pub const ENTER_INITIALIZATION_MODE: Mask = Mask::of(&[Instantiated]);
pub const EXIT_INITIALIZATION_MODE: Mask = Mask::of(&[InitializationMode]);
pub const TERMINATE: Mask = Mask::of(&[StepComplete, StepFailed, EventMode, ContinuousTimeMode]);
pub const RESET: Mask = ANY_BUT_FATAL;
pub const GET_VALUES: Mask = Mask::of(&[
    InitializationMode,
    StepComplete,
    StepFailed,
    StepCanceled,
    Terminated,
    Error,
    EventMode,
    ContinuousTimeMode,
]);
pub const SET_VALUES: Mask = Mask::of(&[Instantiated, InitializationMode, StepComplete, EventMode, ContinuousTimeMode]);
/// `fmi2SetInteger/Boolean/String`: not in continuous-time mode, where only continuous
/// (Real) inputs may change (section 3.2.3), whatever the number of values.
pub const SET_DISCRETE_VALUES: Mask = Mask::of(&[Instantiated, InitializationMode, StepComplete, EventMode]);
pub const FMU_STATE: Mask = ANY_BUT_FATAL;
pub const DIRECTIONAL_DERIVATIVE: Mask = GET_VALUES;
pub const SET_REAL_INPUT_DERIVATIVES: Mask = Mask::of(&[Instantiated, InitializationMode, StepComplete]);
pub const GET_REAL_OUTPUT_DERIVATIVES: Mask = Mask::of(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]);
pub const DO_STEP: Mask = Mask::of(&[StepComplete]);
pub const CANCEL_STEP: Mask = Mask::of(&[StepInProgress]);
pub const GET_STATUS: Mask = Mask::of(&[StepComplete, StepInProgress, StepFailed, Terminated]);

// Model Exchange (FMI 2.0 section 3.2.3).
pub const ENTER_EVENT_MODE: Mask = Mask::of(&[EventMode, ContinuousTimeMode]);
pub const NEW_DISCRETE_STATES: Mask = Mask::of(&[EventMode]);
pub const ENTER_CONTINUOUS_TIME_MODE: Mask = Mask::of(&[EventMode]);
pub const COMPLETED_INTEGRATOR_STEP: Mask = Mask::of(&[ContinuousTimeMode]);
pub const SET_TIME: Mask = Mask::of(&[EventMode, ContinuousTimeMode]);
pub const SET_CONTINUOUS_STATES: Mask = Mask::of(&[ContinuousTimeMode]);
pub const GET_EVENT_INDICATORS: Mask =
    Mask::of(&[InitializationMode, EventMode, ContinuousTimeMode, Terminated, Error]);
pub const GET_CONTINUOUS_STATES: Mask = GET_EVENT_INDICATORS;
pub const GET_DERIVATIVES: Mask = Mask::of(&[EventMode, ContinuousTimeMode, Terminated, Error]);
pub const GET_NOMINALS: Mask = Mask::of(&[Instantiated, EventMode, ContinuousTimeMode, Terminated, Error]);

/// May `v` be set with `fmi2Set*` in state `s`? (FMI 2.0 section 2.2.7, the table of
/// causality x variability x initial; the call itself must also be allowed by [`SET_VALUES`].)
///
/// - before initialization (`Instantiated`): inputs, and non-constant variables with
///   initial exact or approx (our parameters);
/// - in `InitializationMode`: inputs, and non-constant variables with initial exact;
/// - in `StepComplete` and `EventMode`: inputs and tunable parameters;
/// - in `ContinuousTimeMode`: continuous inputs;
/// - never: outputs with initial calculated, constants, calculated parameters.
pub fn settable(v: &VarInfo, s: FmiState) -> bool {
    let input = v.causality == Causality::Input;
    match s {
        Instantiated => {
            input
                || (v.variability != Variability::Constant
                    && matches!(v.initial, Some(Initial::Exact | Initial::Approx)))
        }
        InitializationMode => input || (v.variability != Variability::Constant && v.initial == Some(Initial::Exact)),
        StepComplete | EventMode => {
            input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
        }
        // Section 3.2.3: in continuous-time mode only continuous inputs.
        ContinuousTimeMode => input && v.variability == Variability::Continuous,
        _ => false,
    }
}
