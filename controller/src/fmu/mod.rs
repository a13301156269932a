//! The FMU importer: open an FMI 2.0 `.fmu` for Co-Simulation or Model Exchange, read its
//! model description, load its shared library for that interface and instantiate it.
//!
//! ```no_run
//! # fn main() -> anyhow::Result<()> {
//! let fmu = agv::fmu::Fmu::open("target/fmu/agv_plant.fmu".as_ref())?;
//! let mut inst = fmu.instantiate("plant")?;
//! inst.set_real_by_name("initial_speed", 20.0)?;
//! inst.initialize(0.0, None)?;
//! let steer = inst.value_reference("steering_angle", agv::fmu::VarType::Real)?;
//! let outs = [inst.value_reference("x", agv::fmu::VarType::Real)?, inst.value_reference("y", agv::fmu::VarType::Real)?];
//! let mut y = [0.0; 2];
//! for _ in 0..100 {
//!     inst.set_real(&[steer], &[0.01])?;
//!     inst.step(0.01)?;
//!     inst.get_real_into(&outs, &mut y)?;
//! }
//! # Ok(()) }
//! ```
//!
//! One file per concern: [`archive`] (safe extraction), [`cleanup`] (extracted FMUs
//! removed on SIGINT/SIGTERM too), [`description`] (the typed
//! modelDescription.xml), [`library`] (libloading and the function table), [`instance`]
//! (the safe instance wrapper), [`input`] (CSV input signals) and [`simulate`] (an
//! open-loop run with CSV output, as `agv fmu simulate` does it), and [`me`] (Model
//! Exchange: the instance and the integrator of `agv fmu simulate --interface me`).

pub mod archive;
pub mod cleanup;
pub mod description;
pub mod input;
pub mod instance;
pub mod library;
pub mod me;
pub mod simulate;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use thiserror::Error;

pub use archive::{ArchiveError, ExtractLimits, ExtractedFmu};
pub use description::{Causality, DescriptionError, Interface, ModelDescription, ScalarVariable, VarType, Variability};
pub use instance::{FmuError, FmuInstance, FmuState, InstantiateOptions, Phase, Value};
pub use library::{Library, LibraryError};

/// Why an FMU could not be opened.
#[derive(Debug, Error)]
pub enum OpenError {
    /// Extraction failed or was refused.
    #[error(transparent)]
    Archive(#[from] ArchiveError),
    /// The archive has no modelDescription.xml.
    #[error("{fmu} has no modelDescription.xml at its root")]
    NoDescription {
        /// The FMU path.
        fmu: PathBuf,
    },
    /// The model description is invalid.
    #[error("invalid modelDescription.xml in {fmu}: {source}")]
    Description {
        /// The FMU path.
        fmu: PathBuf,
        /// The parse error (boxed: it is large).
        source: Box<DescriptionError>,
    },
    /// The FMU does not offer the interface it was opened for.
    #[error("{fmu} has no {asked} interface (no <{element}> element){}", match .available {
        Some(other) => format!("; it offers {other} only"),
        None => String::new(),
    })]
    NoInterface {
        /// The FMU path.
        fmu: PathBuf,
        /// The interface asked for.
        asked: Interface,
        /// Its XML element name.
        element: &'static str,
        /// The other interface, when the FMU has it.
        available: Option<Interface>,
    },
    /// The shared library could not be loaded.
    #[error(transparent)]
    Library(#[from] LibraryError),
}

/// An opened FMU: the extracted archive, its model description and its library, loaded for
/// one interface.
///
/// Instances keep all three alive, so the `Fmu` may be dropped before its instances.
#[derive(Debug, Clone)]
pub struct Fmu {
    path: PathBuf,
    archive: Arc<ExtractedFmu>,
    description: Arc<ModelDescription>,
    library: Arc<Library>,
}

impl Fmu {
    /// Extract (into a fresh temporary directory), parse and load an `.fmu` for
    /// Co-Simulation.
    pub fn open(path: &Path) -> Result<Self, OpenError> {
        Self::open_for(path, Interface::CoSimulation)
    }

