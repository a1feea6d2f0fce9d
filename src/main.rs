use poromix::presets::{self, DEFAULT_PRESET};

/// Opens the explorer on the preset named by the first argument (a builtin name or a
/// TOML path), or on the default preset.
fn main() {
    let name = std::env::args().nth(1);
    let preset = match presets::load(name.as_deref().unwrap_or(DEFAULT_PRESET)) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("poromix: {e}");
            std::process::exit(2);
        }
    };
    if let Err(e) = poromix::explorer::run(preset) {
        eprintln!("poromix: {e}");
        std::process::exit(1);
    }
}
