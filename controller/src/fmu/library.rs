//! Loading an FMU's shared library (`binaries/linux64/<modelIdentifier>.so`) with
//! libloading and resolving, up front, the FMI 2.0 common functions and those of the one
//! interface the library is loaded for (Co-Simulation or Model Exchange); the other
//! interface's functions are not looked up, so an FMU that offers only one loads.
//!
//! The functions every run of the interface needs are required; a missing one is an error
//! naming it. The functions that back an optional capability (FMU state, serialisation,
//! directional derivatives, input/output derivatives, asynchronous status queries) are
//! resolved too but stored as `Option`, because third-party FMUs sometimes omit them
//! (fmpy, likewise, only fails when such a function is called). They become required
//! when the model description declares the capability they implement.

use std::ffi::CStr;
use std::path::{Path, PathBuf};

use fmi_sys::*;
use thiserror::Error;

use super::description::{check_model_identifier, Interface, ModelDescription};

/// Why the library could not be loaded.
#[derive(Debug, Error)]
pub enum LibraryError {
    /// The platform has no binary directory we know of.
    #[error("FMU binaries for this platform are not supported (only linux64 is)")]
    UnsupportedPlatform,
    /// The shared library file does not exist.
    #[error("the FMU has no binary for this platform: {path} does not exist")]
    Missing {
        /// The expected path.
        path: PathBuf,
    },
    /// The model identifier cannot name a library file (not a C identifier).
    #[error("refusing modelIdentifier {identifier:?}: {reason}")]
    BadIdentifier {
        /// The identifier.
        identifier: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The library resolves (through links) to a file outside the extracted FMU.
    #[error("refusing to load {path}: it resolves to {resolved}, outside the extracted FMU {root}")]
    OutsideFmu {
        /// The library path inside the FMU.
        path: PathBuf,
        /// Where it resolves to.
        resolved: PathBuf,
        /// The extraction directory.
        root: PathBuf,
    },
    /// The extraction directory or the library path cannot be resolved.
    #[error("cannot resolve {path}: {source}")]
    Resolve {
        /// The path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// `dlopen` failed.
    #[error("cannot load {path}: {source}")]
    Load {
        /// The library path.
        path: PathBuf,
        /// The loader error.
        source: libloading::Error,
    },
    /// A required function is not exported.
    #[error("{path} does not export the required function {name}{}", reason.map(|r| format!(" ({r})")).unwrap_or_default())]
    MissingSymbol {
        /// The library path.
        path: PathBuf,
        /// The function name.
        name: &'static str,
        /// Why it is required, for capability-backed functions.
        reason: Option<&'static str>,
    },
    /// The library reports a version or platform other than FMI 2.0 "default".
    #[error("{path}: {what} is {found:?}, expected {expected:?}")]
    Incompatible {
        /// The library path.
        path: PathBuf,
        /// `fmi2GetVersion` or `fmi2GetTypesPlatform`.
        what: &'static str,
        /// What it returned.
        found: String,
        /// What we need.
        expected: &'static str,
    },
}

/// The FMI 2.0 functions of one loaded library: the common ones, and those of the interface
/// it was loaded for (`do_step` and the status functions for Co-Simulation, `me` for Model
/// Exchange; the other interface's are `None`).
///
/// The pointers stay valid as long as the [`Library`] that owns this table is alive.
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub struct Fmi2Functions {
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub get_version: fmi2GetVersionTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2EnterInitializationModeTYPE,
    pub exit_initialization_mode: fmi2ExitInitializationModeTYPE,
    pub terminate: fmi2TerminateTYPE,
    pub reset: fmi2ResetTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub do_step: Option<fmi2DoStepTYPE>,
    pub get_fmu_state: Option<fmi2GetFMUstateTYPE>,
    pub set_fmu_state: Option<fmi2SetFMUstateTYPE>,
    pub free_fmu_state: Option<fmi2FreeFMUstateTYPE>,
    pub serialized_fmu_state_size: Option<fmi2SerializedFMUstateSizeTYPE>,
    pub serialize_fmu_state: Option<fmi2SerializeFMUstateTYPE>,
    pub deserialize_fmu_state: Option<fmi2DeSerializeFMUstateTYPE>,
    pub get_directional_derivative: Option<fmi2GetDirectionalDerivativeTYPE>,
    pub set_real_input_derivatives: Option<fmi2SetRealInputDerivativesTYPE>,
    pub get_real_output_derivatives: Option<fmi2GetRealOutputDerivativesTYPE>,
    pub cancel_step: Option<fmi2CancelStepTYPE>,
    pub get_status: Option<fmi2GetStatusTYPE>,
    pub get_real_status: Option<fmi2GetRealStatusTYPE>,
    pub get_integer_status: Option<fmi2GetIntegerStatusTYPE>,
    pub get_boolean_status: Option<fmi2GetBooleanStatusTYPE>,
    pub get_string_status: Option<fmi2GetStringStatusTYPE>,
    pub me: Option<MeFunctions>,
}

/// The ten Model Exchange functions of FMI 2.0 section 3.2, all required when a library is
/// loaded for Model Exchange.
#[derive(Debug, Clone, Copy)]
#[allow(missing_docs)]
pub struct MeFunctions {
    pub enter_event_mode: fmi2EnterEventModeTYPE,
    pub new_discrete_states: fmi2NewDiscreteStatesTYPE,
    pub enter_continuous_time_mode: fmi2EnterContinuousTimeModeTYPE,
    pub completed_integrator_step: fmi2CompletedIntegratorStepTYPE,
    pub set_time: fmi2SetTimeTYPE,
    pub set_continuous_states: fmi2SetContinuousStatesTYPE,
    pub get_derivatives: fmi2GetDerivativesTYPE,
    pub get_event_indicators: fmi2GetEventIndicatorsTYPE,
    pub get_continuous_states: fmi2GetContinuousStatesTYPE,
    pub get_nominals_of_continuous_states: fmi2GetNominalsOfContinuousStatesTYPE,
}

/// A loaded FMU shared library with its resolved function table.
#[derive(Debug)]
pub struct Library {
    functions: Fmi2Functions,
    interface: Interface,
    path: PathBuf,
    missing_optional: Vec<&'static str>,
    version: String,
    // Declared last: the library is unloaded only after everything above is dropped.
    _lib: libloading::Library,
}

/// The platform folder under `binaries/` for this build of the importer.
pub fn platform_folder() -> Result<&'static str, LibraryError> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Ok("linux64")
    } else {
        Err(LibraryError::UnsupportedPlatform)
    }
}

