//! Property-based fuzzing of the importer's FMU archive handling (issue 23 item 4): zip
//! archives built from awkward entries (path traversal, absolute and odd names, directories
//! clashing with files, symlinks, duplicates, sizes over the limit), then corrupted byte by
//! byte, fed to the extraction, to `Fmu::read_model_description` and to `Fmu::open_for`.
//!
//! Properties: no panic; nothing is ever written outside the extraction directory (a
//! sentinel directory around it stays empty); an accepted archive extracts only inside its
//! directory and within the size limit; the directory is gone after an error and after the
//! extracted FMU is dropped. Case count: `FUZZ_CASES`, else a CI-sized default.

use std::io::Write as _;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use agv::fmu::archive::{extract_with, ExtractLimits};
use agv::fmu::{Fmu, Interface};
use proptest::prelude::*;
use proptest::test_runner::{Config, FileFailurePersistence};

fn config(default: u32) -> Config {
    let cases = std::env::var("FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(default);
    Config { cases, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..Config::default() }
}

const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="m" guid="{g}">
  <ModelExchange modelIdentifier="m"/>
  <CoSimulation modelIdentifier="m"/>
  <ModelVariables><ScalarVariable name="x" valueReference="0" causality="output"><Real/></ScalarVariable></ModelVariables>
  <ModelStructure><Outputs><Unknown index="1"/></Outputs></ModelStructure>
</fmiModelDescription>
"#;

/// Entry names: the regular ones of an FMU and every kind of hostile or odd one. `{abs}`
/// is replaced by an absolute path into the sentinel directory.
const NAMES: &[&str] = &[
    "modelDescription.xml",
    "binaries/linux64/m.so",
    "resources/data.txt",
    "documentation/index.html",
    "../escape.txt",
    "resources/../../escape.txt",
    "{abs}/absolute.txt",
    "resources/",
    "resources",
    "binaries/linux64/",
    "a//b",
    "./modelDescription.xml",
    "x\\..\\..\\escape.txt",
    "C:/escape.txt",
    ".",
    "..",
    "\u{e9}t\u{e9}.txt",
    "deep/deep/deep/deep/deep/deep/deep/deep/deep/deep/deep/deep/f",
    "a name with spaces",
    "modelDescription.xml/inner",
];

#[derive(Debug, Clone)]
enum Kind {
    File {
        content: Vec<u8>,
        deflate: bool,
    },
    Dir,
    Symlink,
    /// The model description (or a cut of it).
    Xml {
        cut: usize,
    },
}

#[derive(Debug, Clone)]
struct Entry {
    name: usize,
    kind: Kind,
}

fn entry() -> impl Strategy<Value = Entry> {
    let kind = prop_oneof![
        (prop::collection::vec(any::<u8>(), 0..600), any::<bool>())
            .prop_map(|(content, deflate)| Kind::File { content, deflate }),
        Just(Kind::Dir),
        Just(Kind::Symlink),
        (0usize..600).prop_map(|cut| Kind::Xml { cut }),
    ];
    (0..NAMES.len(), kind).prop_map(|(name, kind)| Entry { name, kind })
}

/// Build the archive; entries the zip writer itself refuses are skipped.
fn build(entries: &[Entry], abs: &Path) -> Vec<u8> {
    let mut w = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
    for e in entries {
        let name = NAMES[e.name].replace("{abs}", &abs.to_string_lossy());
        let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
        let _ = match &e.kind {
            Kind::File { content, deflate } => {
                let o = if *deflate { stored.compression_method(zip::CompressionMethod::Deflated) } else { stored };
                w.start_file(name, o).map(|_| w.write_all(content).unwrap())
            }
            Kind::Dir => w.add_directory(name, stored),
            Kind::Symlink => w.add_symlink(name, "/etc/passwd", stored),
            Kind::Xml { cut } => {
                let text = if *cut >= XML.len() { XML } else { &XML[..*cut] };
                w.start_file(name, stored).map(|_| w.write_all(text.as_bytes()).unwrap())
            }
        };
    }
    w.finish().map(|c| c.into_inner()).unwrap_or_default()
}

/// Every file and directory under `dir`, relative.
fn listing(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            out.push(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned());
            if e.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Run one archive through the importer and check the properties. Returns whether the
/// extraction accepted it.
fn run(entries: &[Entry], flips: &[(usize, u8)], truncate: Option<usize>, limit: u64) -> bool {
    let root = tempfile::tempdir().unwrap();
    let (parent, sentinel) = (root.path().join("parent"), root.path().join("sentinel"));
    std::fs::create_dir_all(&parent).unwrap();
    std::fs::create_dir_all(&sentinel).unwrap();
    let mut bytes = build(entries, &sentinel);
    for &(at, x) in flips {
        if !bytes.is_empty() {
            let n = bytes.len();
            bytes[at % n] ^= x;
        }
    }
    if let Some(t) = truncate {
        bytes.truncate(t % (bytes.len() + 1));
    }
    let fmu = root.path().join("case.fmu");
    std::fs::write(&fmu, &bytes).unwrap();

    let accepted = match extract_with(&fmu, Some(&parent), ExtractLimits { max_uncompressed: limit }) {
        Ok(x) => {
            assert!(x.path().starts_with(&parent), "{} outside {}", x.path().display(), parent.display());
            let inside = listing(x.path());
            let size: u64 = inside
                .iter()
                .filter_map(|f| std::fs::symlink_metadata(x.path().join(f)).ok())
                .inspect(|m| assert!(!m.file_type().is_symlink(), "a symlink was extracted"))
                .filter(|m| m.is_file())
                .map(|m| m.len())
                .sum();
            assert!(size <= limit, "{size} bytes extracted over the limit {limit}");
            drop(x);
            true
        }
        Err(e) => {
            assert!(!e.to_string().is_empty());
            false
        }
    };
    assert!(listing(&parent).is_empty(), "left behind: {:?}", listing(&parent));
    // The full open paths (system temporary directory): errors, never panics.
    let _ = Fmu::read_model_description(&fmu);
    for i in [Interface::CoSimulation, Interface::ModelExchange] {
        if let Ok(f) = Fmu::open_for(&fmu, i) {
            // Only a real library loads, and the archive holds none: loading garbage must fail.
            panic!("a library of random bytes loaded: {}", f.library().path().display());
        }
    }
    assert!(listing(&sentinel).is_empty(), "written outside the FMU: {:?}", listing(&sentinel));
    let top: Vec<String> = listing(root.path()).into_iter().filter(|p| !p.contains('/')).collect();
    assert_eq!(top, ["case.fmu", "parent", "sentinel"], "written next to the extraction directory");
    accepted
}

#[test]
fn fuzz_fmu_archives() {
    let (runs, accepted) = (std::cell::Cell::new(0usize), std::cell::Cell::new(0usize));
    let started = std::time::Instant::now();
    proptest!(config(300), |(
        entries in prop::collection::vec(entry(), 0..8),
        flips in prop::collection::vec((any::<usize>(), 1u8..=255), 0..3),
        truncate in prop::option::weighted(0.1, any::<usize>()),
        limit in prop_oneof![Just(u64::MAX), 0u64..2000],
    )| {
        let r = catch_unwind(AssertUnwindSafe(|| run(&entries, &flips, truncate, limit)));
        prop_assert!(r.is_ok(), "panic on {entries:?} {flips:?} {truncate:?} {limit}");
        runs.set(runs.get() + 1);
        accepted.set(accepted.get() + usize::from(r.unwrap()));
    });
    let (runs, accepted) = (runs.get(), accepted.get());
    println!("FMU archives: {runs} cases, {accepted} extracted, {:.1} s", started.elapsed().as_secs_f64());
    assert!(accepted > 0 && accepted < runs, "both outcomes occur");
}
