//! An open-loop Co-Simulation run of an FMU with fixed communication steps: parameters
//! set before initialisation, inputs from an [`InputTable`] applied at every
//! communication point, and every output recorded at the start (after initialisation)
//! and after each step. The result is written as CSV with units in the header.
//!
//! The loop follows fmpy's `simulateCS` (same communication points, same input values)
//! so that a run here and the same run through fmpy agree.

use std::io::Write;

use anyhow::{ensure, Context, Result};

use super::description::{Interface, ModelDescription, VarType};
use super::input::{isclose, InputTable};
use super::instance::{FmuInstance, Value};
use super::Fmu;

/// What to run.
#[derive(Debug, Clone, Default)]
pub struct SimulateOptions {
    /// Start time (s).
    pub start_time: f64,
    /// Stop time (s).
    pub stop_time: f64,
    /// Communication step (s); the last step is shortened to end at the stop time, and
    /// steps are split at input events, when the FMU accepts variable steps.
    pub step: f64,
    /// Parameters (and initial input values) set before initialisation, as text.
    pub params: Vec<(String, String)>,
    /// Input signals.
    pub input: Option<InputTable>,
}

/// A recorded run: output names with units and one row per communication point.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulationResult {
    /// Column headers, `time [s]` first, then `name [unit]` per output.
    pub headers: Vec<String>,
    /// Output variable names, in column order (without time).
    pub names: Vec<String>,
    /// Rows: time then the outputs (Integer and Boolean outputs as numbers).
    pub rows: Vec<Vec<f64>>,
}

impl SimulationResult {
    /// Index of an output column (0 is time).
    pub fn column(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name).map(|i| i + 1)
    }

    /// Write the result as CSV with full-precision numbers.
    pub fn write_csv<W: Write>(&self, out: W) -> Result<()> {
        let mut w = csv::Writer::from_writer(out);
        w.write_record(&self.headers)?;
        let mut cells: Vec<String> = Vec::with_capacity(self.headers.len());
        for row in &self.rows {
            cells.clear();
            cells.extend(row.iter().map(|&v| format_f64(v)));
            w.write_record(&cells)?;
        }
        w.flush()?;
        Ok(())
    }
}

/// Shortest text that parses back to exactly `v` (exponent form for extreme magnitudes).
pub fn format_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || !v.is_finite() || (1e-5..1e16).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Header cell for a variable: `name [unit]`, or just `name` without a unit.
pub fn header_for(name: &str, unit: Option<&str>) -> String {
    match unit {
        Some(u) if !u.is_empty() => format!("{name} [{u}]"),
        _ => name.to_owned(),
    }
}

/// The outputs of a description grouped by how they are read (also used by `fmu::me`).
pub(crate) struct OutputPlan {
    pub(crate) real_vrs: Vec<u32>,
    real_cols: Vec<usize>,
    pub(crate) int_vrs: Vec<u32>,
    int_cols: Vec<usize>,
    bool_vrs: Vec<u32>,
    bool_cols: Vec<usize>,
    pub(crate) headers: Vec<String>,
    pub(crate) names: Vec<String>,
}

impl OutputPlan {
    pub(crate) fn new(md: &ModelDescription) -> Self {
        let mut p = OutputPlan {
            real_vrs: vec![],
            real_cols: vec![],
            int_vrs: vec![],
            int_cols: vec![],
            bool_vrs: vec![],
            bool_cols: vec![],
            headers: vec!["time [s]".to_owned()],
            names: vec![],
        };
        for v in md.outputs() {
            let col = p.names.len() + 1;
            match v.var_type {
                VarType::Real => {
                    p.real_vrs.push(v.value_reference);
                    p.real_cols.push(col);
                }
                VarType::Integer | VarType::Enumeration => {
                    p.int_vrs.push(v.value_reference);
                    p.int_cols.push(col);
                }
                VarType::Boolean => {
                    p.bool_vrs.push(v.value_reference);
                    p.bool_cols.push(col);
                }
                VarType::String => {
                    log::warn!("output {:?} is a String and is not recorded", v.name);
                    continue;
                }
            }
            p.names.push(v.name.clone());
            p.headers.push(header_for(&v.name, v.unit.as_deref()));
        }
        p
    }

    pub(crate) fn record(
        &self,
        inst: &mut FmuInstance,
        time: f64,
        reals: &mut [f64],
        ints: &mut [i32],
    ) -> Result<Vec<f64>> {
        let mut row = vec![0.0; self.names.len() + 1];
        row[0] = time;
        inst.get_real_into(&self.real_vrs, reals)?;
        for (&c, &v) in self.real_cols.iter().zip(reals.iter()) {
            row[c] = v;
        }
        inst.get_integer_into(&self.int_vrs, ints)?;
        for (&c, &v) in self.int_cols.iter().zip(ints.iter()) {
            row[c] = f64::from(v);
        }
        if !self.bool_vrs.is_empty() {
            for (&c, v) in self.bool_cols.iter().zip(inst.get_boolean(&self.bool_vrs)?) {
                row[c] = if v { 1.0 } else { 0.0 };
            }
        }
        Ok(row)
    }
}