/// The shared library path of an extracted FMU: `<root>/binaries/linux64/<id>.so`.
///
/// The identifier must be a C identifier, and an existing library must resolve, links
/// followed, to a file inside `root`; the resolved path is returned, so that exactly the
/// checked file is loaded. A library that does not exist is returned as is (the loader
/// reports it missing).
pub fn library_path(root: &Path, model_identifier: &str) -> Result<PathBuf, LibraryError> {
    check_model_identifier(model_identifier)
        .map_err(|reason| LibraryError::BadIdentifier { identifier: model_identifier.to_owned(), reason })?;
    let path = root.join("binaries").join(platform_folder()?).join(format!("{model_identifier}.so"));
    if path.symlink_metadata().is_err() {
        return Ok(path);
    }
    let resolve = |p: &Path| p.canonicalize().map_err(|source| LibraryError::Resolve { path: p.to_owned(), source });
    let (root_real, resolved) = (resolve(root)?, resolve(&path)?);
    if !resolved.starts_with(&root_real) {
        return Err(LibraryError::OutsideFmu { path, resolved, root: root_real });
    }
    Ok(resolved)
}

impl Library {
    /// Load the library at `path` for `interface` and resolve the common functions and
    /// that interface's; the capabilities `md` declares for the interface decide which of
    /// the capability-backed functions are required.
    ///
    /// # Safety
    /// Loading a shared library runs its initialisers: the caller trusts the FMU's code.
    pub unsafe fn load(path: &Path, md: &ModelDescription, interface: Interface) -> Result<Self, LibraryError> {
        if !path.is_file() {
            return Err(LibraryError::Missing { path: path.to_owned() });
        }
        // SAFETY: the caller accepts running the library's initialisers.
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|source| LibraryError::Load { path: path.to_owned(), source })?;
        let mut missing_optional = Vec::new();

