//! Prints every physical parameter with its default value (round-trip precision), the
//! table the model description's start values must equal.
fn main() {
    let p = agv_plant::params::Params::default();
    for n in agv_plant::params::Params::NAMES {
        println!("{n} {:?}", p.get(n).unwrap());
    }
}
