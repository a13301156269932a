//! The typed model description of an FMI 2.0 FMU (Co-Simulation, Model Exchange or both),
//! parsed with quick-xml from `modelDescription.xml`.
//!
//! Structure errors (malformed XML, a missing required attribute, an unparsable value,
//! duplicate variable names, a dangling `declaredType` or ModelStructure index) are
//! reported with the line and column of the offending element. Semantics that a host
//! does not need (vendor annotations, the ModelStructure of derivatives) are skipped.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};
use serde::Serialize;
use thiserror::Error;

/// A position in the XML text (1-based line and column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub struct Pos {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}, column {}", self.line, self.column)
    }
}

/// Why a model description was rejected.
#[derive(Debug, Error)]
pub enum DescriptionError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file path.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The XML is not well formed.
    #[error("malformed XML at {pos}: {message}")]
    Xml {
        /// Where the parser stopped.
        pos: Pos,
        /// The parser's message.
        message: String,
    },
    /// The root element is not `fmiModelDescription`.
    #[error("root element is <{found}> at {pos}, expected <fmiModelDescription>")]
    WrongRoot {
        /// The root element's name.
        found: String,
        /// Its position.
        pos: Pos,
    },
    /// A required attribute is missing.
    #[error("<{element}> at {pos} lacks the required attribute {attribute:?}")]
    MissingAttribute {
        /// The element.
        element: String,
        /// The attribute.
        attribute: &'static str,
        /// The element's position.
        pos: Pos,
    },
    /// An attribute value cannot be parsed or is not allowed.
    #[error("<{element}> at {pos}: attribute {attribute}={value:?} is invalid: {reason}")]
    InvalidAttribute {
        /// The element.
        element: String,
        /// The attribute.
        attribute: String,
        /// The raw value.
        value: String,
        /// What is wrong.
        reason: String,
        /// The element's position.
        pos: Pos,
    },
    /// The description is structurally invalid in another way.
    #[error("invalid model description at {pos}: {message}")]
    Invalid {
        /// What is wrong.
        message: String,
        /// Where.
        pos: Pos,
    },
    /// `fmiVersion` is not 2.0.
    #[error("unsupported fmiVersion {found:?}: only FMI 2.0 is supported")]
    UnsupportedVersion {
        /// The declared version.
        found: String,
    },
    /// There is neither a `<CoSimulation>` nor a `<ModelExchange>` element.
    #[error("the FMU declares no interface: it has neither a <CoSimulation> nor a <ModelExchange> element")]
    NoInterface,
    /// Two variables share a name.
    #[error("duplicate variable name {name:?} at {pos} (first defined at {first})")]
    DuplicateName {
        /// The name.
        name: String,
        /// The second definition.
        pos: Pos,
        /// The first definition.
        first: Pos,
    },
}

/// Causality of a variable (FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Causality {
    /// Independent parameter, settable before initialisation.
    Parameter,
    /// Computed from other parameters.
    CalculatedParameter,
    /// Input from the environment.
    Input,
    /// Output to the environment.
    Output,
    /// Local variable (the default).
    Local,
    /// The independent variable (time).
    Independent,
}

impl Causality {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "parameter" => Self::Parameter,
            "calculatedParameter" => Self::CalculatedParameter,
            "input" => Self::Input,
            "output" => Self::Output,
            "local" => Self::Local,
            "independent" => Self::Independent,
            _ => return None,
        })
    }

    /// The name used in the XML.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Parameter => "parameter",
            Self::CalculatedParameter => "calculatedParameter",
            Self::Input => "input",
            Self::Output => "output",
            Self::Local => "local",
            Self::Independent => "independent",
        }
    }
}

impl fmt::Display for Causality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Variability of a variable (FMI 2.0 section 2.2.7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Variability {
    /// Never changes.
    Constant,
    /// Fixed after initialisation.
    Fixed,
    /// Changes only at event instants set by the environment.
    Tunable,
    /// Changes only at events.
    Discrete,
    /// May change at any time (the default).
    Continuous,
}

impl Variability {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "constant" => Self::Constant,
            "fixed" => Self::Fixed,
            "tunable" => Self::Tunable,
            "discrete" => Self::Discrete,
            "continuous" => Self::Continuous,
            _ => return None,
        })
    }

    /// The name used in the XML.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Constant => "constant",
            Self::Fixed => "fixed",
            Self::Tunable => "tunable",
            Self::Discrete => "discrete",
            Self::Continuous => "continuous",
        }
    }
}

impl fmt::Display for Variability {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The `initial` attribute of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Initial {
    /// Initialised with the start value.
    Exact,
    /// Start value is an iteration start.
    Approx,
    /// Computed during initialisation.
    Calculated,
}

impl Initial {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "exact" => Self::Exact,
            "approx" => Self::Approx,
            "calculated" => Self::Calculated,
            _ => return None,
        })
    }

    /// The name used in the XML.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Approx => "approx",
            Self::Calculated => "calculated",
        }
    }
}

/// The base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum VarType {
    /// `fmi2Real`.
    Real,
    /// `fmi2Integer`.
    Integer,
    /// `fmi2Boolean`.
    Boolean,
    /// `fmi2String`.
    String,
    /// An enumeration, accessed as `fmi2Integer`.
    Enumeration,
}

impl VarType {
    fn from_element(s: &str) -> Option<Self> {
        Some(match s {
            "Real" => Self::Real,
            "Integer" => Self::Integer,
            "Boolean" => Self::Boolean,
            "String" => Self::String,
            "Enumeration" => Self::Enumeration,
            _ => return None,
        })
    }

    /// The XML element name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Real => "Real",
            Self::Integer => "Integer",
            Self::Boolean => "Boolean",
            Self::String => "String",
            Self::Enumeration => "Enumeration",
        }
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A typed start value.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum StartValue {
    /// Real start value.
    Real(f64),
    /// Integer or enumeration start value.
    Integer(i32),
    /// Boolean start value.
    Boolean(bool),
    /// String start value.
    String(String),
}

impl fmt::Display for StartValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Real(v) => write!(f, "{v}"),
            Self::Integer(v) => write!(f, "{v}"),
            Self::Boolean(v) => write!(f, "{v}"),
            Self::String(v) => write!(f, "{v:?}"),
        }
    }
}

/// The `<CoSimulation>` element: identifier and capability flags.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoSimulation {
    /// Name of the shared library (without extension) and symbol prefix.
    pub model_identifier: String,
    /// The FMU needs an external tool.
    pub needs_execution_tool: bool,
    /// `fmi2DoStep` accepts varying step sizes.
    pub can_handle_variable_communication_step_size: bool,
    /// Inputs can be interpolated from their derivatives.
    pub can_interpolate_inputs: bool,
    /// Highest output derivative order available.
    pub max_output_derivative_order: u32,
    /// `fmi2DoStep` may run asynchronously.
    pub can_run_asynchronuously: bool,
    /// Only one instance per process.
    pub can_be_instantiated_only_once_per_process: bool,
    /// The FMU ignores the host's memory callbacks.
    pub can_not_use_memory_management_functions: bool,
    /// `fmi2Get/Set/FreeFMUstate` are supported.
    pub can_get_and_set_fmu_state: bool,
    /// FMU states can be (de)serialised.
    pub can_serialize_fmu_state: bool,
    /// `fmi2GetDirectionalDerivative` is supported.
    pub provides_directional_derivative: bool,
}