        macro_rules! req {
            ($name:literal, $ty:ty) => {{
                // SAFETY: the symbol is declared by FMI 2.0 with exactly this signature.
                match unsafe { lib.get::<$ty>($name) } {
                    Ok(s) => *s,
                    Err(_) => {
                        return Err(LibraryError::MissingSymbol { path: path.to_owned(), name: $name, reason: None })
                    }
                }
            }};
        }
        macro_rules! opt {
            ($name:literal, $ty:ty, $needed:expr, $why:literal) => {{
                // SAFETY: as above.
                match unsafe { lib.get::<$ty>($name) } {
                    Ok(s) => Some(*s),
                    Err(_) if $needed => {
                        return Err(LibraryError::MissingSymbol {
                            path: path.to_owned(),
                            name: $name,
                            reason: Some($why),
                        })
                    }
                    Err(_) => {
                        missing_optional.push($name);
                        None
                    }
                }
            }};
        }

        let caps = md.capabilities(interface);
        let (state, ser) = (caps.can_get_and_set_fmu_state, caps.can_serialize_fmu_state);
        let is_cs = interface == Interface::CoSimulation;
        let cs = md.co_simulation.as_ref().filter(|_| is_cs);
        let interpolates = cs.is_some_and(|c| c.can_interpolate_inputs);
        let output_derivatives = cs.is_some_and(|c| c.max_output_derivative_order > 0);
        // A function of the Co-Simulation interface: looked up only when loading for it.
        macro_rules! cs_opt {
            ($name:literal, $ty:ty, $needed:expr, $why:literal) => {
                if is_cs {
                    opt!($name, $ty, $needed, $why)
                } else {
                    None
                }
            };
        }
        let me = if is_cs {
            None
        } else {
            Some(MeFunctions {
                enter_event_mode: req!("fmi2EnterEventMode", fmi2EnterEventModeTYPE),
                new_discrete_states: req!("fmi2NewDiscreteStates", fmi2NewDiscreteStatesTYPE),
                enter_continuous_time_mode: req!("fmi2EnterContinuousTimeMode", fmi2EnterContinuousTimeModeTYPE),
                completed_integrator_step: req!("fmi2CompletedIntegratorStep", fmi2CompletedIntegratorStepTYPE),
                set_time: req!("fmi2SetTime", fmi2SetTimeTYPE),
                set_continuous_states: req!("fmi2SetContinuousStates", fmi2SetContinuousStatesTYPE),
                get_derivatives: req!("fmi2GetDerivatives", fmi2GetDerivativesTYPE),
                get_event_indicators: req!("fmi2GetEventIndicators", fmi2GetEventIndicatorsTYPE),
                get_continuous_states: req!("fmi2GetContinuousStates", fmi2GetContinuousStatesTYPE),
                get_nominals_of_continuous_states: req!(
                    "fmi2GetNominalsOfContinuousStates",
                    fmi2GetNominalsOfContinuousStatesTYPE
                ),
            })
        };
        let functions = Fmi2Functions {
            get_types_platform: req!("fmi2GetTypesPlatform", fmi2GetTypesPlatformTYPE),
            get_version: req!("fmi2GetVersion", fmi2GetVersionTYPE),
            set_debug_logging: req!("fmi2SetDebugLogging", fmi2SetDebugLoggingTYPE),
            instantiate: req!("fmi2Instantiate", fmi2InstantiateTYPE),
            free_instance: req!("fmi2FreeInstance", fmi2FreeInstanceTYPE),
            setup_experiment: req!("fmi2SetupExperiment", fmi2SetupExperimentTYPE),
            enter_initialization_mode: req!("fmi2EnterInitializationMode", fmi2EnterInitializationModeTYPE),
            exit_initialization_mode: req!("fmi2ExitInitializationMode", fmi2ExitInitializationModeTYPE),
            terminate: req!("fmi2Terminate", fmi2TerminateTYPE),
            reset: req!("fmi2Reset", fmi2ResetTYPE),
            get_real: req!("fmi2GetReal", fmi2GetRealTYPE),
            get_integer: req!("fmi2GetInteger", fmi2GetIntegerTYPE),
            get_boolean: req!("fmi2GetBoolean", fmi2GetBooleanTYPE),
            get_string: req!("fmi2GetString", fmi2GetStringTYPE),
            set_real: req!("fmi2SetReal", fmi2SetRealTYPE),
            set_integer: req!("fmi2SetInteger", fmi2SetIntegerTYPE),
            set_boolean: req!("fmi2SetBoolean", fmi2SetBooleanTYPE),
            set_string: req!("fmi2SetString", fmi2SetStringTYPE),
            do_step: if is_cs { Some(req!("fmi2DoStep", fmi2DoStepTYPE)) } else { None },
            get_fmu_state: opt!(
                "fmi2GetFMUstate",
                fmi2GetFMUstateTYPE,
                state || ser,
                "canGetAndSetFMUstate is declared"
            ),
            set_fmu_state: opt!(
                "fmi2SetFMUstate",
                fmi2SetFMUstateTYPE,
                state || ser,
                "canGetAndSetFMUstate is declared"
            ),
            free_fmu_state: opt!(
                "fmi2FreeFMUstate",
                fmi2FreeFMUstateTYPE,
                state || ser,
                "canGetAndSetFMUstate is declared"
            ),
            serialized_fmu_state_size: opt!(
                "fmi2SerializedFMUstateSize",
                fmi2SerializedFMUstateSizeTYPE,
                ser,
                "canSerializeFMUstate is declared"
            ),
            serialize_fmu_state: opt!(
                "fmi2SerializeFMUstate",
                fmi2SerializeFMUstateTYPE,
                ser,
                "canSerializeFMUstate is declared"
            ),
            deserialize_fmu_state: opt!(
                "fmi2DeSerializeFMUstate",
                fmi2DeSerializeFMUstateTYPE,
                ser,
                "canSerializeFMUstate is declared"
            ),
            get_directional_derivative: opt!(
                "fmi2GetDirectionalDerivative",
                fmi2GetDirectionalDerivativeTYPE,
                caps.provides_directional_derivative,
                "providesDirectionalDerivative is declared"
            ),
            set_real_input_derivatives: cs_opt!(
                "fmi2SetRealInputDerivatives",
                fmi2SetRealInputDerivativesTYPE,
                interpolates,
                "canInterpolateInputs is declared"
            ),
            get_real_output_derivatives: cs_opt!(
                "fmi2GetRealOutputDerivatives",
                fmi2GetRealOutputDerivativesTYPE,
                output_derivatives,
                "maxOutputDerivativeOrder > 0 is declared"
            ),
            cancel_step: cs_opt!("fmi2CancelStep", fmi2CancelStepTYPE, false, ""),
            get_status: cs_opt!("fmi2GetStatus", fmi2GetStatusTYPE, false, ""),
            get_real_status: cs_opt!("fmi2GetRealStatus", fmi2GetRealStatusTYPE, false, ""),
            get_integer_status: cs_opt!("fmi2GetIntegerStatus", fmi2GetIntegerStatusTYPE, false, ""),
            get_boolean_status: cs_opt!("fmi2GetBooleanStatus", fmi2GetBooleanStatusTYPE, false, ""),
            get_string_status: cs_opt!("fmi2GetStringStatus", fmi2GetStringStatusTYPE, false, ""),
            me,
        };

