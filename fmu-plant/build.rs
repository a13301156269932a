//! Reads `modelDescription/modelDescription.xml` (hand-written, authoritative) and generates
//! the FMU's variable table into `OUT_DIR`, so that the XML and the binary cannot drift.
//!
//! Generated files:
//! - `vr.rs`: one `pub const <name>: u32 = <valueReference>;` per variable, included by the
//!   crate-root module `agv_plant::vr`;
//! - `variables.rs`: `GUID`, `MODEL_IDENTIFIER`, `MODEL_NAME`, `LOG_CATEGORIES`, the
//!   `VARIABLES: &[VarInfo]` table and `index_of(vr)`, included by `agv_plant::fmi::vars`.
//!
//! The rules and the parser are in `build/model_description.rs`. The build fails with a
//! message naming the line when the XML is malformed or breaks a rule the FMI layer relies
//! on: duplicate names or value references, names that are not Rust identifiers, illegal
//! causality/variability/initial combinations, missing or superfluous start values,
//! undefined units, a missing description, or a ModelStructure that does not list exactly
//! the outputs (Outputs, InitialUnknowns).

use std::env;
use std::fs;
use std::path::PathBuf;

#[path = "build/model_description.rs"]
mod model_description;

fn main() {
    let manifest = PathBuf::from(env::var("CARGO_MANIFEST_DIR").expect("CARGO_MANIFEST_DIR"));
    let xml = manifest.join("..").join("modelDescription").join("modelDescription.xml");
    println!("cargo:rerun-if-changed={}", xml.display());
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=build/model_description.rs");
    let src = fs::read_to_string(&xml)
        .unwrap_or_else(|e| panic!("\n\nmodelDescription.xml: cannot read {}: {e}\n", xml.display()));
    let (vr, table) = model_description::generate_from_str(&src);
    let out = PathBuf::from(env::var("OUT_DIR").expect("OUT_DIR"));
    fs::write(out.join("vr.rs"), vr).expect("write vr.rs");
    fs::write(out.join("variables.rs"), table).expect("write variables.rs");
}
