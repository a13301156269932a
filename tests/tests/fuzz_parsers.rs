//! Property-based fuzzing of the parsers of outside input (issue 23 item 4): the importer's
//! `modelDescription.xml` parser (and the Model Exchange structure reader), the input CSV of
//! `agv fmu simulate`, and scenario TOML with its checks.
//!
//! Each target mutates real inputs (the plant's model description, a third-party-style one,
//! the built-in scenarios, a valid input CSV) with byte edits and format-aware edits (an
//! attribute or TOML value replaced by an awkward one: NaN, infinities, huge, negative,
//! empty, wrong type), or builds inputs from pieces. The property: the parser returns
//! (never panics, never hangs), and what it accepts satisfies the invariants its users rely
//! on. The number of cases is `FUZZ_CASES` (the test harness reads it; `scripts/fuzz-long.sh`
//! sets it), else a CI-sized default.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};

use agv::fmu::description::{check_model_identifier, ModelDescription};
use agv::fmu::input::InputTable;
use agv::fmu::me::MeStructure;
use agv::scenario::Scenario;
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

/// Cases per target: `FUZZ_CASES` or `default`.
fn config(default: u32) -> Config {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default);
    Config { cases, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..Config::default() }
}

const PLANT_XML: &str = include_str!("../../modelDescription/modelDescription.xml");

/// Cases run and inputs accepted, printed at the end of a target (the mutations must leave
/// some inputs valid, or the invariants are never exercised).
struct Tally {
    name: &'static str,
    run: AtomicUsize,
    accepted: AtomicUsize,
    started: std::time::Instant,
}

impl Tally {
    fn new(name: &'static str) -> Self {
        Self { name, run: AtomicUsize::new(0), accepted: AtomicUsize::new(0), started: std::time::Instant::now() }
    }

    fn count(&self, accepted: bool) {
        self.run.fetch_add(1, Relaxed);
        if accepted {
            self.accepted.fetch_add(1, Relaxed);
        }
    }

    /// Print the tally and check that both outcomes occurred.
    fn finish(&self) {
        let (run, ok) = (self.run.load(Relaxed), self.accepted.load(Relaxed));
        println!("{}: {run} cases, {ok} accepted, {:.1} s", self.name, self.started.elapsed().as_secs_f64());
        assert!(ok > 0 && ok < run, "{}: the mutations should give both accepted and refused inputs", self.name);
    }
}

/// A small third-party-style description (both interfaces, types, units, enumerations).
const SMALL_XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}" numberOfEventIndicators="1">
  <ModelExchange modelIdentifier="m" completedIntegratorStepNotNeeded="true"/>
  <CoSimulation modelIdentifier="m" canHandleVariableCommunicationStepSize="true"/>
  <UnitDefinitions><Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit></UnitDefinitions>
  <TypeDefinitions><SimpleType name="Mode"><Enumeration><Item name="a" value="1"/><Item name="b" value="2"/></Enumeration></SimpleType>
    <SimpleType name="Angle"><Real unit="rad" displayUnit="deg" min="-1" max="1"/></SimpleType></TypeDefinitions>
  <DefaultExperiment startTime="0" stopTime="1" stepSize="0.01" tolerance="1e-6"/>
  <ModelVariables>
    <ScalarVariable name="x" valueReference="0" causality="output" initial="exact"><Real start="1"/></ScalarVariable>
    <ScalarVariable name="der(x)" valueReference="1"><Real derivative="1"/></ScalarVariable>
    <ScalarVariable name="u" valueReference="2" causality="input"><Real declaredType="Angle" start="0"/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="3" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
    <ScalarVariable name="on" valueReference="4" causality="input"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="n" valueReference="5" causality="input"><Integer start="0" min="0" max="9"/></ScalarVariable>
    <ScalarVariable name="s" valueReference="6" causality="parameter" variability="fixed"><String start="x"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs><Derivatives><Unknown index="2"/></Derivatives></ModelStructure>