        // SAFETY: both functions take no arguments and return static C strings.
        let version = unsafe { c_str_or_empty((functions.get_version)()) };
        let platform = unsafe { c_str_or_empty((functions.get_types_platform)()) };
        if version != fmi2Version {
            return Err(LibraryError::Incompatible {
                path: path.to_owned(),
                what: "fmi2GetVersion()",
                found: version,
                expected: fmi2Version,
            });
        }
        if platform != fmi2TypesPlatform {
            return Err(LibraryError::Incompatible {
                path: path.to_owned(),
                what: "fmi2GetTypesPlatform()",
                found: platform,
                expected: fmi2TypesPlatform,
            });
        }
        if !missing_optional.is_empty() {
            log::debug!("{}: optional FMI functions not exported: {}", path.display(), missing_optional.join(", "));
        }
        Ok(Self { functions, interface, path: path.to_owned(), missing_optional, version, _lib: lib })
    }

    /// The resolved function table.
    pub fn functions(&self) -> &Fmi2Functions {
        &self.functions
    }

    /// The interface the library was loaded for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The library path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The optional functions the library does not export (empty for a complete FMU).
    pub fn missing_optional(&self) -> &[&'static str] {
        &self.missing_optional
    }

    /// What `fmi2GetVersion` returned.
    pub fn version(&self) -> &str {
        &self.version
    }
}

