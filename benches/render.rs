//! One frame of the explorer at 200×50, from a run with a month of history (and one with a
//! compared run beside it), and its
//! pictures: the screen as SVG and as PNG (`snapshot --out`, the `x` key).

use criterion::{Criterion, criterion_group, criterion_main};
use poromix::explorer::picture::{self, Format};
use poromix::explorer::{App, ColorMode, Options, Session, Speed, SyncDriver, Theme};
use poromix::presets;
use ratatui::Terminal;
use ratatui::backend::TestBackend;

fn session(colors: ColorMode) -> Session<TestBackend, SyncDriver> {
    session_of(colors, None)
}

/// With `compare`, that run beside (two heatmaps, both runs in the strips).
fn session_of(colors: ColorMode, compare: Option<&str>) -> Session<TestBackend, SyncDriver> {
    let mut preset = presets::builtin("static-ic1-kg1-csat").expect("builtin");
    preset.params.domain.elements = 50;
    let compare = compare.map(|name| {
        let mut p = presets::builtin(name).expect("builtin");
        p.params.domain.elements = 50;
        p
    });
    let app = App::new(
        preset,
        Options {
            colors,
            compare,
            ..Options::default()
        },
    );
    let worker = app.worker(false, Speed::Max).expect("valid");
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
    let mut s = session_of(ColorMode::TrueColor, Some("perfused-ic1-kg1-csat"));
    assert!(
        s.app
            .compare
            .as_ref()
            .is_some_and(|o| o.history.rows.len() > 700)
    );
    c.bench_function("frame_200x50_compare", |b| {
        b.iter(|| s.draw().expect("draw"))
    });
}

/// The screen at 120×36 (snapshot's default) and 200×50 as SVG and as PNG (which
/// rasterises that SVG: its time includes the SVG's).
fn pictures(c: &mut Criterion) {
    let s = session(ColorMode::TrueColor);
    let mut group = c.benchmark_group("picture");
    group.sample_size(10);
    for (w, h) in [(120, 36), (200, 50)] {
        let buf = picture::render(&s.app, w, h);
        for (name, format) in [("svg", Format::Svg), ("png", Format::Png)] {
            group.bench_function(format!("{name}_{w}x{h}"), |b| {
                b.iter(|| picture::encode(&buf, Theme::Dark, format).expect("encodes"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, render, pictures);
criterion_main!(benches);
