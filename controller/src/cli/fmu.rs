//! `agv fmu`: inspect an FMU (`info`) and run it in open loop (`simulate`).
//!
//! ```text
//! agv fmu info target/fmu/agv_plant.fmu            # identifiers, capabilities, variables
//! agv fmu info --json target/fmu/agv_plant.fmu     # the whole model description as JSON
//! agv fmu simulate target/fmu/agv_plant.fmu --stop-time 10 --step 0.01 \
//!     --input inputs.csv --param initial_speed=20 --param use_powertrain=false \
//!     --output out.csv
//! agv fmu simulate target/fmu/agv_plant.fmu --interface me --rtol 1e-6 ...   # Model Exchange
//! ```
//!
//! The input CSV has a `time` (or `time [s]`) column and one column per input, named
//! `name` or `name [unit]` (the unit may be a display unit, e.g. `steering_angle [deg]`);
//! values are interpolated linearly between rows and held outside them, as fmpy does.
//! The output CSV has `time [s]` and every output as `name [unit]`, one row at the start
//! time (after initialisation) and one after each communication step.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};

use crate::fmu::description::{Causality, Interface as FmiInterface, ModelDescription};
use crate::fmu::input::InputTable;
use crate::fmu::me::{simulate_me, MeStructure};
use crate::fmu::simulate::{parse_param, simulate, SimulateOptions};
use crate::fmu::Fmu;

/// Where `scripts/build-fmu.sh` puts the plant FMU: the default `--fmu` of `agv run` and
/// `agv characterize`.
pub const DEFAULT_PLANT_FMU: &str = "target/fmu/agv_plant.fmu";

/// The context of a failure to open the plant FMU at `path`: the build hint only for the
/// project's own default path, since another FMU is not built by the project's script.
pub fn open_plant_context(path: &Path) -> String {
    if path.ends_with(DEFAULT_PLANT_FMU) {
        format!("cannot open the plant FMU {} (build it with scripts/build-fmu.sh)", path.display())
    } else {
        format!("cannot open the plant FMU {}", path.display())
    }
}

/// `agv fmu ...`
#[derive(Debug, Args)]
pub struct FmuArgs {
    /// The FMU action.
    #[command(subcommand)]
    pub command: FmuCommand,
}

/// The FMU actions.
#[derive(Debug, Subcommand)]
pub enum FmuCommand {
    /// Show model name, GUID, identifiers, capabilities and variables.
    Info(InfoArgs),
    /// Run the FMU with fixed communication steps and write every output to CSV.
    Simulate(SimulateArgs),
}

/// `agv fmu info`
#[derive(Debug, Args)]
pub struct InfoArgs {
    /// The .fmu file.
    pub fmu: PathBuf,
    /// Print the whole model description as JSON.
    #[arg(long)]
    pub json: bool,
}

/// `agv fmu simulate`
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The .fmu file.
    pub fmu: PathBuf,
    /// Stop time in s (default: the DefaultExperiment's).
    #[arg(long, value_name = "T", allow_negative_numbers = true)]
    pub stop_time: Option<f64>,
    /// Communication step in s (default: the DefaultExperiment's stepSize).
    #[arg(long, value_name = "H", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Start time in s (default: the DefaultExperiment's, else 0).
    #[arg(long, value_name = "T0", allow_negative_numbers = true)]
    pub start_time: Option<f64>,
    /// Input CSV: a `time` column and one column per input (`name` or `name [unit]`).
    #[arg(long, value_name = "CSV")]
    pub input: Option<PathBuf>,
    /// Parameter set before initialisation, as name=value (repeatable).
    #[arg(long = "param", short = 'p', value_name = "NAME=VALUE")]
    pub params: Vec<String>,
    /// Output CSV: `time [s]` then every output as `name [unit]`.
    #[arg(long, short = 'o', value_name = "CSV")]
    pub output: PathBuf,
    /// The FMI interface: `cs` steps the FMU's own integrator; `me` integrates its
    /// derivatives here (adaptive Dormand-Prince 5(4), state events located by bisection,
    /// time and input events; see `agv::fmu::me`), with outputs every `--step`. Default:
    /// `cs`, or `me` for an FMU that offers Model Exchange only.
    #[arg(long, value_enum)]
    pub interface: Option<Interface>,
    /// Relative tolerance of the Model Exchange integrator (absolute: rtol times each
    /// state's nominal value).
    #[arg(long, value_name = "RTOL", default_value_t = 1e-6)]
    pub rtol: f64,
}

/// `--interface`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Interface {
    /// Co-Simulation.
    Cs,
    /// Model Exchange.
    Me,
}