/// Copy a C string, mapping NULL to "".
///
/// # Safety
/// `p` is NULL or a valid NUL-terminated string.
pub(crate) unsafe fn c_str_or_empty(p: *const std::os::raw::c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: non-null and NUL-terminated per the caller.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn library_path_refuses_identifiers_that_are_not_c_identifiers() {
        let root = tempfile::tempdir().unwrap();
        for bad in ["../../../../tmp/x", "/tmp/x", "", "a/b", "a.b", "9lives", "a b", "\u{e9}t\u{e9}"] {
            let err = library_path(root.path(), bad).unwrap_err();
            assert!(matches!(err, LibraryError::BadIdentifier { .. }), "{bad:?}: {err}");
        }
        let ok = library_path(root.path(), "agv_plant_2").unwrap();
        assert_eq!(ok, root.path().join("binaries/linux64/agv_plant_2.so"), "a missing library is returned as is");
    }

    #[test]
    fn library_path_refuses_a_library_that_resolves_outside_the_fmu() {
        // The archive refuses symlinks; this checks the loader's own guard behind that.
        let scratch = tempfile::tempdir().unwrap();
        let (root, outside) = (scratch.path().join("fmu"), scratch.path().join("outside"));
        std::fs::create_dir_all(root.join("binaries")).unwrap();
        std::fs::create_dir_all(&outside).unwrap();
        std::fs::write(outside.join("m.so"), b"\x7fELF").unwrap();
        std::os::unix::fs::symlink(&outside, root.join("binaries/linux64")).unwrap();
        let err = library_path(&root, "m").unwrap_err();
        assert!(matches!(err, LibraryError::OutsideFmu { .. }), "{err}");
        assert!(err.to_string().contains("outside the extracted FMU"), "{err}");

        // A real file inside the directory resolves to itself.
        std::fs::remove_file(root.join("binaries/linux64")).unwrap();
        std::fs::create_dir_all(root.join("binaries/linux64")).unwrap();
        std::fs::write(root.join("binaries/linux64/m.so"), b"\x7fELF").unwrap();
        let p = library_path(&root, "m").unwrap();
        assert_eq!(p, root.canonicalize().unwrap().join("binaries/linux64/m.so"));
    }
}
