//! Compiles the C logger trampoline of the FMU importer (`csrc/fmi2_logger.c`): the FMI
//! logger callback is C-variadic, which stable Rust cannot define.

fn main() {
    println!("cargo:rerun-if-changed=csrc/fmi2_logger.c");
    cc::Build::new().file("csrc/fmi2_logger.c").warnings(true).extra_warnings(true).compile("agv_fmi2_logger");
}