/// Set every input of the table to its value at `time`.
pub(crate) fn apply_inputs(
    inst: &mut FmuInstance,
    table: &InputTable,
    time: f64,
    after_event: bool,
    real_vrs: &[u32],
    real_buf: &mut Vec<f64>,
) -> Result<()> {
    real_buf.clear();
    for (i, c) in table.columns.iter().enumerate() {
        let v = table.value(i, time, after_event);
        match c.var_type {
            VarType::Real => real_buf.push(v),
            VarType::Integer | VarType::Enumeration => inst.set_integer(&[c.value_reference], &[v as i32])?,
            VarType::Boolean => inst.set_boolean(&[c.value_reference], &[v != 0.0])?,
            VarType::String => {}
        }
    }
    inst.set_real(real_vrs, real_buf).with_context(|| format!("setting the inputs at t = {time} s"))?;
    Ok(())
}

/// Parse `name=value` pairs, resolving them against the description.
pub fn parse_param(md: &ModelDescription, text: &str) -> Result<(String, String)> {
    let (name, value) =
        text.split_once('=').with_context(|| format!("parameter {text:?} is not of the form name=value"))?;
    let name = name.trim();
    ensure!(md.variable(name).is_some(), "parameter {text:?}: the FMU has no variable named {name:?}");
    Ok((name.to_owned(), value.trim().to_owned()))
}

/// Run the FMU in open loop and return the recorded outputs.
pub fn simulate(fmu: &Fmu, opts: &SimulateOptions) -> Result<SimulationResult> {
    ensure!(opts.step.is_finite() && opts.step > 0.0, "the step size must be positive and finite, got {}", opts.step);
    ensure!(opts.start_time.is_finite() && opts.stop_time.is_finite(), "start and stop time must be finite");
    ensure!(
        opts.stop_time > opts.start_time,
        "the stop time {} must be after the start time {}",
        opts.stop_time,
        opts.start_time
    );
    ensure!(
        fmu.interface() == Interface::CoSimulation,
        "{} was opened for {}: the Co-Simulation run needs it opened for Co-Simulation",
        fmu.path().display(),
        fmu.interface()
    );
    let md = fmu.description().clone();
    let mut inst = fmu.instantiate("agv-simulate").context("cannot instantiate the FMU")?;

    for (name, text) in &opts.params {
        let var = inst.variable(name)?;
        let value = Value::parse_for(var, text)?;
        inst.set(name, &value).with_context(|| format!("cannot set parameter {name}={text}"))?;
    }
    let real_vrs: Vec<u32> = opts
        .input
        .iter()
        .flat_map(|t| t.columns.iter().filter(|c| c.var_type == VarType::Real).map(|c| c.value_reference))
        .collect();
    let mut real_buf = Vec::with_capacity(real_vrs.len());

    inst.setup_experiment(None, opts.start_time, Some(opts.stop_time)).context("fmi2SetupExperiment")?;
    inst.enter_initialization_mode().context("entering initialisation mode")?;
    if let Some(table) = &opts.input {
        apply_inputs(&mut inst, table, opts.start_time, false, &real_vrs, &mut real_buf)?;
    }
    inst.exit_initialization_mode().context("exiting initialisation mode")?;

    let plan = OutputPlan::new(&md);
    let mut reals = vec![0.0; plan.real_vrs.len()];
    let mut ints = vec![0; plan.int_vrs.len()];
    let events = opts.input.as_ref().map(InputTable::events).unwrap_or_default();
    let variable_step = md.co_simulation.as_ref().is_some_and(|c| c.can_handle_variable_communication_step_size);
    let expected_rows = ((opts.stop_time - opts.start_time) / opts.step).ceil().min(1e7) as usize + 1;
    let mut rows = Vec::with_capacity(expected_rows);
    let mut time = opts.start_time;
    rows.push(plan.record(&mut inst, time, &mut reals, &mut ints)?);
    // The communication loop of fmpy's simulateCS: regular points start + k*step, cut
    // short at input events and at the stop time when the FMU accepts variable steps.
    let mut n_steps: u64 = 0;
    loop {
        if time > opts.stop_time || isclose(time, opts.stop_time) {
            break;
        }
        let next_regular = opts.start_time + (n_steps + 1) as f64 * opts.step;
        let mut next = next_regular;
        let next_event = InputTable::next_event(&events, time);
        if variable_step && next > next_event && !isclose(next, next_event) {
            next = next_event;
        }
        if next > opts.stop_time && !isclose(next, opts.stop_time) {
            if variable_step {
                next = opts.stop_time;
            } else {
                log::warn!("the FMU cannot shorten the last step; stopping at t = {time} s");
                break;
            }
        }
        if let Some(table) = &opts.input {
            apply_inputs(&mut inst, table, time, true, &real_vrs, &mut real_buf)?;
        }
        inst.do_step(time, next - time).with_context(|| format!("step from t = {time} s to {next} s"))?;
        time = next;
        rows.push(plan.record(&mut inst, time, &mut reals, &mut ints)?);
        if isclose(time, next_regular) {
            n_steps += 1;
        }
    }
    inst.terminate().context("fmi2Terminate")?;
    Ok(SimulationResult { headers: plan.headers, names: plan.names, rows })
}