</fmiModelDescription>
"#;

/// Awkward values for attributes, cells and TOML values.
const AWKWARD: &[&str] = &[
    "",
    " ",
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "NaN",
    "nan",
    "inf",
    "-inf",
    "+inf",
    "infinity",
    "1e309",
    "-1e309",
    "1e-320",
    "4294967295",
    "4294967296",
    "2147483647",
    "2147483648",
    "-2147483649",
    "9999999999999999999999",
    "0x10",
    "1,5",
    "true",
    "false",
    "1.5.5",
    "\u{0}",
    "\u{feff}",
    "\u{e9}",
    "&amp;",
    "&#0;",
    "&bogus;",
    "<",
    ">",
    "\"",
    "'",
    "]]>",
    "a b",
    "../x",
    "9lives",
    "x\ny",
    "\"quoted\"",
    "[]",
    "[1, 2]",
    "{}",
    "[[0.0, 0.0], [1.0]]",
    "1e300",
    "-1e300",
];

/// Fragments inserted by byte-level edits.
const FRAGMENTS: &[&str] = &[
    "<",
    ">",
    "/>",
    "</",
    "=",
    "\"",
    "&",
    "<!--",
    "-->",
    "<![CDATA[",
    "]]>",
    "<?xml version=\"1.0\"?>",
    "<ScalarVariable name=\"v\" valueReference=\"7\">",
    "</ScalarVariable>",
    "<Real/>",
    "<Unknown index=\"99\"/>",
    "<ModelExchange/>",
    "<CoSimulation modelIdentifier=\"x\"/>",
    "\n",
    "\r\n",
    "\t",
    "\u{0}",
    "\u{feff}",
    "[",
    "]",
    "[[",
    "]]",
    "{",
    "}",
    "#",
    ",",
    "\"\"\"",
    "'''",
    " = ",
    "nan",
    "inf",
    "-",
    ".",
    "e",
    "1e999",
];

/// One edit of a text.
#[derive(Debug, Clone)]
enum Edit {
    /// Remove `len` bytes at `at` (positions are taken modulo the length).
    Delete { at: usize, len: usize },
    /// Insert a fragment.
    Insert { at: usize, fragment: usize },
    /// Insert random bytes.
    Bytes { at: usize, bytes: Vec<u8> },
    /// Copy `len` bytes from `from` to `at`.
    Duplicate { from: usize, len: usize, at: usize },
    /// Cut the text at `at`.
    Truncate { at: usize },
    /// Replace the value of the `nth` attribute (`="..."`) or TOML assignment (`= ...`) by an
    /// awkward one.
    Value { nth: usize, value: usize },
    /// Remove or repeat the `nth` line.
    Line { nth: usize, repeat: bool },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..64).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), 0..FRAGMENTS.len()).prop_map(|(at, fragment)| Edit::Insert { at, fragment }),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..8)).prop_map(|(at, bytes)| Edit::Bytes { at, bytes }),
        (any::<usize>(), 1usize..200, any::<usize>()).prop_map(|(from, len, at)| Edit::Duplicate { from, len, at }),
        any::<usize>().prop_map(|at| Edit::Truncate { at }),
        (any::<usize>(), 0..AWKWARD.len()).prop_map(|(nth, value)| Edit::Value { nth, value }),
        (any::<usize>(), any::<bool>()).prop_map(|(nth, repeat)| Edit::Line { nth, repeat }),
    ]
}

/// Start of every value: `="` in XML, `= ` in TOML (byte offsets just after the marker).
fn value_starts(t: &[u8]) -> Vec<(usize, u8)> {
    let mut v = Vec::new();
    for i in 0..t.len().saturating_sub(1) {
        if t[i] == b'=' && t[i + 1] == b'"' {
            v.push((i + 2, b'"'));
        } else if t[i] == b'=' && t[i + 1] == b' ' {
            v.push((i + 2, b'\n'));
        }
    }
    v
}