/// Run an `agv fmu` command.
pub fn run(args: FmuArgs) -> Result<()> {
    match args.command {
        FmuCommand::Info(a) => info(a),
        FmuCommand::Simulate(a) => simulate_cmd(a),
    }
}

fn info(a: InfoArgs) -> Result<()> {
    let md = Fmu::read_model_description(&a.fmu).with_context(|| format!("cannot read {}", a.fmu.display()))?;
    let mut out = std::io::stdout().lock();
    if a.json {
        serde_json::to_writer_pretty(&mut out, &md)?;
        writeln!(out)?;
    } else {
        let text = render_info(&md);
        let me = MeStructure::of_fmu(&a.fmu)?;
        // The Model Exchange details go right under its identifier line.
        match (me, text.find("Capabilities\n")) {
            (Some(me), Some(at)) => {
                out.write_all(&text.as_bytes()[..at])?;
                out.write_all(render_model_exchange(&me).as_bytes())?;
                out.write_all(&text.as_bytes()[at..])?;
            }
            _ => out.write_all(text.as_bytes())?,
        }
    }
    Ok(())
}

/// The Model Exchange lines of `agv fmu info`.
pub fn render_model_exchange(me: &MeStructure) -> String {
    format!(
        "  continuous states {}, event indicators {}, completedIntegratorStepNotNeeded {}\n  \
         (agv fmu simulate --interface me integrates it)\n",
        me.states,
        me.event_indicators,
        yes(me.completed_integrator_step_not_needed)
    )
}

fn yes(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

/// The human-readable `agv fmu info` text.
pub fn render_info(md: &ModelDescription) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let opt = |o: &Option<String>| o.clone().unwrap_or_else(|| "-".into());
    let _ = writeln!(s, "Model name        {}", md.model_name);
    let _ = writeln!(s, "Description       {}", opt(&md.description));
    let _ = writeln!(s, "FMI version       {}", md.fmi_version);
    let _ = writeln!(s, "GUID              {}", md.guid);
    let _ = writeln!(s, "Version           {}", opt(&md.version));
    let _ = writeln!(s, "Generation tool   {}", opt(&md.generation_tool));
    let interfaces: Vec<String> = md.interfaces().iter().map(ToString::to_string).collect();
    let _ = writeln!(s, "Interfaces        {}", interfaces.join(", "));
    match &md.co_simulation {
        Some(cs) => {
            let _ = writeln!(s, "Co-Simulation     modelIdentifier {}", cs.model_identifier);
        }
        None => {
            let _ = writeln!(s, "Co-Simulation     - (agv fmu simulate uses Model Exchange)");
        }
    }
    if let Some(me) = &md.model_exchange {
        let _ = writeln!(s, "Model Exchange    modelIdentifier {}", me.model_identifier);
    }
    let _ = writeln!(s, "Capabilities");
    if let Some(cs) = &md.co_simulation {
        for (name, v) in [
            ("canHandleVariableCommunicationStepSize", yes(cs.can_handle_variable_communication_step_size)),
            ("canGetAndSetFMUstate", yes(cs.can_get_and_set_fmu_state)),
            ("canSerializeFMUstate", yes(cs.can_serialize_fmu_state)),
            ("providesDirectionalDerivative", yes(cs.provides_directional_derivative)),
            ("canInterpolateInputs", yes(cs.can_interpolate_inputs)),
            ("canRunAsynchronuously", yes(cs.can_run_asynchronuously)),
            ("canBeInstantiatedOnlyOncePerProcess", yes(cs.can_be_instantiated_only_once_per_process)),
            ("canNotUseMemoryManagementFunctions", yes(cs.can_not_use_memory_management_functions)),
            ("needsExecutionTool", yes(cs.needs_execution_tool)),
        ] {
            let _ = writeln!(s, "  {name:<40} {v}");
        }
        let _ = writeln!(s, "  {:<40} {}", "maxOutputDerivativeOrder", cs.max_output_derivative_order);
    } else if let Some(me) = &md.model_exchange {
        for (name, v) in [
            ("canGetAndSetFMUstate", yes(me.can_get_and_set_fmu_state)),
            ("canSerializeFMUstate", yes(me.can_serialize_fmu_state)),
            ("providesDirectionalDerivative", yes(me.provides_directional_derivative)),
            ("canBeInstantiatedOnlyOncePerProcess", yes(me.can_be_instantiated_only_once_per_process)),
            ("canNotUseMemoryManagementFunctions", yes(me.can_not_use_memory_management_functions)),
            ("needsExecutionTool", yes(me.needs_execution_tool)),
        ] {
            let _ = writeln!(s, "  {name:<40} {v}");
        }
    }
    if let Some(de) = &md.default_experiment {
        let f = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            s,
            "Default experiment  start {} s, stop {} s, step {} s, tolerance {}",
            f(de.start_time),
            f(de.stop_time),
            f(de.step_size),
            f(de.tolerance)
        );
    }
    let count = |c| md.variables_with(c).count();
    let _ = writeln!(
        s,
        "Variables         {} ({} inputs, {} outputs, {} parameters)",
        md.variables.len(),
        count(Causality::Input),
        count(Causality::Output),
        count(Causality::Parameter)
    );
    let header = ["vr", "name", "causality", "variability", "type", "unit", "start", "description"];
    let rows: Vec<[String; 8]> = md
        .variables
        .iter()
        .map(|v| {
            let unit = match (&v.unit, &v.display_unit) {
                (Some(u), Some(d)) if d != u => format!("{u} ({d})"),
                (Some(u), _) => u.clone(),
                _ => String::new(),
            };
            [
                v.value_reference.to_string(),
                v.name.clone(),
                v.causality.to_string(),
                v.variability.to_string(),
                v.var_type.to_string(),
                unit,
                v.start.as_ref().map(|x| x.to_string()).unwrap_or_default(),
                v.description.clone().unwrap_or_default(),
            ]
        })
        .collect();
    let mut widths = header.map(str::len);
    for r in &rows {
        for (w, c) in widths.iter_mut().zip(r.iter()) {
            *w = (*w).max(c.chars().count());
        }
    }
    let line = |cells: &[String]| {
        let mut l = String::new();
        for (i, c) in cells.iter().enumerate() {
            if i + 1 == cells.len() {
                l.push_str(c);
            } else {
                let _ = write!(l, "{c:<w$}  ", w = widths[i]);
            }
        }
        l.trim_end().to_owned()
    };
    let _ = writeln!(s, "{}", line(&header.map(String::from)));
    for r in &rows {
        let _ = writeln!(s, "{}", line(r));
    }
    s
}