/// The `<ModelExchange>` element: identifier and capability flags (FMI 2.0 section 3.3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelExchange {
    /// Name of the shared library (without extension) and symbol prefix.
    pub model_identifier: String,
    /// The FMU needs an external tool.
    pub needs_execution_tool: bool,
    /// `fmi2CompletedIntegratorStep` need not be called.
    pub completed_integrator_step_not_needed: bool,
    /// Only one instance per process.
    pub can_be_instantiated_only_once_per_process: bool,
    /// The FMU ignores the host's memory callbacks.
    pub can_not_use_memory_management_functions: bool,
    /// `fmi2Get/Set/FreeFMUstate` are supported.
    pub can_get_and_set_fmu_state: bool,
    /// FMU states can be (de)serialised.
    pub can_serialize_fmu_state: bool,
    /// `fmi2GetDirectionalDerivative` is supported.
    pub provides_directional_derivative: bool,
}

/// One of the two FMI 2.0 interfaces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
pub enum Interface {
    /// Co-Simulation: the FMU integrates itself (`fmi2DoStep`).
    CoSimulation,
    /// Model Exchange: the host integrates the FMU's derivatives.
    ModelExchange,
}

impl fmt::Display for Interface {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::CoSimulation => "Co-Simulation",
            Self::ModelExchange => "Model Exchange",
        })
    }
}

/// The capabilities shared by both interfaces, as declared for one of them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Capabilities {
    /// `canGetAndSetFMUstate`.
    pub can_get_and_set_fmu_state: bool,
    /// `canSerializeFMUstate`.
    pub can_serialize_fmu_state: bool,
    /// `providesDirectionalDerivative`.
    pub provides_directional_derivative: bool,
}

/// Exponents of the SI base units plus factor and offset (`<BaseUnit>`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct BaseUnit {
    /// Exponent of kg.
    pub kg: i32,
    /// Exponent of m.
    pub m: i32,
    /// Exponent of s.
    pub s: i32,
    /// Exponent of A.
    pub a: i32,
    /// Exponent of K.
    pub k: i32,
    /// Exponent of mol.
    pub mol: i32,
    /// Exponent of cd.
    pub cd: i32,
    /// Exponent of rad.
    pub rad: i32,
    /// value_base = factor * value_unit + offset.
    pub factor: f64,
    /// See `factor`.
    pub offset: f64,
}

/// A display unit: value_display = factor * value_unit + offset.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DisplayUnit {
    /// Its name (e.g. `deg`).
    pub name: String,
    /// Scale factor.
    pub factor: f64,
    /// Offset.
    pub offset: f64,
}

impl DisplayUnit {
    /// Convert a value in the unit to this display unit.
    pub fn to_display(&self, value: f64) -> f64 {
        self.factor * value + self.offset
    }

    /// Convert a display value back to the unit.
    pub fn from_display(&self, value: f64) -> f64 {
        (value - self.offset) / self.factor
    }
}

/// A `<Unit>` of the UnitDefinitions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Unit {
    /// Its name (e.g. `m/s`).
    pub name: String,
    /// The SI base-unit form, if given.
    pub base_unit: Option<BaseUnit>,
    /// Display units.
    pub display_units: Vec<DisplayUnit>,
}

/// An enumeration item of a type definition.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnumItem {
    /// Item name.
    pub name: String,
    /// Item value.
    pub value: i32,
    /// Description.
    pub description: Option<String>,
}

/// A `<SimpleType>` of the TypeDefinitions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SimpleType {
    /// The type name referenced by `declaredType`.
    pub name: String,
    /// Description.
    pub description: Option<String>,
    /// Base type.
    pub var_type: VarType,
    /// Physical quantity.
    pub quantity: Option<String>,
    /// Unit (Real only).
    pub unit: Option<String>,
    /// Default display unit (Real only).
    pub display_unit: Option<String>,
    /// Minimum.
    pub min: Option<f64>,
    /// Maximum.
    pub max: Option<f64>,
    /// Enumeration items.
    pub items: Vec<EnumItem>,
}

/// A log category declared by the FMU.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogCategory {
    /// Category name.
    pub name: String,
    /// Description.
    pub description: Option<String>,
}

/// `<DefaultExperiment>`.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct DefaultExperiment {
    /// Start time.
    pub start_time: Option<f64>,
    /// Stop time.
    pub stop_time: Option<f64>,
    /// Tolerance.
    pub tolerance: Option<f64>,
    /// Communication step size.
    pub step_size: Option<f64>,
}

/// A `<ScalarVariable>` with its type element folded in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScalarVariable {
    /// Unique name.
    pub name: String,
    /// Value reference used in get/set calls.
    pub value_reference: u32,
    /// Description.
    pub description: Option<String>,
    /// Causality (default `local`).
    pub causality: Causality,
    /// Variability (default `continuous`).
    pub variability: Variability,
    /// The `initial` attribute as written (None when absent).
    pub initial: Option<Initial>,
    /// Base type.
    pub var_type: VarType,
    /// Declared type name.
    pub declared_type: Option<String>,
    /// Physical quantity (own or from the declared type).
    pub quantity: Option<String>,
    /// Unit (own or from the declared type).
    pub unit: Option<String>,
    /// Display unit (own or from the declared type).
    pub display_unit: Option<String>,
    /// Minimum (own or from the declared type).
    pub min: Option<f64>,
    /// Maximum (own or from the declared type).
    pub max: Option<f64>,
    /// Nominal value (Real only).
    pub nominal: Option<f64>,
    /// Start value.
    pub start: Option<StartValue>,
    /// 1-based index of the state this is the derivative of (Real only).
    pub derivative: Option<u32>,
    /// Where it is defined in the XML.
    #[serde(skip)]
    pub pos: Pos,
}