fn apply(text: &str, edits: &[Edit]) -> Vec<u8> {
    let mut t = text.as_bytes().to_vec();
    for e in edits {
        let n = t.len().max(1);
        match e {
            Edit::Delete { at, len } => {
                let a = at % n;
                let b = (a + len).min(t.len());
                t.drain(a.min(t.len())..b);
            }
            Edit::Insert { at, fragment } => {
                let a = (at % n).min(t.len());
                t.splice(a..a, FRAGMENTS[*fragment].bytes());
            }
            Edit::Bytes { at, bytes } => {
                let a = (at % n).min(t.len());
                t.splice(a..a, bytes.iter().copied());
            }
            Edit::Duplicate { from, len, at } => {
                let a = (from % n).min(t.len());
                let piece: Vec<u8> = t[a..(a + len).min(t.len())].to_vec();
                let at = (at % n).min(t.len());
                t.splice(at..at, piece);
            }
            Edit::Truncate { at } => t.truncate(at % n),
            Edit::Value { nth, value } => {
                let starts = value_starts(&t);
                if starts.is_empty() {
                    continue;
                }
                let (s, close) = starts[nth % starts.len()];
                let end = t[s..].iter().position(|&c| c == close).map_or(t.len(), |p| s + p);
                t.splice(s..end, AWKWARD[*value].bytes());
            }
            Edit::Line { nth, repeat } => {
                let lines: Vec<Vec<u8>> = t.split(|&c| c == b'\n').map(<[u8]>::to_vec).collect();
                let k = nth % lines.len();
                let mut out: Vec<Vec<u8>> = Vec::with_capacity(lines.len() + 1);
                for (i, l) in lines.into_iter().enumerate() {
                    if i == k && *repeat {
                        out.push(l.clone());
                    }
                    if i != k || *repeat {
                        out.push(l);
                    }
                }
                t = out.join(&b'\n');
            }
        }
    }
    t
}

/// What every accepted model description guarantees its users.
fn check_description(md: &ModelDescription) {
    assert_eq!(md.fmi_version.trim(), "2.0");
    assert!(!md.interfaces().is_empty(), "an accepted description declares an interface");
    for i in md.interfaces() {
        let id = md.model_identifier(i).unwrap();
        assert!(check_model_identifier(id).is_ok(), "accepted modelIdentifier {id:?}");
    }
    for (i, v) in md.variables.iter().enumerate() {
        assert_eq!(md.variable_index(&v.name), Some(i), "lookup by name of {:?}", v.name);
        if let (Some(lo), Some(hi)) = (v.min, v.max) {
            assert!(lo <= hi, "{:?}: min {lo} > max {hi}", v.name);
        }
    }
    for &o in &md.structure_outputs {
        assert!(o < md.variables.len(), "output index {o} of {}", md.variables.len());
    }
    for u in &md.units {
        for d in &u.display_units {
            assert!(d.factor.is_finite() && d.factor != 0.0, "display unit {:?} factor {}", d.name, d.factor);
        }
    }
    // The JSON of `agv fmu info --json` and the text of `agv fmu info` render.
    serde_json::to_string(md).unwrap();
    agv::cli::fmu::render_info(md);
}

fn run_description(bytes: &[u8]) -> bool {
    let text = String::from_utf8_lossy(bytes);
    let md = ModelDescription::parse(&text);
    if let Ok(md) = &md {
        check_description(md);
    }
    if let Ok(Some(me)) = MeStructure::from_xml(&text) {
        agv::cli::fmu::render_model_exchange(&me);
    }
    md.is_ok()
}

#[test]
fn fuzz_model_description() {
    let seeds = [PLANT_XML, SMALL_XML];
    let tally = Tally::new("model description");
    proptest!(config(2000), |(seed in 0..seeds.len(), edits in prop::collection::vec(edit(), 1..6))| {
        let bytes = apply(seeds[seed], &edits);
        let r = catch_unwind(AssertUnwindSafe(|| run_description(&bytes)));
        prop_assert!(r.is_ok(), "panic on {:?}", String::from_utf8_lossy(&bytes));
        tally.count(r.unwrap());
    });
    tally.finish();
}