fn simulate_cmd(a: SimulateArgs) -> Result<()> {
    let interface = match a.interface {
        Some(Interface::Cs) => FmiInterface::CoSimulation,
        Some(Interface::Me) => FmiInterface::ModelExchange,
        None => {
            let md = Fmu::read_model_description(&a.fmu).with_context(|| format!("cannot read {}", a.fmu.display()))?;
            if md.co_simulation.is_none() {
                eprintln!("{} offers Model Exchange only: integrating it through Model Exchange", a.fmu.display());
                FmiInterface::ModelExchange
            } else {
                FmiInterface::CoSimulation
            }
        }
    };
    let fmu = Fmu::open_for(&a.fmu, interface).with_context(|| {
        let hint = match interface {
            FmiInterface::CoSimulation => " (use --interface me for a Model Exchange FMU)",
            FmiInterface::ModelExchange => "",
        };
        format!("cannot open {}{hint}", a.fmu.display())
    })?;
    let md = fmu.description().clone();
    let de = md.default_experiment.clone().unwrap_or_default();
    let start_time = a.start_time.or(de.start_time).unwrap_or(0.0);
    let Some(stop_time) = a.stop_time.or(de.stop_time) else {
        bail!("no --stop-time given and the FMU has no DefaultExperiment stopTime");
    };
    let Some(step) = a.step.or(de.step_size) else {
        bail!("no --step given and the FMU has no DefaultExperiment stepSize");
    };
    let params = a.params.iter().map(|p| parse_param(&md, p)).collect::<Result<Vec<_>>>()?;
    let input = a.input.as_deref().map(|p| InputTable::from_path(p, &md)).transpose()?;
    let opts = SimulateOptions { start_time, stop_time, step, params, input };
    let result = match interface {
        FmiInterface::CoSimulation => simulate(&fmu, &opts),
        FmiInterface::ModelExchange => simulate_me(&fmu, &opts, a.rtol).map(|(r, stats)| {
            eprintln!(
                "Model Exchange: {} steps ({} rejected), {} derivative evaluations, {} state events, {} time/input events",
                stats.steps, stats.rejected, stats.evaluations, stats.state_events, stats.time_events
            );
            r
        }),
    }
    .with_context(|| format!("simulation of {} failed", a.fmu.display()))?;
    let file = std::fs::File::create(&a.output).with_context(|| format!("cannot create {}", a.output.display()))?;
    result.write_csv(std::io::BufWriter::new(file)).with_context(|| format!("cannot write {}", a.output.display()))?;
    log::info!("wrote {} rows of {} outputs to {}", result.rows.len(), result.names.len(), a.output.display());
    Ok(())
}
