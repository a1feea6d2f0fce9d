//! Bytes a second the explorer writes to its terminal: the default preset at the default
//! speed (24 steps a second) and `--fps` (4 frames a second), for every heatmap field at
//! 80×24, 120×36 and 200×50, on 256 colours (what `TERM=xterm-256color` gets over SSH),
//! truecolour (`COLORTERM=truecolor`) and 16 colours (`TERM=linux`, written through the
//! explorer's rewriting of the basic colours). The explorer's own session draws the frames
//! on ratatui's crossterm backend into a counter instead of a terminal: the bytes are those
//! a terminal would get, each frame between the synchronized-output marks the explorer
//! writes ([`poromix::explorer::link::Frames`]). A simulated second is four frames of six
//! steps each, so the numbers do not depend on the machine. It prints the median and the
//! largest of the run's seconds (after its first, which draws the whole screen) as a
//! Markdown table, a row per size and field.
//!
//! `cargo bench --bench link` (a filter, e.g. `120x36`, keeps the sizes that contain it).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use poromix::explorer::link::Frames;
use poromix::explorer::sgr::Basic16;
use poromix::explorer::{App, ColorMode, DEFAULT_FPS, Event, Options, Session, Speed, SyncDriver};
use poromix::presets;
use poromix::sim::Field;
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;
use std::cell::Cell;
use std::io::Write;
use std::rc::Rc;

/// Counts what is written.
#[derive(Clone, Default)]
struct Counter(Rc<Cell<u64>>);

impl Write for Counter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.set(self.0.get() + buf.len() as u64);
        Ok(buf.len())
    }
    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

/// The bytes of each simulated second of a whole run at `w`×`h` showing `field` in
/// `colors`.
fn seconds(w: u16, h: u16, field: Field, colors: ColorMode) -> Vec<u64> {
    let preset = presets::builtin(presets::DEFAULT_PRESET).expect("the default preset");
    let app = App::new(
        preset,
        Options {
            colors,
            ..Options::default()
        },
    );
    let speed = Speed::LADDER[Speed::DEFAULT_INDEX];
    let Speed::StepsPerSecond(steps_per_second) = speed else {
        unreachable!("the default speed is a number of steps a second")
    };
    let steps_per_frame = (steps_per_second / f64::from(DEFAULT_FPS)).round() as usize;
    let worker = app.worker(false, speed).expect("valid");
    let count = Counter::default();
    let terminal = Terminal::with_options(
        CrosstermBackend::new(Frames::new(Basic16::new(
            count.clone(),
            colors == ColorMode::Ansi16,
        ))),
        ratatui::TerminalOptions {
            viewport: ratatui::Viewport::Fixed(ratatui::layout::Rect::new(0, 0, w, h)),
        },
    )
    .expect("terminal");
    let mut s = Session::new(terminal, app, SyncDriver::new(worker));
    s.app.screen.size = (w, h);
    s.draw().expect("draw");
    // `h` until the field shows, as a user would.
    while s.app.field != field {
        let key = KeyEvent::new(KeyCode::Char('h'), KeyModifiers::NONE);
        s.handle(Event::Key(key)).expect("draw");
    }
    let mut out = Vec::new();
    let mut frames = 0;
    let mut before = count.0.get();
    while s.driver.worker.is_active() {
        s.driver.advance(steps_per_frame);
        while let Some(ev) = poromix::explorer::Driver::next(&mut s.driver) {
            s.app.update(ev);
        }
        s.draw_if_dirty().expect("draw");
        frames += 1;
        if frames % DEFAULT_FPS == 0 {
            let now = count.0.get();
            out.push(now - before);
            before = now;
        }
    }
    out
}

fn median(mut v: Vec<u64>) -> u64 {
    v.sort_unstable();
    v.get(v.len() / 2).copied().unwrap_or(0)
}

fn main() {
    let filter = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    let modes = [ColorMode::Ansi256, ColorMode::TrueColor, ColorMode::Ansi16];
    println!(
        "| size | field | 256 colours: median | largest | truecolour: median | largest | 16 colours: median | largest |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for (w, h) in [(80, 24), (120, 36), (200, 50)] {
        let size = format!("{w}x{h}");
        if filter.as_ref().is_some_and(|f| !size.contains(f.as_str())) {
            continue;
        }
        for field in Field::ALL {
            let mut row = format!("| {w}×{h} | {} |", field.label());
            for colors in modes {
                let secs = seconds(w, h, field, colors);
                let largest = secs.iter().skip(1).copied().max().unwrap_or(0);
                let med = median(secs.into_iter().skip(1).collect());
                let kb = |b: u64| b as f64 / 1000.0;
                row.push_str(&format!(" {:.1} kB/s | {:.1} kB/s |", kb(med), kb(largest)));
            }
            println!("{row}");
        }
    }
}