/// The parsed `modelDescription.xml` of an FMI 2.0 Co-Simulation FMU.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelDescription {
    /// Always "2.0".
    pub fmi_version: String,
    /// Model name.
    pub model_name: String,
    /// GUID that `fmi2Instantiate` checks.
    pub guid: String,
    /// Description.
    pub description: Option<String>,
    /// Author.
    pub author: Option<String>,
    /// Model version.
    pub version: Option<String>,
    /// Generating tool.
    pub generation_tool: Option<String>,
    /// Generation date.
    pub generation_date_and_time: Option<String>,
    /// `flat` or `structured`.
    pub variable_naming_convention: Option<String>,
    /// Number of event indicators.
    pub number_of_event_indicators: Option<u32>,
    /// The Co-Simulation element, if the FMU supports Co-Simulation.
    pub co_simulation: Option<CoSimulation>,
    /// The Model Exchange element, if the FMU supports Model Exchange (at least one of the
    /// two is present).
    pub model_exchange: Option<ModelExchange>,
    /// UnitDefinitions.
    pub units: Vec<Unit>,
    /// TypeDefinitions.
    pub type_definitions: Vec<SimpleType>,
    /// LogCategories.
    pub log_categories: Vec<LogCategory>,
    /// DefaultExperiment.
    pub default_experiment: Option<DefaultExperiment>,
    /// ModelVariables in document order.
    pub variables: Vec<ScalarVariable>,
    /// ModelStructure outputs: 0-based indices into `variables`.
    pub structure_outputs: Vec<usize>,
    #[serde(skip)]
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    /// Read and parse a `modelDescription.xml` file.
    pub fn from_file(path: &Path) -> Result<Self, DescriptionError> {
        let text =
            std::fs::read_to_string(path).map_err(|source| DescriptionError::Io { path: path.to_owned(), source })?;
        Self::parse(&text)
    }

    /// Parse the text of a `modelDescription.xml`.
    pub fn parse(xml: &str) -> Result<Self, DescriptionError> {
        Parser::new(xml).run()
    }

    /// The interfaces the FMU declares, Co-Simulation first.
    pub fn interfaces(&self) -> Vec<Interface> {
        let mut v = Vec::with_capacity(2);
        if self.co_simulation.is_some() {
            v.push(Interface::CoSimulation);
        }
        if self.model_exchange.is_some() {
            v.push(Interface::ModelExchange);
        }
        v
    }

    /// The `modelIdentifier` of an interface, `None` if the FMU does not declare it.
    pub fn model_identifier(&self, interface: Interface) -> Option<&str> {
        match interface {
            Interface::CoSimulation => self.co_simulation.as_ref().map(|c| c.model_identifier.as_str()),
            Interface::ModelExchange => self.model_exchange.as_ref().map(|m| m.model_identifier.as_str()),
        }
    }

    /// The capabilities declared for an interface (all false if it is absent).
    pub fn capabilities(&self, interface: Interface) -> Capabilities {
        match interface {
            Interface::CoSimulation => {
                self.co_simulation.as_ref().map_or_else(Capabilities::default, |c| Capabilities {
                    can_get_and_set_fmu_state: c.can_get_and_set_fmu_state,
                    can_serialize_fmu_state: c.can_serialize_fmu_state,
                    provides_directional_derivative: c.provides_directional_derivative,
                })
            }
            Interface::ModelExchange => {
                self.model_exchange.as_ref().map_or_else(Capabilities::default, |m| Capabilities {
                    can_get_and_set_fmu_state: m.can_get_and_set_fmu_state,
                    can_serialize_fmu_state: m.can_serialize_fmu_state,
                    provides_directional_derivative: m.provides_directional_derivative,
                })
            }
        }
    }

    /// The variable with this name.
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    /// Index of the variable with this name in `variables`.
    pub fn variable_index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// Variables of the given causality, in document order.
    pub fn variables_with(&self, causality: Causality) -> impl Iterator<Item = &ScalarVariable> {
        self.variables.iter().filter(move |v| v.causality == causality)
    }

    /// Input variables in document order.
    pub fn inputs(&self) -> impl Iterator<Item = &ScalarVariable> {
        self.variables_with(Causality::Input)
    }

    /// Output variables in document order.
    pub fn outputs(&self) -> impl Iterator<Item = &ScalarVariable> {
        self.variables_with(Causality::Output)
    }

    /// The unit definition with this name.
    pub fn unit(&self, name: &str) -> Option<&Unit> {
        self.units.iter().find(|u| u.name == name)
    }

    /// The type definition with this name.
    pub fn simple_type(&self, name: &str) -> Option<&SimpleType> {
        self.type_definitions.iter().find(|t| t.name == name)
    }
}

// ---- parser ---------------------------------------------------------------------------

/// The attributes of one element, with its name and position for error messages.
struct Attrs {
    element: String,
    pos: Pos,
    list: Vec<(String, String)>,
}

impl Attrs {
    fn get(&self, name: &str) -> Option<&str> {
        self.list.iter().find(|(k, _)| k == name).map(|(_, v)| v.as_str())
    }

    fn opt_string(&self, name: &str) -> Option<String> {
        self.get(name).map(str::to_owned)
    }

    fn req(&self, name: &'static str) -> Result<&str, DescriptionError> {
        self.get(name).ok_or_else(|| DescriptionError::MissingAttribute {
            element: self.element.clone(),
            attribute: name,
            pos: self.pos,
        })
    }

    fn invalid(&self, name: &str, value: &str, reason: impl Into<String>) -> DescriptionError {
        DescriptionError::InvalidAttribute {
            element: self.element.clone(),
            attribute: name.to_owned(),
            value: value.to_owned(),
            reason: reason.into(),
            pos: self.pos,
        }
    }

    fn parse_with<T>(
        &self,
        name: &str,
        what: &str,
        f: impl Fn(&str) -> Option<T>,
    ) -> Result<Option<T>, DescriptionError> {
        match self.get(name) {
            None => Ok(None),
            Some(v) => f(v.trim()).map(Some).ok_or_else(|| self.invalid(name, v, format!("expected {what}"))),
        }
    }

    fn opt_bool(&self, name: &str) -> Result<Option<bool>, DescriptionError> {
        self.parse_with(name, "true or false", parse_xml_bool)
    }

    fn bool_or(&self, name: &str, default: bool) -> Result<bool, DescriptionError> {
        Ok(self.opt_bool(name)?.unwrap_or(default))
    }

    fn opt_f64(&self, name: &str) -> Result<Option<f64>, DescriptionError> {
        self.parse_with(name, "a real number", |s| s.parse::<f64>().ok())
    }

    fn opt_i32(&self, name: &str) -> Result<Option<i32>, DescriptionError> {
        self.parse_with(name, "an integer", |s| s.parse::<i32>().ok())
    }

    fn opt_u32(&self, name: &str) -> Result<Option<u32>, DescriptionError> {
        self.parse_with(name, "a non-negative integer", |s| s.parse::<u32>().ok())
    }

    fn opt_enum<T>(
        &self,
        name: &str,
        what: &str,
        f: impl Fn(&str) -> Option<T>,
    ) -> Result<Option<T>, DescriptionError> {
        self.parse_with(name, what, f)
    }
}

/// Why `id` cannot be a `modelIdentifier`, if it cannot: FMI 2.0 makes it the shared
/// library's file name and the prefix of its C functions, so it must be a C identifier
/// (ASCII letters, digits and `_`, not starting with a digit); anything else (`../x`,
/// `/tmp/x`, the empty string) would let the description point the loader elsewhere.
pub fn check_model_identifier(id: &str) -> Result<(), &'static str> {
    let mut chars = id.chars();
    match chars.next() {
        None => Err("it is empty; it must be a C identifier"),
        Some(c) if c.is_ascii_digit() => Err("it starts with a digit; it must be a C identifier"),
        _ if !id.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') => {
            Err("it must be a C identifier (ASCII letters, digits and '_'): it names the library file")
        }
        _ => Ok(()),
    }
}

