use poromix::Simulation;
use poromix::presets::{self, DEFAULT_PRESET};

fn main() {
    let preset = match presets::load(DEFAULT_PRESET) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("poromix: {e}");
            std::process::exit(2);
        }
    };
    let mut sim = match Simulation::new(preset.params) {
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
    println!(
        "{}: t = {:.2} days, probe {:?}",
        preset.name,
        sim.time_days(),
        sim.probe()
    );
}