    /// Extract, parse and load an `.fmu` for `interface`: refused when its model description
    /// does not declare that interface.
    pub fn open_for(path: &Path, interface: Interface) -> Result<Self, OpenError> {
        Self::open_with_interface(path, None, ExtractLimits::default(), interface)
    }

    /// As [`open`](Self::open), extracting into a new directory under `parent`.
    pub fn open_with(path: &Path, parent: Option<&Path>, limits: ExtractLimits) -> Result<Self, OpenError> {
        Self::open_with_interface(path, parent, limits, Interface::CoSimulation)
    }

    /// As [`open_for`](Self::open_for), extracting into a new directory under `parent`.
    pub fn open_with_interface(
        path: &Path,
        parent: Option<&Path>,
        limits: ExtractLimits,
        interface: Interface,
    ) -> Result<Self, OpenError> {
        let archive = archive::extract_with(path, parent, limits)?;
        let description = Self::read_description(path, &archive)?;
        let Some(identifier) = description.model_identifier(interface) else {
            let (element, other) = match interface {
                Interface::CoSimulation => ("CoSimulation", Interface::ModelExchange),
                Interface::ModelExchange => ("ModelExchange", Interface::CoSimulation),
            };
            let available = description.model_identifier(other).map(|_| other);
            return Err(OpenError::NoInterface { fmu: path.to_owned(), asked: interface, element, available });
        };
        let lib_path = library::library_path(archive.path(), identifier)?;
        // SAFETY: opening an FMU means trusting its binary; this is the importer's purpose.
        let library = unsafe { Library::load(&lib_path, &description, interface) }?;
        log::debug!(
            "opened {} for {interface} (model {}, GUID {}) extracted to {}",
            path.display(),
            description.model_name,
            description.guid,
            archive.path().display()
        );
        Ok(Self {
            path: path.to_owned(),
            archive: Arc::new(archive),
            description: Arc::new(description),
            library: Arc::new(library),
        })
    }

    /// Extract and parse only the model description (no library is loaded): what
    /// `agv fmu info` needs, and it works for FMUs without a binary for this platform.
    pub fn read_model_description(path: &Path) -> Result<ModelDescription, OpenError> {
        let archive = archive::extract(path)?;
        Self::read_description(path, &archive)
    }

    fn read_description(path: &Path, archive: &ExtractedFmu) -> Result<ModelDescription, OpenError> {
        let md = archive.path().join("modelDescription.xml");
        if !md.is_file() {
            return Err(OpenError::NoDescription { fmu: path.to_owned() });
        }
        ModelDescription::from_file(&md)
            .map_err(|e| OpenError::Description { fmu: path.to_owned(), source: Box::new(e) })
    }

    /// The `.fmu` path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Where the archive was extracted.
    pub fn extracted_dir(&self) -> &Path {
        self.archive.path()
    }

    /// The model description.
    pub fn description(&self) -> &Arc<ModelDescription> {
        &self.description
    }

    /// The loaded library.
    pub fn library(&self) -> &Arc<Library> {
        &self.library
    }

    /// The interface the FMU was opened for.
    pub fn interface(&self) -> Interface {
        self.library.interface()
    }

    /// Instantiate an instance of the interface the FMU was opened for, with default
    /// options (for Model Exchange, [`me::MeInstance`] adds the ME functions).
    pub fn instantiate(&self, name: &str) -> Result<FmuInstance, FmuError> {
        self.instantiate_with(name, InstantiateOptions::default())
    }

    /// Instantiate with explicit options.
    pub fn instantiate_with(&self, name: &str, options: InstantiateOptions) -> Result<FmuInstance, FmuError> {
        FmuInstance::instantiate(
            Arc::clone(&self.library),
            Arc::clone(&self.description),
            Some(Arc::clone(&self.archive)),
            name,
            options,
        )
    }
}
