use poromix::{Params, Simulation};

fn main() {
    let params = Params::default();
    let mut sim = match Simulation::new(params) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("poromix: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = sim.run_to_end() {
        eprintln!("poromix: {e}");
        std::process::exit(1);
    }
    let p = sim.probe();
    println!("t = {:.2} d, probe {:?}", sim.time_days(), p);
}