/// The element's `modelIdentifier`, required and checked with [`check_model_identifier`].
fn model_identifier(a: &Attrs) -> Result<String, DescriptionError> {
    let id = a.req("modelIdentifier")?;
    check_model_identifier(id).map_err(|reason| a.invalid("modelIdentifier", id, reason))?;
    Ok(id.to_owned())
}

fn parse_xml_bool(s: &str) -> Option<bool> {
    match s {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// A ScalarVariable being assembled until its end tag.
struct PendingVar {
    attrs: Attrs,
    type_attrs: Option<(VarType, Attrs)>,
}

/// A SimpleType being assembled until its end tag.
struct PendingType {
    attrs: Attrs,
    body: Option<(VarType, Attrs)>,
    items: Vec<EnumItem>,
}

struct Parser<'a> {
    src: &'a str,
    /// Byte offsets of line starts, for offset -> line/column.
    line_starts: Vec<usize>,
    stack: Vec<String>,
    root: Option<Attrs>,
    co_simulation: Option<CoSimulation>,
    model_exchange: Option<ModelExchange>,
    units: Vec<Unit>,
    types: Vec<SimpleType>,
    log_categories: Vec<LogCategory>,
    default_experiment: Option<DefaultExperiment>,
    variables: Vec<ScalarVariable>,
    outputs: Vec<(usize, Pos)>,
    pending_var: Option<PendingVar>,
    pending_type: Option<PendingType>,
}

impl<'a> Parser<'a> {
    fn new(src: &'a str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        Self {
            src,
            line_starts,
            stack: Vec::new(),
            root: None,
            co_simulation: None,
            model_exchange: None,
            units: Vec::new(),
            types: Vec::new(),
            log_categories: Vec::new(),
            default_experiment: None,
            variables: Vec::new(),
            outputs: Vec::new(),
            pending_var: None,
            pending_type: None,
        }
    }

    fn pos_of(&self, offset: usize) -> Pos {
        let offset = offset.min(self.src.len());
        let line = self.line_starts.partition_point(|&s| s <= offset);
        let start = self.line_starts[line - 1];
        let column = self.src.get(start..offset).map_or(offset - start, |s| s.chars().count()) + 1;
        Pos { line, column }
    }

    fn run(mut self) -> Result<ModelDescription, DescriptionError> {
        let mut reader = Reader::from_str(self.src);
        reader.config_mut().trim_text(true);
        reader.config_mut().check_end_names = true;
        loop {
            let before = reader.buffer_position() as usize;
            let event = reader.read_event().map_err(|e| DescriptionError::Xml {
                pos: self.pos_of(reader.error_position() as usize),
                message: e.to_string(),
            })?;
            // The element starts at the first '<' after the previous event.
            let start = self.src.get(before..).and_then(|s| s.find('<')).map_or(before, |i| before + i);
            let pos = self.pos_of(start);
            match event {
                Event::Start(e) => {
                    let attrs = self.attrs(&e, pos)?;
                    self.open(attrs, false)?;
                }
                Event::Empty(e) => {
                    let attrs = self.attrs(&e, pos)?;
                    self.open(attrs, true)?;
                }
                Event::End(_) => self.close()?,
                Event::Eof => break,
                _ => {}
            }
        }
        if !self.stack.is_empty() {
            return Err(DescriptionError::Xml {
                pos: self.pos_of(self.src.len()),
                message: "unexpected end of document".into(),
            });
        }
        self.finish()
    }

    fn attrs(&self, e: &BytesStart<'_>, pos: Pos) -> Result<Attrs, DescriptionError> {
        let element = e.name().as_ref().to_owned();
        let mut list = Vec::new();
        for a in e.attributes() {
            let a = a.map_err(|err| DescriptionError::Xml { pos, message: format!("in <{element}>: {err}") })?;
            let key = a.key.as_ref().to_owned();
            let value = a
                .normalized_value(XmlVersion::Implicit1_0)
                .map_err(|err| DescriptionError::Xml {
                    pos,
                    message: format!("in <{element}> attribute {key}: {err}"),
                })?
                .into_owned();
            list.push((key, value));
        }
        Ok(Attrs { element, pos, list })
    }

    fn parent(&self) -> Option<&str> {
        self.stack.last().map(String::as_str)
    }

    fn open(&mut self, attrs: Attrs, empty: bool) -> Result<(), DescriptionError> {
        let name = attrs.element.clone();
        if self.stack.is_empty() {
            if self.root.is_some() {
                return Err(DescriptionError::Xml { pos: attrs.pos, message: "more than one root element".into() });
            }
            if name != "fmiModelDescription" {
                return Err(DescriptionError::WrongRoot { found: name, pos: attrs.pos });
            }
            self.root = Some(attrs);
        } else {
            let parent = self.parent().unwrap_or_default().to_owned();
            let grand = self.stack.len().checked_sub(2).map(|i| self.stack[i].as_str()).unwrap_or_default().to_owned();
            match (grand.as_str(), parent.as_str(), name.as_str()) {
                (_, "fmiModelDescription", "CoSimulation") => self.co_simulation = Some(parse_cs(&attrs)?),
                (_, "fmiModelDescription", "ModelExchange") => {
                    self.model_exchange = Some(parse_me(&attrs)?);
                }
                (_, "fmiModelDescription", "DefaultExperiment") => {
                    self.default_experiment = Some(DefaultExperiment {
                        start_time: attrs.opt_f64("startTime")?,
                        stop_time: attrs.opt_f64("stopTime")?,
                        tolerance: attrs.opt_f64("tolerance")?,
                        step_size: attrs.opt_f64("stepSize")?,
                    });
                }
                (_, "UnitDefinitions", "Unit") => {
                    self.units.push(Unit {
                        name: attrs.req("name")?.to_owned(),
                        base_unit: None,
                        display_units: Vec::new(),
                    });
                }
                (_, "Unit", "BaseUnit") => {
                    let b = BaseUnit {
                        kg: attrs.opt_i32("kg")?.unwrap_or(0),
                        m: attrs.opt_i32("m")?.unwrap_or(0),
                        s: attrs.opt_i32("s")?.unwrap_or(0),
                        a: attrs.opt_i32("A")?.unwrap_or(0),
                        k: attrs.opt_i32("K")?.unwrap_or(0),
                        mol: attrs.opt_i32("mol")?.unwrap_or(0),
                        cd: attrs.opt_i32("cd")?.unwrap_or(0),
                        rad: attrs.opt_i32("rad")?.unwrap_or(0),
                        factor: attrs.opt_f64("factor")?.unwrap_or(1.0),
                        offset: attrs.opt_f64("offset")?.unwrap_or(0.0),
                    };
                    if let Some(u) = self.units.last_mut() {
                        u.base_unit = Some(b);
                    }
                }
                (_, "Unit", "DisplayUnit") => {
                    let factor = attrs.opt_f64("factor")?.unwrap_or(1.0);
                    if factor == 0.0 || !factor.is_finite() {
                        return Err(attrs.invalid(
                            "factor",
                            attrs.get("factor").unwrap_or_default(),
                            "must be finite and non-zero",
                        ));
                    }
                    let d = DisplayUnit {
                        name: attrs.req("name")?.to_owned(),
                        factor,
                        offset: attrs.opt_f64("offset")?.unwrap_or(0.0),
                    };
                    if let Some(u) = self.units.last_mut() {
                        u.display_units.push(d);
                    }
                }
                (_, "TypeDefinitions", "SimpleType") => {
                    attrs.req("name")?;
                    self.pending_type = Some(PendingType { attrs, body: None, items: Vec::new() });
                }
                (_, "SimpleType", t) if VarType::from_element(t).is_some() => {
                    let vt = VarType::from_element(t).unwrap_or(VarType::Real);
                    if let Some(p) = self.pending_type.as_mut() {
                        if p.body.is_some() {
                            return Err(DescriptionError::Invalid {
                                message: "SimpleType has more than one type element".into(),
                                pos: attrs.pos,
                            });
                        }
                        p.body = Some((vt, attrs));
                    }
                }
                ("SimpleType", "Enumeration", "Item") => {
                    let value = attrs.opt_i32("value")?.ok_or_else(|| DescriptionError::MissingAttribute {
                        element: "Item".into(),
                        attribute: "value",
                        pos: attrs.pos,
                    })?;
                    let item = EnumItem {
                        name: attrs.req("name")?.to_owned(),
                        value,
                        description: attrs.opt_string("description"),
                    };
                    if let Some(p) = self.pending_type.as_mut() {
                        p.items.push(item);
                    }
                }
                (_, "LogCategories", "Category") => {
                    self.log_categories.push(LogCategory {
                        name: attrs.req("name")?.to_owned(),
                        description: attrs.opt_string("description"),
                    });
                }
                (_, "ModelVariables", "ScalarVariable") => {
                    if empty {
                        return Err(DescriptionError::Invalid {
                            message: format!("ScalarVariable {:?} has no type element (Real, Integer, Boolean, String or Enumeration)", attrs.get("name").unwrap_or("?")),
                            pos: attrs.pos,
                        });
                    }
                    self.pending_var = Some(PendingVar { attrs, type_attrs: None });
                }
                (_, "ScalarVariable", t) if VarType::from_element(t).is_some() => {
                    let vt = VarType::from_element(t).unwrap_or(VarType::Real);
                    if let Some(p) = self.pending_var.as_mut() {
                        if p.type_attrs.is_some() {
                            return Err(DescriptionError::Invalid {
                                message: format!(
                                    "ScalarVariable {:?} has more than one type element",
                                    p.attrs.get("name").unwrap_or("?")
                                ),
                                pos: attrs.pos,
                            });
                        }
                        p.type_attrs = Some((vt, attrs));
                    }
                }
                ("ModelStructure", "Outputs", "Unknown") => {
                    let index = attrs.opt_u32("index")?.ok_or_else(|| DescriptionError::MissingAttribute {
                        element: "Unknown".into(),
                        attribute: "index",
                        pos: attrs.pos,
                    })?;
                    if index == 0 {
                        return Err(attrs.invalid("index", "0", "indices are 1-based"));
                    }
                    self.outputs.push((index as usize - 1, attrs.pos));
                }
                _ => {}
            }
        }
        if !empty {
            self.stack.push(name);
        }
        Ok(())
    }

    fn close(&mut self) -> Result<(), DescriptionError> {
        let Some(name) = self.stack.pop() else {
            return Ok(());
        };
        match name.as_str() {
            "ScalarVariable" if self.parent() == Some("ModelVariables") => {
                if let Some(p) = self.pending_var.take() {
                    let v = build_variable(p)?;
                    self.variables.push(v);
                }
            }
            "SimpleType" if self.parent() == Some("TypeDefinitions") => {
                if let Some(p) = self.pending_type.take() {
                    self.types.push(build_type(p)?);
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn finish(self) -> Result<ModelDescription, DescriptionError> {
        let root = self.root.ok_or_else(|| DescriptionError::Xml {
            pos: Pos { line: 1, column: 1 },
            message: "empty document".into(),
        })?;
        let fmi_version = root.req("fmiVersion")?.to_owned();
        if fmi_version.trim() != "2.0" {
            return Err(DescriptionError::UnsupportedVersion { found: fmi_version });
        }
        let model_name = root.req("modelName")?.to_owned();
        let guid = root.req("guid")?.to_owned();
        if self.co_simulation.is_none() && self.model_exchange.is_none() {
            return Err(DescriptionError::NoInterface);
        }

        let mut by_name: HashMap<String, usize> = HashMap::with_capacity(self.variables.len());
        let mut variables = self.variables;
        for (i, v) in variables.iter().enumerate() {
            if let Some(&first) = by_name.get(&v.name) {
                return Err(DescriptionError::DuplicateName {
                    name: v.name.clone(),
                    pos: v.pos,
                    first: variables[first].pos,
                });
            }
            by_name.insert(v.name.clone(), i);
        }
        // Resolve declared types: the variable's own attributes win.
        for v in &mut variables {
            let Some(dt) = v.declared_type.as_deref() else {
                if v.var_type == VarType::Enumeration {
                    return Err(DescriptionError::Invalid {
                        message: format!("Enumeration variable {:?} needs a declaredType", v.name),
                        pos: v.pos,
                    });
                }
                continue;
            };
            let t = self.types.iter().find(|t| t.name == dt).ok_or_else(|| DescriptionError::Invalid {
                message: format!("variable {:?} has declaredType {dt:?}, which is not in TypeDefinitions", v.name),
                pos: v.pos,
            })?;
            if t.var_type != v.var_type {
                return Err(DescriptionError::Invalid {
                    message: format!(
                        "variable {:?} is {} but its declaredType {dt:?} is {}",
                        v.name, v.var_type, t.var_type
                    ),
                    pos: v.pos,
                });
            }
            v.quantity = v.quantity.take().or_else(|| t.quantity.clone());
            v.unit = v.unit.take().or_else(|| t.unit.clone());
            v.display_unit = v.display_unit.take().or_else(|| t.display_unit.clone());
            v.min = v.min.or(t.min);
            v.max = v.max.or(t.max);
        }
        // After the declared types: the bounds a variable ends up with must make sense
        // (a type's own min > max, or NaN bounds, reach the variable here).
        for v in &variables {
            let nan = [v.min, v.max, v.nominal].into_iter().flatten().any(f64::is_nan);
            let crossed = matches!((v.min, v.max), (Some(lo), Some(hi)) if lo > hi);
            if nan || crossed {
                return Err(DescriptionError::Invalid {
                    message: format!(
                        "variable {:?} has min {:?}, max {:?}, nominal {:?} (with its declaredType's): {}",
                        v.name,
                        v.min,
                        v.max,
                        v.nominal,
                        if nan { "NaN is not a bound" } else { "min > max" }
                    ),
                    pos: v.pos,
                });
            }
        }
        let mut structure_outputs = Vec::with_capacity(self.outputs.len());
        for (index, pos) in self.outputs {
            if index >= variables.len() {
                return Err(DescriptionError::Invalid {
                    message: format!(
                        "ModelStructure output index {} is out of range (there are {} variables)",
                        index + 1,
                        variables.len()
                    ),
                    pos,
                });
            }
            structure_outputs.push(index);
        }
        Ok(ModelDescription {
            fmi_version,
            model_name,
            guid,
            description: root.opt_string("description"),
            author: root.opt_string("author"),
            version: root.opt_string("version"),
            generation_tool: root.opt_string("generationTool"),
            generation_date_and_time: root.opt_string("generationDateAndTime"),
            variable_naming_convention: root.opt_string("variableNamingConvention"),
            number_of_event_indicators: root.opt_u32("numberOfEventIndicators")?,
            co_simulation: self.co_simulation,
            model_exchange: self.model_exchange,
            units: self.units,
            type_definitions: self.types,
            log_categories: self.log_categories,
            default_experiment: self.default_experiment,
            variables,
            structure_outputs,
            by_name,
        })
    }
}

fn parse_cs(a: &Attrs) -> Result<CoSimulation, DescriptionError> {
    Ok(CoSimulation {
        model_identifier: model_identifier(a)?,
        needs_execution_tool: a.bool_or("needsExecutionTool", false)?,
        can_handle_variable_communication_step_size: a.bool_or("canHandleVariableCommunicationStepSize", false)?,
        can_interpolate_inputs: a.bool_or("canInterpolateInputs", false)?,
        max_output_derivative_order: a.opt_u32("maxOutputDerivativeOrder")?.unwrap_or(0),
        can_run_asynchronuously: a.bool_or("canRunAsynchronuously", false)?,
        can_be_instantiated_only_once_per_process: a.bool_or("canBeInstantiatedOnlyOncePerProcess", false)?,
        can_not_use_memory_management_functions: a.bool_or("canNotUseMemoryManagementFunctions", false)?,
        can_get_and_set_fmu_state: a.bool_or("canGetAndSetFMUstate", false)?,
        can_serialize_fmu_state: a.bool_or("canSerializeFMUstate", false)?,
        provides_directional_derivative: a.bool_or("providesDirectionalDerivative", false)?,
    })
}

fn parse_me(a: &Attrs) -> Result<ModelExchange, DescriptionError> {
    Ok(ModelExchange {
        model_identifier: model_identifier(a)?,
        needs_execution_tool: a.bool_or("needsExecutionTool", false)?,
        completed_integrator_step_not_needed: a.bool_or("completedIntegratorStepNotNeeded", false)?,
        can_be_instantiated_only_once_per_process: a.bool_or("canBeInstantiatedOnlyOncePerProcess", false)?,
        can_not_use_memory_management_functions: a.bool_or("canNotUseMemoryManagementFunctions", false)?,
        can_get_and_set_fmu_state: a.bool_or("canGetAndSetFMUstate", false)?,
        can_serialize_fmu_state: a.bool_or("canSerializeFMUstate", false)?,
        provides_directional_derivative: a.bool_or("providesDirectionalDerivative", false)?,
    })
}

fn parse_start(vt: VarType, t: &Attrs) -> Result<Option<StartValue>, DescriptionError> {
    Ok(match vt {
        VarType::Real => t.opt_f64("start")?.map(StartValue::Real),
        VarType::Integer | VarType::Enumeration => t.opt_i32("start")?.map(StartValue::Integer),
        VarType::Boolean => t.opt_bool("start")?.map(StartValue::Boolean),
        VarType::String => t.opt_string("start").map(StartValue::String),
    })
}

fn min_max(vt: VarType, t: &Attrs) -> Result<(Option<f64>, Option<f64>), DescriptionError> {
    Ok(match vt {
        VarType::Real => (t.opt_f64("min")?, t.opt_f64("max")?),
        VarType::Integer | VarType::Enumeration => (t.opt_i32("min")?.map(f64::from), t.opt_i32("max")?.map(f64::from)),
        VarType::Boolean | VarType::String => (None, None),
    })
}

fn build_variable(p: PendingVar) -> Result<ScalarVariable, DescriptionError> {
    let a = p.attrs;
    let name = a.req("name")?.to_owned();
    let vr_text = a.req("valueReference")?;
    let value_reference =
        a.opt_u32("valueReference")?.ok_or_else(|| a.invalid("valueReference", vr_text, "expected a number"))?;
    let causality = a
        .opt_enum(
            "causality",
            "one of parameter, calculatedParameter, input, output, local, independent",
            Causality::parse,
        )?
        .unwrap_or(Causality::Local);
    let variability = a
        .opt_enum("variability", "one of constant, fixed, tunable, discrete, continuous", Variability::parse)?
        .unwrap_or(Variability::Continuous);
    let initial = a.opt_enum("initial", "one of exact, approx, calculated", Initial::parse)?;
    let (var_type, t) = p.type_attrs.ok_or_else(|| DescriptionError::Invalid {
        message: format!("ScalarVariable {name:?} has no type element (Real, Integer, Boolean, String or Enumeration)"),
        pos: a.pos,
    })?;
    let start = parse_start(var_type, &t)?;
    let (min, max) = min_max(var_type, &t)?;
    if let (Some(lo), Some(hi)) = (min, max) {
        if lo > hi {
            return Err(t.invalid(
                "min",
                t.get("min").unwrap_or_default(),
                format!("min > max ({lo} > {hi}) for {name:?}"),
            ));
        }
    }
    let is_real = var_type == VarType::Real;
    Ok(ScalarVariable {
        name,
        value_reference,
        description: a.opt_string("description"),
        causality,
        // The schema default `continuous` is only legal for Real; others default to discrete.
        variability: if !is_real && a.get("variability").is_none() { Variability::Discrete } else { variability },
        initial,
        var_type,
        declared_type: t.opt_string("declaredType"),
        quantity: t.opt_string("quantity"),
        unit: if is_real { t.opt_string("unit") } else { None },
        display_unit: if is_real { t.opt_string("displayUnit") } else { None },
        min,
        max,
        nominal: if is_real { t.opt_f64("nominal")? } else { None },
        start,
        derivative: if is_real { t.opt_u32("derivative")? } else { None },
        pos: a.pos,
    })
}

fn build_type(p: PendingType) -> Result<SimpleType, DescriptionError> {
    let a = p.attrs;
    let name = a.req("name")?.to_owned();
    let (var_type, t) = p.body.ok_or_else(|| DescriptionError::Invalid {
        message: format!("SimpleType {name:?} has no type element"),
        pos: a.pos,
    })?;
    let (min, max) = min_max(var_type, &t)?;
    let is_real = var_type == VarType::Real;
    Ok(SimpleType {
        name,
        description: a.opt_string("description"),
        var_type,
        quantity: t.opt_string("quantity"),
        unit: if is_real { t.opt_string("unit") } else { None },
        display_unit: if is_real { t.opt_string("displayUnit") } else { None },
        min,
        max,
        items: p.items,
    })
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A realistic description in the shape of the plant's.
    pub(crate) const FIXTURE: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- test fixture -->
<fmiModelDescription fmiVersion="2.0" modelName="truck" guid="{0000-1111}"
  description="A truck &amp; its tires" version="0.1" generationTool="hand" variableNamingConvention="flat"
  numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="truck_cs" canHandleVariableCommunicationStepSize="true"
    canGetAndSetFMUstate="true" canSerializeFMUstate="1" providesDirectionalDerivative="false"
    canInterpolateInputs="false" maxOutputDerivativeOrder="0" canNotUseMemoryManagementFunctions="true"/>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/><DisplayUnit name="km/h" factor="3.6"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="degC"><BaseUnit K="1" offset="273.15"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" displayUnit="deg" min="-1" max="1"/></SimpleType>
    <SimpleType name="Mode" description="longitudinal mode">
      <Enumeration><Item name="torque" value="1"/><Item name="powertrain" value="2" description="engine"/></Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories><Category name="logAll" description="everything"/></LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.01"/>
  <ModelVariables>
    <ScalarVariable name="steering_angle" valueReference="0" causality="input" description="road-wheel angle">
      <Real declaredType="Angle" start="0"/>
    </ScalarVariable>
    <ScalarVariable name="throttle" valueReference="1" causality="input"><Real unit="1" start="0" min="0" max="1"/></ScalarVariable>
    <ScalarVariable name="x" valueReference="100" causality="output" initial="calculated"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="U" valueReference="101" causality="output" initial="calculated"><Real unit="m/s" displayUnit="km/h"/></ScalarVariable>
    <ScalarVariable name="gear" valueReference="102" causality="output" variability="discrete" initial="calculated"><Integer/></ScalarVariable>
    <ScalarVariable name="use_powertrain" valueReference="200" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <ScalarVariable name="M_s" valueReference="201" causality="parameter" variability="fixed" initial="exact"><Real unit="kg" start="2.4e3" nominal="1000"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="202" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="label" valueReference="203" causality="parameter" variability="fixed"><String start="HMMWV"/></ScalarVariable>
    <ScalarVariable name="vx" valueReference="300"><Real derivative="3"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="3"/><Unknown index="4" dependencies=""/><Unknown index="5"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#;

    #[test]
    fn parses_a_full_description() {
        let md = ModelDescription::parse(FIXTURE).unwrap();
        assert_eq!(md.fmi_version, "2.0");
        assert_eq!(md.model_name, "truck");
        assert_eq!(md.guid, "{0000-1111}");
        assert_eq!(md.description.as_deref(), Some("A truck & its tires"));
        assert_eq!(md.variable_naming_convention.as_deref(), Some("flat"));
        let cs = md.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "truck_cs");
        assert_eq!(md.model_exchange, None);
        assert_eq!(md.interfaces(), [Interface::CoSimulation]);
        assert!(
            cs.can_handle_variable_communication_step_size
                && cs.can_get_and_set_fmu_state
                && cs.can_serialize_fmu_state
        );
        assert!(!cs.provides_directional_derivative && !cs.can_interpolate_inputs && !cs.needs_execution_tool);
        assert!(cs.can_not_use_memory_management_functions);
        assert_eq!(cs.max_output_derivative_order, 0);

        assert_eq!(md.units.len(), 4);
        let ms = md.unit("m/s").unwrap();
        assert_eq!(ms.base_unit.as_ref().unwrap().s, -1);
        assert_eq!(ms.display_units[0].name, "km/h");
        assert!((ms.display_units[0].to_display(10.0) - 36.0).abs() < 1e-12);
        assert_eq!(md.unit("degC").unwrap().base_unit.as_ref().unwrap().offset, 273.15);

        let angle = md.simple_type("Angle").unwrap();
        assert_eq!(
            (angle.var_type, angle.unit.as_deref(), angle.display_unit.as_deref()),
            (VarType::Real, Some("rad"), Some("deg"))
        );
        let mode = md.simple_type("Mode").unwrap();
        assert_eq!(mode.items.len(), 2);
        assert_eq!(mode.items[1].value, 2);
        assert_eq!(md.log_categories[0].name, "logAll");
        let de = md.default_experiment.as_ref().unwrap();
        assert_eq!(
            (de.start_time, de.stop_time, de.step_size, de.tolerance),
            (Some(0.0), Some(10.0), Some(0.01), None)
        );

        assert_eq!(md.variables.len(), 10);
        let steer = md.variable("steering_angle").unwrap();
        assert_eq!(steer.value_reference, 0);
        assert_eq!(steer.causality, Causality::Input);
        assert_eq!(steer.variability, Variability::Continuous);
        assert_eq!(steer.unit.as_deref(), Some("rad"), "unit comes from the declared type");
        assert_eq!(steer.display_unit.as_deref(), Some("deg"));
        assert_eq!((steer.min, steer.max), (Some(-1.0), Some(1.0)));
        assert_eq!(steer.start, Some(StartValue::Real(0.0)));
        assert_eq!(steer.description.as_deref(), Some("road-wheel angle"));
        assert_eq!(steer.pos.line, 24);

        let gear = md.variable("gear").unwrap();
        assert_eq!(
            (gear.var_type, gear.variability, gear.initial),
            (VarType::Integer, Variability::Discrete, Some(Initial::Calculated))
        );
        assert_eq!(md.variable("use_powertrain").unwrap().start, Some(StartValue::Boolean(true)));
        assert_eq!(md.variable("M_s").unwrap().start, Some(StartValue::Real(2400.0)));
        assert_eq!(md.variable("M_s").unwrap().nominal, Some(1000.0));
        assert_eq!(md.variable("mode").unwrap().start, Some(StartValue::Integer(2)));
        assert_eq!(md.variable("mode").unwrap().var_type, VarType::Enumeration);
        assert_eq!(md.variable("label").unwrap().start, Some(StartValue::String("HMMWV".into())));
        let vx = md.variable("vx").unwrap();
        assert_eq!((vx.causality, vx.derivative), (Causality::Local, Some(3)));

        let outs: Vec<&str> = md.outputs().map(|v| v.name.as_str()).collect();
        assert_eq!(outs, ["x", "U", "gear"]);
        assert_eq!(md.structure_outputs, [2, 3, 4]);
        let ins: Vec<&str> = md.inputs().map(|v| v.name.as_str()).collect();
        assert_eq!(ins, ["steering_angle", "throttle"]);
        // The JSON form used by `agv fmu info --json`.
        let json = serde_json::to_value(&md).unwrap();
        assert_eq!(json["co_simulation"]["model_identifier"], "truck_cs");
        assert_eq!(json["variables"][0]["causality"], "input");
    }

    fn err(xml: &str) -> String {
        ModelDescription::parse(xml).unwrap_err().to_string()
    }

    #[test]
    fn malformed_xml_is_reported_with_its_position() {
        let e = err(
            "<fmiModelDescription fmiVersion=\"2.0\">\n  <CoSimulation modelIdentifier=\"a\">\n</fmiModelDescription>",
        );
        assert!(e.starts_with("malformed XML at line 3"), "{e}");
        let e = err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"a\" guid=\"g\">\n<CoSimulation modelIdentifier=\"a\"/>\n<ModelVariables>");
        assert!(e.contains("malformed XML") || e.contains("unexpected end"), "{e}");
        let e = err("<fmiModelDescription fmiVersion=\"2.0\" modelName=\"a\" modelName=\"b\"/>");
        assert!(e.contains("malformed XML at line 1"), "{e}");
        let e = err("");
        assert!(e.contains("empty document"), "{e}");
        let e = err("<notAnFmu/>");
        assert!(e.contains("root element is <notAnFmu>"), "{e}");
    }

    #[test]
    fn model_identifiers_that_are_not_c_identifiers_are_refused() {
        for bad in ["../../../../tmp/x", "/tmp/x", "", "bin/x", "x.so", "1x", " x", "x-y"] {
            let e = err(&FIXTURE.replace("modelIdentifier=\"truck_cs\"", &format!("modelIdentifier=\"{bad}\"")));
            assert!(
                e.contains(&format!("attribute modelIdentifier={bad:?} is invalid")) && e.contains("C identifier"),
                "{bad:?}: {e}"
            );
        }
        for good in ["_x", "Truck_CS_2", "a"] {
            let md = ModelDescription::parse(&FIXTURE.replace("truck_cs", good)).unwrap();
            assert_eq!(md.model_identifier(Interface::CoSimulation), Some(good));
        }
    }

    #[test]
    fn missing_required_attributes_are_named() {
        let e = err(&FIXTURE.replace(" guid=\"{0000-1111}\"", ""));
        assert!(e.contains("<fmiModelDescription> at line 3, column 1 lacks the required attribute \"guid\""), "{e}");
        let e = err(&FIXTURE
            .replace("<ScalarVariable name=\"throttle\" valueReference=\"1\"", "<ScalarVariable name=\"throttle\""));
        assert!(e.contains("<ScalarVariable> at line 27, column 5") && e.contains("\"valueReference\""), "{e}");
        let e = err(&FIXTURE.replace("modelIdentifier=\"truck_cs\" ", ""));
        assert!(e.contains("<CoSimulation>") && e.contains("\"modelIdentifier\""), "{e}");
        let e = err(&FIXTURE.replace("<Unknown index=\"3\"/>", "<Unknown/>"));
        assert!(e.contains("<Unknown>") && e.contains("\"index\""), "{e}");
    }

    #[test]
    fn invalid_values_are_reported() {
        let e = err(&FIXTURE.replace("valueReference=\"1\"", "valueReference=\"one\""));
        assert!(e.contains("valueReference=\"one\" is invalid"), "{e}");
        let e = err(&FIXTURE.replace("causality=\"input\" description", "causality=\"sideways\" description"));
        assert!(e.contains("causality=\"sideways\""), "{e}");
        let e = err(&FIXTURE.replace("start=\"2.4e3\"", "start=\"heavy\""));
        assert!(e.contains("start=\"heavy\"") && e.contains("real number"), "{e}");
        let e = err(&FIXTURE.replace("canGetAndSetFMUstate=\"true\"", "canGetAndSetFMUstate=\"maybe\""));
        assert!(e.contains("true or false"), "{e}");
        let e = err(&FIXTURE.replace("declaredType=\"Angle\"", "declaredType=\"Nope\""));
        assert!(e.contains("declaredType \"Nope\""), "{e}");
        let e = err(&FIXTURE.replace("<Unknown index=\"5\"/>", "<Unknown index=\"50\"/>"));
        assert!(e.contains("index 50 is out of range"), "{e}");
        let e = err(&FIXTURE.replace("<Real unit=\"m\"/>", ""));
        assert!(e.contains("\"x\" has no type element"), "{e}");
    }

    #[test]
    fn model_exchange_only_and_both_interfaces_parse() {
        let me_only = FIXTURE.replace(
            "<CoSimulation modelIdentifier=\"truck_cs\"",
            "<ModelExchange modelIdentifier=\"truck_me\" completedIntegratorStepNotNeeded=\"true\"",
        );
        let md = ModelDescription::parse(&me_only).unwrap();
        assert_eq!(md.co_simulation, None);
        assert_eq!(md.interfaces(), [Interface::ModelExchange]);
        let me = md.model_exchange.as_ref().unwrap();
        assert_eq!(me.model_identifier, "truck_me");
        assert!(me.completed_integrator_step_not_needed && me.can_get_and_set_fmu_state && me.can_serialize_fmu_state);
        assert_eq!(md.model_identifier(Interface::CoSimulation), None);
        let caps = md.capabilities(Interface::ModelExchange);
        assert!(caps.can_get_and_set_fmu_state && !caps.provides_directional_derivative);
        assert_eq!(md.capabilities(Interface::CoSimulation), Capabilities::default());

        let both =
            FIXTURE.replace("<UnitDefinitions>", "<ModelExchange modelIdentifier=\"truck_me\"/>\n  <UnitDefinitions>");
        let md = ModelDescription::parse(&both).unwrap();
        assert_eq!(md.interfaces(), [Interface::CoSimulation, Interface::ModelExchange]);
        assert_eq!(md.model_identifier(Interface::ModelExchange), Some("truck_me"));
        assert!(!md.capabilities(Interface::ModelExchange).can_get_and_set_fmu_state);
        let e = err(&FIXTURE.replace("<UnitDefinitions>", "<ModelExchange/>\n  <UnitDefinitions>"));
        assert!(e.contains("<ModelExchange>") && e.contains("modelIdentifier"), "{e}");
    }

    #[test]
    fn bounds_that_make_no_sense_are_refused_after_the_declared_types() {
        // Found by the long fuzzing campaign: a SimpleType's min > max reached its variables.
        let e = err(&FIXTURE.replace(r#"min="-1" max="1""#, r#"min="2" max="1""#));
        assert!(e.contains("\"steering_angle\"") && e.contains("min > max"), "{e}");
        for bad in ["NaN", "nan"] {
            let e = err(&FIXTURE.replace(r#"min="-1" max="1""#, &format!(r#"min="{bad}" max="1""#)));
            assert!(e.contains("NaN is not a bound"), "{e}");
        }
        let e = err(&FIXTURE.replace(r#"nominal="1000""#, r#"nominal="NaN""#));
        assert!(e.contains("NaN is not a bound") && e.contains("\"M_s\""), "{e}");
        // Infinite bounds (xs:double's INF) are bounds.
        let md = ModelDescription::parse(&FIXTURE.replace(r#"min="-1" max="1""#, r#"min="-INF" max="INF""#)).unwrap();
        assert_eq!(md.variable("steering_angle").unwrap().max, Some(f64::INFINITY));
    }

    #[test]
    fn wrong_version_no_interface_and_duplicates_are_refused() {
        let e = err(&FIXTURE.replace("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\""));
        assert!(e.contains("unsupported fmiVersion \"3.0\""), "{e}");
        let none =
            FIXTURE.replace("<CoSimulation modelIdentifier=\"truck_cs\"", "<Vendor modelIdentifier=\"truck_cs\"");
        let e = err(&none);
        assert!(e.contains("neither a <CoSimulation> nor a <ModelExchange>"), "{e}");
        let dup = FIXTURE.replace("name=\"throttle\"", "name=\"steering_angle\"");
        let e = err(&dup);
        assert!(
            e.contains("duplicate variable name \"steering_angle\" at line 27, column 5")
                && e.contains("first defined at line 24, column 5"),
            "{e}"
        );
    }
}