/// A valid input CSV for SMALL_XML's inputs (u in rad with the display unit deg, n, on).
fn csv_seed() -> String {
    let mut s = String::from("time [s],u [deg],n,on\n");
    for k in 0..20 {
        s += &format!("{},{},{},{}\n", 0.1 * k as f64, k as f64 - 10.0, k % 10, k % 2);
    }
    s
}

#[test]
fn fuzz_input_csv() {
    let md = ModelDescription::parse(SMALL_XML).unwrap();
    let plant = ModelDescription::parse(PLANT_XML).unwrap();
    let plant_csv =
        "time,steering_angle [deg],throttle,brake,drive_torque\n0,0,1,0,0\n1,2,1,0,0\n1,2,0,1,0\n2,0,0,1,0\n";
    let seeds = [csv_seed(), plant_csv.to_owned()];
    let tally = Tally::new("input CSV");
    proptest!(config(5000), |(seed in 0..2usize, edits in prop::collection::vec(edit(), 0..6), probes in prop::collection::vec(any::<f64>(), 1..8))| {
        let bytes = apply(&seeds[seed], &edits);
        let desc = if seed == 0 { &md } else { &plant };
        let r = catch_unwind(AssertUnwindSafe(|| {
            let table = InputTable::from_reader(bytes.as_slice(), desc);
            let accepted = table.is_ok();
            if let Ok(table) = table {
                assert!(!table.times.is_empty());
                assert!(table.times.iter().all(|t| t.is_finite()));
                assert!(table.times.windows(2).all(|w| w[0] <= w[1]), "times do not decrease");
                let events = table.events();
                assert!(events.windows(2).all(|w| w[0] < w[1]), "events strictly increase");
                for c in 0..table.columns.len() {
                    assert_eq!(table.columns[c].values.len(), table.times.len());
                    for &t in &probes {
                        let t = if t.is_finite() { t } else { 0.0 };
                        for after in [false, true] {
                            let v = table.value(c, t, after);
                            assert!(v.is_finite(), "value {v} of column {c} at t = {t}");
                        }
                    }
                }
                for &t in &probes {
                    let next = InputTable::next_event(&events, t);
                    assert!(next > t, "next event {next} after {t}");
                }
            }
            accepted
        }));
        prop_assert!(r.is_ok(), "panic on {:?}", String::from_utf8_lossy(&bytes));
        tally.count(r.unwrap());
    });
    tally.finish();
}

#[test]
fn fuzz_scenario_toml() {
    let seeds: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../controller/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .map(|p| std::fs::read_to_string(p).unwrap())
        .collect();
    assert!(seeds.len() >= 10, "the built-in scenarios are the seeds");
    let tally = Tally::new("scenario TOML");
    proptest!(config(3000), |(seed in 0..seeds.len(), edits in prop::collection::vec(edit(), 1..6))| {
        let bytes = apply(&seeds[seed], &edits);
        let text = String::from_utf8_lossy(&bytes);
        let r = catch_unwind(AssertUnwindSafe(|| {
            let parsed = Scenario::from_toml(&text, "fuzz");
            let accepted = parsed.is_ok();
            if let Ok(s) = parsed {
                let pose = s.start_pose();
                assert!(pose.x.is_finite() && pose.y.is_finite() && pose.psi.is_finite(), "{pose:?}");
                for poly in s.obstacle_polygons() {
                    assert!(poly.len() >= 3, "an obstacle polygon has {} vertices", poly.len());
                    assert!(poly.iter().all(|p| p.x.is_finite() && p.y.is_finite()));
                }
                let _ = (s.field(), s.lidar_config(), s.perception_params(), s.intended_controller());
            }
            accepted
        }));
        prop_assert!(r.is_ok(), "panic on {:?}", text);
        tally.count(r.unwrap());
    });
    tally.finish();
}
