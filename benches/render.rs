//! One frame of the explorer at 200×50, from a run with a month of history.

use criterion::{Criterion, criterion_group, criterion_main};
use poromix::explorer::{App, ColorMode, Options, Session, Speed, SyncDriver, Worker};
use poromix::presets;
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn session(colors: ColorMode) -> Session<TestBackend, SyncDriver> {
    let mut preset = presets::builtin("static-ic1-kg1-csat").expect("builtin");
    preset.params.domain.elements = 50;
    let worker = Worker::new(preset.params.clone(), false, Speed::Max).expect("valid");
    let app = App::new(
        preset,
        Options {
            colors,
            ..Options::default()
        },
    );
    let mut s = Session::new(
        Terminal::new(TestBackend::new(200, 50)).expect("terminal"),
        app,
        SyncDriver::new(worker),
    );
    s.run().expect("session");
    s.driver.advance(720);
    s.run().expect("session");
    assert!(s.app.history.rows.len() > 700);
    s
}

fn render(c: &mut Criterion) {
    for (name, colors) in [
        ("frame_200x50_truecolor", ColorMode::TrueColor),
        ("frame_200x50_no_color", ColorMode::NoColor),
    ] {
        let mut s = session(colors);
        c.bench_function(name, |b| b.iter(|| s.draw().expect("draw")));
    }
}

criterion_group!(benches, render);
criterion_main!(benches);
