//! Scripted explorer sessions against ratatui's `TestBackend`, with the worker stepped in
//! the test thread: deterministic, no clocks. Text and colours are both snapshotted: the
//! layouts from a fixed fixture run with no worker (at the end of this file), unmasked;
//! a few end-to-end screens from the engine, unmasked too (they change when the engine's
//! numbers do).

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use poromix::explorer::app::RunState;
use poromix::explorer::history::History;
use poromix::explorer::theme::{ANISOTROPIC_RGB, HALF_SHARE_RGB, ISOTROPIC_RGB, share_rgb};
use poromix::explorer::{
    App, ColorMode, Command, Driver, Event, Options, Session, SimCommand, SimEvent, Speed,
    SyncDriver, Waited, Worker,
};
use poromix::model::params::{Kinematics, SwitchTiming};
use poromix::presets::{self, Preset};
use poromix::sim::Field;
use poromix::sim::{Probe, Snapshot};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

type S = Session<TestBackend, SyncDriver>;

/// A builtin preset on a small mesh, so that tests are quick.
fn small(name: &str) -> Preset {
    let mut p = presets::builtin(name).expect("builtin preset");
    p.params.domain.elements = 20;
    p
}

fn small_presets() -> Vec<Preset> {
    presets::BUILTIN.iter().map(|(n, _)| small(n)).collect()
}

fn session_with(preset: Preset, w: u16, h: u16, colors: ColorMode, out_dir: PathBuf) -> S {
    let worker = Worker::new(
        preset.params.clone(),
        false,
        Speed::LADDER[Speed::DEFAULT_INDEX],
    )
    .expect("valid parameters");
    let app = App::new(
        preset,
        Options {
            colors,
            out_dir,
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let mut s = Session::new(
        Terminal::new(TestBackend::new(w, h)).expect("test terminal"),
        app,
        SyncDriver::new(worker),
    );
    s.run().expect("session");
    s
}

fn session(w: u16, h: u16, colors: ColorMode) -> S {
    session_with(
        small(presets::DEFAULT_PRESET),
        w,
        h,
        colors,
        PathBuf::from("out"),
    )
}

/// A session of `app` on a `w` × `h` screen, running, with the worker the app starts with.
fn running(app: App, w: u16, h: u16) -> S {
    let worker = app
        .worker(false, Speed::LADDER[Speed::DEFAULT_INDEX])
        .unwrap();
    let mut s = Session::new(
        Terminal::new(TestBackend::new(w, h)).unwrap(),
        app,
        SyncDriver::new(worker),
    );
    s.run().unwrap();
    s
}

/// In the parameter panel just opened (on its first row), ↓ to the row of `key`.
fn select_knob(s: &mut S, key: &str) {
    let row = poromix::explorer::knobs::KNOBS
        .iter()
        .position(|k| k.key.name() == key)
        .unwrap();
    for _ in 0..row {
        press(s, KeyCode::Down);
    }
}

fn press(s: &mut S, code: KeyCode) {
    s.handle(Event::Key(KeyEvent::new(code, KeyModifiers::NONE)))
        .expect("draw");
}

fn key(s: &mut S, c: char) {
    press(s, KeyCode::Char(c));
}

/// Lets the worker take `n` steps and the app see them.
fn advance(s: &mut S, n: usize) {
    s.driver.advance(n);
    while let Some(ev) = s.driver.next() {
        s.handle(ev).expect("draw");
    }
}

fn resize(s: &mut S, w: u16, h: u16) {
    s.terminal.backend_mut().resize(w, h);
    s.handle(Event::Resize(w, h)).expect("draw");
}

fn buffer(s: &S) -> &Buffer {
    s.terminal.backend().buffer()
}

/// The characters of the screen, one line per row.
fn text(buf: &Buffer) -> String {
    poromix::explorer::picture::to_text(buf)
}

fn color(c: Color) -> String {
    match c {
        Color::Reset => "-".into(),
        Color::Rgb(r, g, b) => format!("#{r:02x}{g:02x}{b:02x}"),
        Color::Indexed(i) => format!("@{i}"),
        other => format!("{other:?}"),
    }
}

/// The colours of the rectangle (x0, y0, w, h): a letter per distinct (fg, bg, modifier)
/// and the legend of the letters ('.' is the default style).
fn styles(buf: &Buffer, x0: u16, y0: u16, w: u16, h: u16) -> String {
    let mut keys: BTreeMap<String, char> = BTreeMap::new();
    let mut grid = String::new();
    let letters: Vec<char> = ('a'..='z')
        .chain('A'..='Z')
        .chain('0'..='9')
        .chain('Ā'..='ſ')
        .chain('Ɓ'..='ɏ')
        .collect();
    for y in y0..(y0 + h).min(buf.area.height) {
        for x in x0..(x0 + w).min(buf.area.width) {
            let c = &buf[(x, y)];
            let k = format!("fg {} bg {} {:?}", color(c.fg), color(c.bg), c.modifier);
            let ch = if k == "fg - bg - Modifier(0x0)" {
                '.'
            } else {
                let n = keys.len();
                *keys
                    .entry(k)
                    .or_insert_with(|| letters.get(n).copied().unwrap_or('?'))
            };
            grid.push(ch);
        }
        grid.push('\n');
    }
    let mut legend: Vec<(char, String)> = keys.into_iter().map(|(k, c)| (c, k)).collect();
    legend.sort();
    let mut out = grid;
    for (c, k) in legend {
        let _ = writeln!(out, "{c}: {k}");
    }
    out
}

/// Text and colours of the whole screen.
fn screen(s: &S) -> String {
    let b = buffer(s);
    format!(
        "{}\n{}",
        text(b),
        styles(b, 0, 0, b.area.width, b.area.height)
    )
}

/// The row and column of the first occurrence of `needle` on screen.
fn find(buf: &Buffer, needle: &str) -> Option<(u16, u16)> {
    text(buf).lines().enumerate().find_map(|(y, l)| {
        l.find(needle)
            .map(|i| (l[..i].chars().count() as u16, y as u16))
    })
}

fn step(s: &S) -> u64 {
    s.app.latest.as_ref().map_or(0, |x| x.step)
}

#[test]
fn start_80x24() {
    let s = session(80, 24, ColorMode::TrueColor);
    assert_eq!(step(&s), 0);
    assert_eq!(s.app.state_label(), "running");
}

#[test]
fn run_pause_step() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 36);
    assert_eq!(step(&s), 36);
    insta::assert_snapshot!("running_36_steps", screen(&s));
    key(&mut s, ' ');
    assert_eq!(s.app.state_label(), "paused");
    advance(&mut s, 10);
    assert_eq!(step(&s), 36, "a paused worker does not advance");
    key(&mut s, 'n');
    assert_eq!(step(&s), 37);
    insta::assert_snapshot!("paused_after_one_step", text(buffer(&s)));
    key(&mut s, ' ');
    advance(&mut s, 3);
    assert_eq!(step(&s), 40);
    // `n` while running pauses first.
    key(&mut s, 'n');
    assert_eq!(step(&s), 41);
    assert!(s.app.paused);
}

#[test]
fn redraws_only_when_something_changed() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    let frames = s.frames;
    key(&mut s, 'z'); // no such key
    assert_eq!(s.frames, frames);
    advance(&mut s, 5);
    assert_eq!(s.frames, frames + 1, "one batch of steps, one frame");
}

#[test]
fn reset_and_speed() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 12);
    key(&mut s, '+');
    key(&mut s, '+');
    assert_eq!(s.app.speed(), Speed::LADDER[Speed::DEFAULT_INDEX + 2]);
    assert_eq!(s.driver.worker.speed(), s.app.speed());
    for _ in 0..20 {
        key(&mut s, '+');
    }
    assert_eq!(s.app.speed(), Speed::Max);
    key(&mut s, '-');
    key(&mut s, 'r');
    assert_eq!(step(&s), 0);
    assert_eq!(s.app.history.rows.len(), 1);
    assert_eq!(s.driver.worker.recorder().probe_rows(), 1);
}

#[test]
fn switch_preset() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 10);
    key(&mut s, ']');
    assert_eq!(s.app.preset.name, "static-ic1-kg2-cthr");
    assert_eq!(step(&s), 0);
    advance(&mut s, 5);
    key(&mut s, '[');
    key(&mut s, '[');
    assert_eq!(s.app.preset.name, "static-ic1-kg1-cthr");
    key(&mut s, 'p');
    for _ in 0..3 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.preset.name, "static-ic2-kg1-csat");
    assert_eq!(s.driver.worker.epoch(), s.app.control.epoch);
    // Esc closes the picker without loading.
    key(&mut s, 'p');
    press(&mut s, KeyCode::Down);
    press(&mut s, KeyCode::Esc);
    assert_eq!(s.app.preset.name, "static-ic2-kg1-csat");
    assert!(!s.app.should_quit());
}

#[test]
fn cycle_heatmap_fields() {
    let mut s = session(100, 30, ColorMode::TrueColor);
    advance(&mut s, 480); // 20 days: the anisotropic region of Fig. 3 right appears
    find(buffer(&s), "anisotropic share (1 − ξ) · h").expect("heatmap title");
    let names = [
        "r/r̄(x, t)",
        "p(x, t)",
        "c(x, t)",
        "φ_n(x, t)",
        "φ_v(x, t)",
        "φ_q(x, t)",
        "φ_ECM(x, t)",
        "g*(φ_v+φ_q+φ_ECM)/r̄(x, t)",
    ];
    for name in names {
        key(&mut s, 'h');
        assert!(find(buffer(&s), name).is_some(), "{name}");
    }
    key(&mut s, 'h');
    assert!(find(buffer(&s), "anisotropic share (1 − ξ) · h").is_some());
    for _ in 0..4 {
        key(&mut s, 'h');
    }
    key(&mut s, 'H');
    assert!(find(buffer(&s), "c(x, t)").is_some());
}

#[test]
fn resize_anytime() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 24);
    resize(&mut s, 140, 40);
    resize(&mut s, 40, 10);
    for (w, h) in [(1, 1), (0, 0), (60, 16), (59, 40), (300, 16), (61, 17)] {
        resize(&mut s, w, h);
        advance(&mut s, 1);
        key(&mut s, 'e');
        key(&mut s, '?');
        press(&mut s, KeyCode::Esc);
        key(&mut s, 'p');
        press(&mut s, KeyCode::Esc);
    }
    resize(&mut s, 80, 24);
    assert!(find(buffer(&s), "poromix").is_some());
}

#[test]
fn no_color_uses_glyphs_only() {
    let mut s = session(80, 24, ColorMode::NoColor);
    advance(&mut s, 48);
    key(&mut s, 'h'); // r/r̄
    key(&mut s, 'h'); // p: a continuous field drawn with the glyph ramp
    let b = buffer(&s);
    for c in b.content() {
        assert_eq!((c.fg, c.bg), (Color::Reset, Color::Reset), "{c:?}");
    }
    let t = text(b);
    assert!(t.contains('▓') || t.contains('▒') || t.contains('░'), "{t}");
}

#[test]
fn ansi256_uses_the_palette() {
    let mut s = session(80, 24, ColorMode::Ansi256);
    advance(&mut s, 12);
    let b = buffer(&s);
    assert!(
        b.content()
            .iter()
            .any(|c| matches!(c.bg, Color::Indexed(_)))
    );
    assert!(
        !b.content()
            .iter()
            .any(|c| matches!(c.fg, Color::Rgb(..)) || matches!(c.bg, Color::Rgb(..)))
    );
}

#[test]
fn help_names_variables_and_figures() {
    let mut s = session(100, 40, ColorMode::TrueColor);
    key(&mut s, '?');
    let t = text(buffer(&s));
    assert!(t.contains("Fig. 2 bottom"), "{t}");
    assert!(t.contains("isotropy switch"), "{t}");
    press(&mut s, KeyCode::Down);
    press(&mut s, KeyCode::Esc);
    assert!(!text(buffer(&s)).contains("isotropy switch"));
}

#[test]
fn parameter_panel_what_if_and_invalid_values() {
    let mut s = session(90, 30, ColorMode::TrueColor);
    advance(&mut s, 6);
    key(&mut s, 'e');
    // end_days 30 → 25 by one ←, down to 5; the next ← would make it 0, which the key
    // does not allow: the value stays and the panel says why.
    for _ in 0..6 {
        press(&mut s, KeyCode::Left);
    }
    let t = text(buffer(&s));
    assert!(
        t.contains("stops here: `time.end_days` = 0 is out of range (allowed: 0 < value"),
        "{t}"
    );
    // A_n (row 6) up to 99.5 % and A_v (row 7) up by 0.3 %: the four sum to more than 1,
    // which the keys allow one by one but not together.
    for _ in 0..6 {
        press(&mut s, KeyCode::Down);
    }
    for _ in 0..198 {
        press(&mut s, KeyCode::Right);
    }
    press(&mut s, KeyCode::Down);
    for _ in 0..3 {
        press(&mut s, KeyCode::Right);
    }
    let t = text(buffer(&s));
    assert!(
        t.contains("invalid: `initial.a_n + a_v + a_q + a_ecm` = "),
        "{t}"
    );
    press(&mut s, KeyCode::Enter);
    assert!(matches!(
        s.app.display.overlay,
        poromix::explorer::overlays::Overlay::Params(_)
    ));
    assert_eq!(step(&s), 6, "invalid values do not restart");
    // Back to the preset's A_n and A_v, the end kept at 5 days.
    for _ in 0..3 {
        press(&mut s, KeyCode::Left);
    }
    press(&mut s, KeyCode::Up);
    for _ in 0..198 {
        press(&mut s, KeyCode::Left);
    }
    for _ in 0..6 {
        press(&mut s, KeyCode::Up);
    }
    // cells.k_g is row 11: ×10.
    for _ in 0..11 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.params.time.end_days, 5.0);
    assert_eq!(s.app.params.cells.k_g, 1e-6);
    assert!(s.app.is_what_if());
    assert_eq!(step(&s), 0);
    advance(&mut s, 200);
    assert_eq!(s.app.run, RunState::Finished);
    assert_eq!(step(&s), 120);
    insta::assert_snapshot!("what_if_finished", text(buffer(&s)));
    key(&mut s, ' ');
    assert!(text(buffer(&s)).contains("r restarts"));
}

/// A mesh whose steps would take too long (or too much memory) for the explorer is refused
/// in the panel, with the estimate and the limit, and Enter does not start it.
#[test]
fn parameter_panel_refuses_what_is_too_costly() {
    let mut s = session(100, 30, ColorMode::TrueColor);
    advance(&mut s, 3);
    key(&mut s, 'e');
    // domain.elements is row 2: 20 × 2¹² = 81 920 elements.
    press(&mut s, KeyCode::Down);
    press(&mut s, KeyCode::Down);
    for _ in 0..12 {
        press(&mut s, KeyCode::Right);
    }
    let t = text(buffer(&s));
    assert!(
        t.contains("too costly: each step needs up to 1.475 s (limit 1.000 s"),
        "{t}"
    );
    press(&mut s, KeyCode::Enter);
    assert_eq!(step(&s), 3, "refused values do not restart");
    assert_eq!(s.app.params.domain.elements, 20);
    // Half as many fit: 40 960 elements start.
    press(&mut s, KeyCode::Left);
    assert!(!text(buffer(&s)).contains("too costly"));
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.params.domain.elements, 40_960);
    assert_eq!(step(&s), 0);
}

#[test]
fn baseline_is_a_dim_ghost() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 72);
    key(&mut s, 'b');
    assert!(s.app.display.baseline.is_some());
    key(&mut s, 'e');
    for _ in 0..11 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Enter);
    advance(&mut s, 24);
    let b = buffer(&s);
    let ghost =
        poromix::explorer::Palette::new(ColorMode::TrueColor, poromix::explorer::Theme::Dark)
            .dim()
            .fg
            .expect("the dim colour");
    let (_, y) = find(b, "φ_n").expect("chart");
    let ghost_cells = (15..40)
        .filter(|&x| {
            b[(x, y)].fg == ghost || b[(x, y + 1)].fg == ghost || b[(x, y + 2)].fg == ghost
        })
        .count();
    assert!(ghost_cells > 0, "{}", screen(&s));
}

#[test]
fn write_preset_round_trips() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        80,
        24,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    key(&mut s, 'w');
    let path = dir.path().join("static-ic1-kg2-csat.toml");
    let back = presets::load(path.to_str().unwrap()).expect("the written preset loads");
    assert_eq!(back, s.app.preset);
    assert!(text(buffer(&s)).contains("wrote preset"));
    // A what-if run is written under its own name with its parameters.
    key(&mut s, 'e');
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'w');
    let path = dir.path().join("static-ic1-kg2-csat-whatif.toml");
    let back = presets::load(path.to_str().unwrap()).expect("the what-if preset loads");
    assert_eq!(back.params, s.app.params);
    assert_eq!(back.params.time.end_days, 35.0);
    // Not the paper's run: no figure of it, and a description of what changed (in the
    // file's keys and units), not the base's claims.
    assert!(back.figures.is_empty(), "{:?}", back.figures);
    assert!(!s.app.preset.figures.is_empty());
    assert_eq!(
        back.description,
        "What-if from static-ic1-kg2-csat: time.end_days 30 → 35 days"
    );
    // A second write never overwrites the first.
    key(&mut s, 'e');
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'w');
    let said = &s.app.message.as_ref().unwrap().text;
    assert!(
        said.ends_with("static-ic1-kg2-csat-whatif-2.toml"),
        "{said}"
    );
    let first = presets::load(path.to_str().unwrap()).unwrap();
    assert_eq!(first.params.time.end_days, 35.0);
    let second = dir.path().join("static-ic1-kg2-csat-whatif-2.toml");
    let second = presets::load(second.to_str().unwrap()).unwrap();
    assert_eq!(second.params.time.end_days, 40.0);
    // k_g changed: the base's "high proliferation k_g = 1e-5" is not repeated.
    assert!(s.app.preset.description.contains("k_g = 1e-5"));
    key(&mut s, 'e');
    for _ in 0..11 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'w');
    let third = dir.path().join("static-ic1-kg2-csat-whatif-3.toml");
    let third = presets::load(third.to_str().unwrap()).unwrap();
    assert_eq!(
        third.description,
        "What-if from static-ic1-kg2-csat: time.end_days 30 → 40 days, \
         cells.k_g 1.000e-5 → 1.000e-6 1/s"
    );
    assert!(third.figures.is_empty());
    // Loaded again, it is no what-if, and says its CGS changes in the screen's units.
    let mut again = session_with(third, 80, 24, ColorMode::TrueColor, dir.path().into());
    assert!(!again.app.is_what_if());
    key(&mut again, '?');
    let t = text(buffer(&again));
    assert!(t.contains("Paper figures: none given"), "{t}");
}

/// The panel at 80 columns: a row says what each parameter is and its value in the
/// strips' units; the line under the rows, the key as a file has it. Every screen says
/// a perfused culture's T_b and V_b in Pa and µm/s, the what-if line as the panel.
#[test]
fn the_panel_says_what_each_parameter_is_in_the_screens_units() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    key(&mut s, 'e');
    let t = text(buffer(&s));
    for row in [
        "  T_end, final time ",
        "  Δt, time step ",
        "  T_b, fluid traction on the construct at x = L ",
    ] {
        assert!(t.contains(row), "{row}:\n{t}");
    }
    let line = |t: &str, needle: &str| {
        t.lines()
            .find(|l| l.contains(needle))
            .unwrap_or_else(|| panic!("{needle}:\n{t}"))
            .to_string()
    };
    assert!(line(&t, "T_end, final time").contains(" 30 days "), "{t}");
    assert!(line(&t, "T_b, fluid").contains(" 0 Pa "), "{t}");
    assert!(line(&t, "c_ext, O₂").contains(" 100 % sat "), "{t}");
    assert!(line(&t, "A_n, prolif").contains(" 0.5 % "), "{t}");
    assert!(
        t.contains("time.end_days = 30 days in a preset file · allowed 0 < value <= 1e8"),
        "{t}"
    );
    // Rows stay inside the popup (it is 76 wide here, at columns 2..78).
    for l in t
        .lines()
        .filter(|l| l.contains(" % ") || l.contains(" 1/s "))
    {
        assert_eq!(l.chars().nth(2), Some('│'), "{l}");
        assert_eq!(l.chars().nth(77), Some('│'), "{l}");
    }
    // T_b, from a static culture: up from 0 to the lowest rung, in Pa, and its help.
    for _ in 0..3 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Right);
    let t = text(buffer(&s));
    assert!(
        line(&t, "T_b, fluid").contains(" 7.707e-4 Pa        preset 0 "),
        "{t}"
    );
    assert!(
        t.contains("culture.traction = 7.707e-3 dyne/cm² in a preset file · allowed >= 0"),
        "{t}"
    );
    assert!(t.contains("(1.0 = 0.1 Pa)"), "{t}");
    // ← undoes it: the preset's values again.
    press(&mut s, KeyCode::Left);
    assert_eq!(s.app.preset.params, {
        let poromix::explorer::overlays::Overlay::Params(ed) = &s.app.display.overlay else {
            panic!("the panel");
        };
        ed.params.clone()
    });
    // k_g ÷ 10: the what-if line says it as the panel does, in the panel's format.
    for _ in 0..8 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Left);
    assert!(
        line(&text(buffer(&s)), "k_g, prolif").contains(" 1.000e-6 1/s       preset 1.000e-5"),
        "{}",
        text(buffer(&s))
    );
    press(&mut s, KeyCode::Enter);
    let t = text(buffer(&s));
    assert!(
        t.contains("what-if: k_g 1.000e-5 → 1.000e-6 1/s · base: Static culture"),
        "{t}"
    );
    // A perfused preset's description, as the header and the picker show it.
    let mut s = session_with(
        small("perfused-ic1-kg2-csat"),
        100,
        30,
        ColorMode::TrueColor,
        PathBuf::from("out"),
    );
    let t = text(buffer(&s));
    assert!(t.contains("(T_b = 0.1 Pa, V_b = 50 µm/s)"), "{t}");
    assert!(!t.contains("mPa") && !t.contains("um/s"), "{t}");
    key(&mut s, 'p');
    let t = text(buffer(&s));
    assert!(t.contains("T_b = 0.1 Pa") && !t.contains("mPa"), "{t}");
}

#[test]
fn preset_names_cannot_write_outside_the_folder() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("explorer");
    for evil in [
        "../Cargo",
        "/tmp/poromix-evil",
        "a/../../b",
        "\u{1b}]2;x\u{7}",
    ] {
        let mut preset = small(presets::DEFAULT_PRESET);
        preset.name = evil.to_string();
        let mut s = session_with(preset, 80, 24, ColorMode::TrueColor, dir.clone());
        advance(&mut s, 2);
        key(&mut s, 'w');
        key(&mut s, 's');
        assert!(
            !s.app.message.as_ref().is_some_and(|m| m.error),
            "{evil:?}: {:?}",
            s.app.message
        );
    }
    // Everything landed inside `dir`, one level down, and nothing beside it.
    let outside: Vec<_> = std::fs::read_dir(root.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(outside, vec![std::ffi::OsString::from("explorer")]);
    assert!(!std::path::Path::new("/tmp/poromix-evil.toml").exists());
    // (Each saved run's lock is beside its folder.)
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| !n.ends_with(".poromix-lock"))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "__2_x_-step2",
            "__2_x_.toml",
            "_tmp_poromix-evil-step2",
            "_tmp_poromix-evil.toml",
            "a_.._.._b-step2",
            "a_.._.._b.toml",
            "run.._Cargo-step2",
            "run.._Cargo.toml",
        ]
    );
}

#[test]
fn save_run_writes_the_csvs() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        80,
        24,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    advance(&mut s, 13);
    key(&mut s, 's');
    let out = dir.path().join("static-ic1-kg2-csat-step13");
    let probe = std::fs::read_to_string(out.join("probe.csv")).unwrap();
    assert_eq!(probe.lines().count(), 1 + 14);
    let fields = std::fs::read_to_string(out.join("fields.csv")).unwrap();
    assert_eq!(fields.lines().count(), 1 + 3 * 21); // t = 0, 6 h, 12 h
    assert!(text(buffer(&s)).contains("saved probe.csv"));
    // An unwritable place is reported, not fatal.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "x").unwrap();
    s.app.out_dir = blocker;
    key(&mut s, 's');
    assert!(s.app.message.as_ref().is_some_and(|m| m.error));
    assert!(!s.app.should_quit());
}

#[test]
fn solver_stop_is_shown_and_leaves_the_ui_usable() {
    let mut p = small(presets::DEFAULT_PRESET);
    p.name = "impossible".into();
    p.params.solver.max_iter = 1;
    p.params.solver.max_halvings = 0;
    let mut s = session_with(p, 80, 24, ColorMode::TrueColor, PathBuf::from("out"));
    advance(&mut s, 5);
    assert!(matches!(s.app.run, RunState::Stopped(_)), "{:?}", s.app.run);
    let t = text(buffer(&s));
    assert!(t.contains("stopped by solver"), "{t}");
    insta::assert_snapshot!(t);
    key(&mut s, ' ');
    key(&mut s, 'n');
    key(&mut s, 'r');
    advance(&mut s, 1);
    assert!(matches!(s.app.run, RunState::Stopped(_)));
    key(&mut s, ']'); // wraps around to the first builtin
    advance(&mut s, 3);
    assert_eq!(s.app.run, RunState::Active);
    assert_eq!(step(&s), 3);
}

#[test]
fn quit_keys() {
    for code in [KeyCode::Char('q'), KeyCode::Esc] {
        let mut s = session(80, 24, ColorMode::TrueColor);
        press(&mut s, code);
        assert!(s.app.should_quit());
        assert!(!s.app.worker_gone());
    }
    let mut s = session(80, 24, ColorMode::TrueColor);
    key(&mut s, '?');
    s.handle(Event::Key(KeyEvent::new(
        KeyCode::Char('c'),
        KeyModifiers::CONTROL,
    )))
    .unwrap();
    assert!(s.app.should_quit());
    // A terminating signal (or the terminal's input ending) quits through the same path.
    let mut s = session(80, 24, ColorMode::TrueColor);
    s.handle(Event::Terminate).unwrap();
    assert!(s.app.should_quit());
}

/// Help and the parameter panel pause a running run while open and resume it on close; a
/// run paused before stays paused.
#[test]
fn help_and_panel_pause_while_open() {
    for open in ['?', 'e'] {
        let mut s = session(80, 24, ColorMode::TrueColor);
        assert!(!s.app.paused);
        key(&mut s, open);
        assert!(s.app.paused, "{open} pauses");
        assert!(!s.driver.worker.is_active());
        press(&mut s, KeyCode::Esc);
        assert!(!s.app.paused, "closing {open} resumes");
        assert!(s.driver.worker.is_active());
        // Paused before: stays paused.
        key(&mut s, ' ');
        key(&mut s, open);
        press(&mut s, KeyCode::Esc);
        assert!(s.app.paused);
    }
}

/// q and Esc close every overlay (help, picker, parameter panel) without quitting.
#[test]
fn overlays_close_on_q_and_esc_without_quitting() {
    for open in ['?', 'p', 'e'] {
        for close in [KeyCode::Char('q'), KeyCode::Esc] {
            let mut s = session(80, 24, ColorMode::TrueColor);
            key(&mut s, open);
            assert_ne!(
                s.app.display.overlay,
                poromix::explorer::overlays::Overlay::None
            );
            press(&mut s, close);
            assert_eq!(
                s.app.display.overlay,
                poromix::explorer::overlays::Overlay::None
            );
            assert!(!s.app.should_quit(), "{open} then {close:?} quit");
        }
    }
}

/// With a what-if or a baseline that quitting would lose, the first q says so and the
/// second quits; another key in between disarms it. A written what-if quits at once.
#[test]
fn quitting_with_unsaved_work_asks_once() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        100,
        24,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    key(&mut s, 'e');
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    assert!(s.app.is_what_if());
    key(&mut s, 'q');
    assert!(!s.app.should_quit());
    assert!(
        text(buffer(&s)).contains("quitting loses a what-if run: q again quits"),
        "{}",
        text(buffer(&s))
    );
    key(&mut s, 'h');
    key(&mut s, 'q');
    assert!(!s.app.should_quit(), "another key disarms");
    key(&mut s, 'q');
    assert!(s.app.should_quit());
    // Written, the what-if is not lost: q quits at once.
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        100,
        24,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    key(&mut s, 'e');
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'w');
    key(&mut s, 'q');
    assert!(s.app.should_quit());
    // A baseline asks too.
    let mut s = session(100, 24, ColorMode::TrueColor);
    advance(&mut s, 3);
    key(&mut s, 'b');
    press(&mut s, KeyCode::Esc);
    assert!(!s.app.should_quit());
    assert!(text(buffer(&s)).contains("quitting loses a baseline"));
    press(&mut s, KeyCode::Esc);
    assert!(s.app.should_quit());
}

#[test]
fn ctrl_z_and_sigtstp_suspend_without_quitting() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    let ctrl_z = Event::Key(KeyEvent::new(KeyCode::Char('z'), KeyModifiers::CONTROL));
    for ev in [ctrl_z, Event::Suspend] {
        assert!(matches!(s.app.update(ev).as_slice(), [Command::Suspend]));
        assert!(!s.app.should_quit());
    }
}

/// Renders the explorer picture of the README and the book (assets/explorer.svg): `cargo test --test it -- --ignored explorer::readme_picture`.
#[test]
#[ignore]
fn readme_picture() {
    let mut preset = presets::builtin(presets::DEFAULT_PRESET).expect("builtin");
    preset.params.domain.elements = 60;
    let mut s = session_with(preset, 120, 36, ColorMode::TrueColor, PathBuf::from("out"));
    // A what-if run with k_g ÷ 10, kept as the baseline …
    key(&mut s, 'e');
    for _ in 0..11 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Enter);
    advance(&mut s, 720);
    key(&mut s, 'b');
    // … then the preset itself, to the end.
    key(&mut s, 'e');
    key(&mut s, 'd');
    press(&mut s, KeyCode::Enter);
    advance(&mut s, 720);
    // The time cursor at day 12.
    for _ in 0..36 {
        press(&mut s, KeyCode::Left);
    }
    let svg = poromix::explorer::picture::to_svg(buffer(&s), poromix::explorer::Theme::Dark);
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/explorer.svg");
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(&path, svg).unwrap();
}

#[test]
fn a_small_strain_run_outside_its_model_says_so_while_it_runs() {
    let mut preset = small("perfused-ic1-kg1-csat");
    preset.params.mechanics.kinematics = Kinematics::Small;
    let mut s = session_with(preset, 120, 30, ColorMode::NoColor, PathBuf::from("out"));
    advance(&mut s, 1);
    let t = text(buffer(&s));
    assert!(t.contains("⚠ outside small strain since day 0.0"), "{t}");
    // The verdict stays on later steps, not only on the step where it happened.
    advance(&mut s, 2);
    assert!(
        text(buffer(&s)).contains("⚠ outside small strain"),
        "{}",
        screen(&s)
    );
    // Finite strain on the same preset, and a static run, carry none; the finite run's
    // heatmap rows are material points X and its header shows the current length.
    let mut preset = small("perfused-ic1-kg1-csat");
    preset.params.mechanics.kinematics = Kinematics::Finite;
    let mut f = session_with(preset, 120, 30, ColorMode::NoColor, PathBuf::from("out"));
    advance(&mut f, 3);
    let t = text(buffer(&f));
    assert!(!t.contains("⚠ outside"), "{t}");
    assert!(t.contains("X, cm") && t.contains("X=0.1"), "{t}");
    let length = f
        .app
        .latest
        .as_ref()
        .and_then(|s| s.x.last().copied())
        .unwrap();
    assert!(length > 0.1, "{length}");
    assert!(t.contains(&format!("length {length:.4} cm")), "{t}");
    let mut st = session(120, 30, ColorMode::NoColor);
    advance(&mut st, 3);
    assert!(!text(buffer(&st)).contains("⚠ outside"));
}

#[test]
fn time_cursor_moves_marks_every_view_and_end_returns_to_live() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 240); // day 10
    key(&mut s, ' ');
    assert_eq!(s.app.display.cursor, None);
    // From live, ← goes 1/60 of the run (half a day) back from the newest state.
    press(&mut s, KeyCode::Left);
    assert_eq!(s.app.display.cursor, Some(9.5));
    for _ in 0..9 {
        press(&mut s, KeyCode::Left);
    }
    assert_eq!(s.app.display.cursor, Some(5.0));
    let screen_text = text(buffer(&s));
    assert!(screen_text.contains("cursor t = 5.00 d"), "{screen_text}");
    // The strips' values are the probe's at day 5 (the row nearest before it).
    let curves = &s.app.history.curves;
    let i = curves
        .t_days
        .iter()
        .rposition(|&t| t <= 5.0 + 1e-9)
        .unwrap();
    assert!((curves.t_days[i] - 5.0).abs() < 1e-9);
    assert_eq!(
        curves.value_at(poromix::explorer::history::Series::PhiN, 5.0),
        Some(curves.values[0][i])
    );
    // A mark under the heatmap's column of day 5.
    assert!(find(buffer(&s), "▲").is_some(), "{screen_text}");
    // Home goes to t = 0, → past the newest state is live again, End is live at once.
    press(&mut s, KeyCode::Home);
    assert_eq!(s.app.display.cursor, Some(0.0));
    press(&mut s, KeyCode::End);
    assert_eq!(s.app.display.cursor, None);
    assert!(!text(buffer(&s)).contains("cursor t ="));
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Right);
    assert_eq!(s.app.display.cursor, None);
    // The cursor stays put while the run goes on, and a restart forgets it.
    press(&mut s, KeyCode::Left);
    key(&mut s, ' ');
    advance(&mut s, 24);
    assert_eq!(s.app.display.cursor, Some(9.5));
    key(&mut s, 'r');
    assert_eq!(s.app.display.cursor, None);
}

#[test]
fn profiles_show_the_fields_over_x_at_the_cursor_with_the_baseline_as_a_ghost() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 120);
    key(&mut s, 'b');
    key(&mut s, ']'); // another preset, the baseline kept
    advance(&mut s, 240);
    key(&mut s, ' ');
    key(&mut s, 'v');
    assert_eq!(s.app.view, poromix::explorer::app::View::Profiles);
    let t = text(buffer(&s));
    // Finite strain (the default): the profiles are over the material points X.
    assert!(
        t.contains("profiles at t = 10.00 d · X: wall 0 → fluid L"),
        "{t}"
    );
    assert!(!t.contains("probe x ="), "{t}");
    // The probe values of the profiles are the middle node's (x = L/2, N = 20).
    let row = s.app.view_row().unwrap();
    let phi_n_mid = row.fields[poromix::sim::Field::PhiN.index()][10];
    let probe = s.app.latest.as_ref().unwrap().probe.phi[0];
    assert!((f64::from(phi_n_mid) - probe).abs() <= 1e-6 * probe);
    // With the cursor, the profiles follow it.
    press(&mut s, KeyCode::Home);
    assert!(text(buffer(&s)).contains("profiles at t = 0.00 d"));
    key(&mut s, 'v');
    assert!(text(buffer(&s)).contains("probe x ="));
}

#[test]
fn wide_screens_show_probe_profiles_and_heatmap_side_by_side() {
    let mut s = session(200, 50, ColorMode::TrueColor);
    advance(&mut s, 120);
    let t = text(buffer(&s));
    assert!(
        t.contains("probe x =")
            && t.contains("profiles at t = 5.00 d")
            && t.contains("anisotropic share (1 − ξ)"),
        "{t}"
    );
}

#[test]
fn x_writes_the_screen_as_svg_without_overwriting() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        100,
        30,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    advance(&mut s, 48);
    key(&mut s, 'x');
    let first = dir.path().join("static-ic1-kg2-csat-day2.0.svg");
    let svg = std::fs::read_to_string(&first).unwrap();
    assert!(svg.starts_with("<svg ") && svg.ends_with("</svg>\n"));
    // The picture is the screen: its text in runs, the curves as strokes (no braille left
    // for a font to miss), with the heatmap's colours.
    assert!(
        svg.contains(">φ_n<") && svg.contains("fill=\"#3c78c8\"") && svg.contains("<path d=\"M"),
        "{svg}"
    );
    assert!(
        !svg.chars().any(|c| ('\u{2801}'..='\u{28ff}').contains(&c)),
        "{svg}"
    );
    assert!(
        text(buffer(&s)).contains("wrote picture"),
        "{}",
        text(buffer(&s))
    );
    key(&mut s, 'x');
    assert!(dir.path().join("static-ic1-kg2-csat-day2.0-2.svg").exists());
    assert_eq!(std::fs::read_to_string(&first).unwrap(), svg);
}

#[test]
fn heatmap_scales_say_what_they_are() {
    let mut preset = small(presets::DEFAULT_PRESET);
    preset.params.time.end_days = 2.0;
    let mut s = session_with(preset, 120, 36, ColorMode::TrueColor, PathBuf::from("out"));
    key(&mut s, 'h'); // r/r̄
    key(&mut s, 'h'); // p
    advance(&mut s, 24);
    let t = text(buffer(&s));
    // A static culture's pressure is rounding: 0 everywhere, said so.
    assert!(
        t.contains("p(x, t) [Pa]") && t.contains("0 everywhere (|p| < "),
        "{t}"
    );
    key(&mut s, 'h'); // c: from 0 to c_ext, whatever the run so far
    let t = text(buffer(&s));
    assert!(
        t.contains("0 % sat ▕") && t.contains("▏ 100 % sat fixed"),
        "{t}"
    );
    key(&mut s, 'l');
    assert!(text(buffer(&s)).contains("log, fixed"));
    // φ_n: from its least so far, rounded down to 1, 2 or 5 × 10^k, on a log scale.
    key(&mut s, 'h');
    let t = text(buffer(&s));
    assert!(t.contains("log, so far"), "{t}");
    // To the end, then a rerun: coloured with the finished run's range from its start.
    advance(&mut s, 30);
    assert_eq!(s.app.run, RunState::Finished);
    key(&mut s, 'r');
    advance(&mut s, 1);
    let t = text(buffer(&s));
    assert!(t.contains("log, whole run"), "{t}");
}

#[test]
fn help_stops_at_its_last_line() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    key(&mut s, '?');
    for _ in 0..200 {
        press(&mut s, KeyCode::Down);
    }
    let end = match s.app.display.overlay {
        poromix::explorer::overlays::Overlay::Help(n) => n,
        ref other => panic!("{other:?}"),
    };
    assert!(end > 10 && end < 100, "{end}");
    let t = text(buffer(&s));
    assert!(t.contains("w, s and x write into out/"), "{t}");
    // One step up moves at once (no presses were stored past the end).
    press(&mut s, KeyCode::Up);
    assert!(
        matches!(s.app.display.overlay, poromix::explorer::overlays::Overlay::Help(n) if n == end - 1)
    );
    press(&mut s, KeyCode::Home);
    assert!(text(buffer(&s)).contains("Preset static-ic1-kg2-csat"));
    press(&mut s, KeyCode::End);
    assert!(text(buffer(&s)).contains("w, s and x write into out/"));
}

#[test]
fn light_theme_and_ascii_curves() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 48);
    key(&mut s, ' ');
    key(&mut s, 't');
    assert_eq!(s.app.screen.colors.theme, poromix::explorer::Theme::Light);
    // The projector: the explorer paints its own black, the curves in half blocks.
    key(&mut s, 't');
    assert_eq!(
        s.app.screen.colors.theme,
        poromix::explorer::Theme::Projector
    );
    let b = buffer(&s);
    assert!(
        b.content().iter().all(|c| c.bg != Color::Reset),
        "no cell left on the terminal's own background"
    );
    let black = b
        .content()
        .iter()
        .filter(|c| c.bg == Color::Rgb(0, 0, 0))
        .count();
    assert!(black > b.content().len() / 2, "{black}");
    assert!(
        b.content()
            .iter()
            .any(|c| c.symbol() == "▀" && c.fg == rgb((230, 159, 0))),
        "φ_n's curve in half blocks"
    );
    assert!(
        !b.content()
            .iter()
            .take(usize::from(b.area.width) * 20)
            .any(|c| c
                .symbol()
                .chars()
                .any(|ch| ('\u{2801}'..='\u{28ff}').contains(&ch))),
        "no braille"
    );
    key(&mut s, 't');
    assert_eq!(s.app.screen.colors.theme, poromix::explorer::Theme::Dark);
    // --ascii: no braille anywhere, the curves in `*`.
    s.app.ascii = true;
    key(&mut s, 'h');
    let t = text(buffer(&s));
    assert!(
        !t.chars().any(|c| ('\u{2800}'..='\u{28ff}').contains(&c)),
        "{t}"
    );
    assert!(t.contains('*'), "{t}");
    // Pure ASCII: no box line, block, mark or Greek letter either, on every screen.
    assert!(t.is_ascii(), "{t}");
    assert!(t.contains("f_n") && t.contains("+--"), "{t}");
    for k in ['?', 'e', 'p', 'g'] {
        key(&mut s, k);
        let t = text(buffer(&s));
        assert!(t.is_ascii(), "{k}: {t}");
        press(&mut s, KeyCode::Esc);
    }
}

fn click(s: &mut S, kind: crossterm::event::MouseEventKind, column: u16, row: u16) {
    let ev = crossterm::event::MouseEvent {
        kind,
        column,
        row,
        modifiers: KeyModifiers::NONE,
    };
    s.handle(Event::Mouse(ev)).expect("draw");
}

#[test]
fn the_probe_moves_with_arrows_and_a_click_on_the_heatmap_sets_probe_and_cursor() {
    use crossterm::event::{MouseButton, MouseEventKind};
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 240);
    key(&mut s, ' ');
    // N = 20: 21 row nodes, ↑ moves one node (L/20) towards the fluid.
    press(&mut s, KeyCode::Up);
    assert_eq!(s.app.display.probe_row, Some(11));
    let t = text(buffer(&s));
    assert!(t.contains("probe x = 0.0550 cm · ↑/↓ moves"), "{t}");
    // The strip's value is that node's in the newest row.
    let row = s.app.history.rows.last().unwrap();
    let v = f64::from(row.fields[poromix::sim::Field::PhiN.index()][11]);
    assert!(
        t.contains(&format!(
            "φ_n   {}",
            poromix::model::units::show(poromix::sim::Field::PhiN, &s.app.params, v)
        )),
        "{t}"
    );
    for _ in 0..30 {
        press(&mut s, KeyCode::Down);
    }
    assert_eq!(s.app.display.probe_row, Some(0));
    // A click on the heatmap: its place and time.
    let map = s.app.screen.drawn.heatmap_map.unwrap();
    click(
        &mut s,
        MouseEventKind::Down(MouseButton::Left),
        map.x + map.width / 6,
        map.y,
    );
    assert_eq!(s.app.display.probe_row, Some(20)); // the top row: x = L
    let t_click = s
        .app
        .display
        .cursor
        .expect("a time before the newest state");
    assert!((t_click - 5.0).abs() < 0.5, "{t_click}");
    // The wheel moves the cursor; a click outside the map does nothing.
    click(&mut s, MouseEventKind::ScrollDown, 0, 0);
    assert!((s.app.display.cursor.unwrap() - (t_click - 0.5)).abs() < 1e-9);
    click(&mut s, MouseEventKind::Down(MouseButton::Left), 1, 1);
    assert_eq!(s.app.display.probe_row, Some(20));
}

/// A regression: a strip without a level line drew a stray dot at (0, 0).
#[test]
fn profiles_between_rows_draw_only_their_curves() {
    let p = presets::builtin(presets::DEFAULT_PRESET).unwrap();
    let mut s = session_with(p, 120, 36, ColorMode::Ansi256, PathBuf::from("out"));
    advance(&mut s, 99);
    key(&mut s, ' ');
    s.app.display.cursor = Some(2.04);
    key(&mut s, 'v');
    let t = text(buffer(&s));
    // The only dots are the levels' lines (c_thr, the switch), each a row of them.
    let stray = t
        .lines()
        .any(|l| l.contains('•') && !l.contains("••••••••••"));
    assert!(t.contains("profiles at t = 2.00 d") && !stray, "{t}");
}

#[test]
fn the_four_fractions_on_one_axis_like_fig_2() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 120);
    key(&mut s, 'b');
    advance(&mut s, 120);
    key(&mut s, ' ');
    key(&mut s, 'a');
    assert!(s.app.display.shared_axis);
    let t = text(buffer(&s));
    // The paper's line styles name the fractions (solid, dashed, dotted, dash-dot).
    for legend in ["── φ_n", "╌╌ φ_v", "┈┈ φ_q", "─· φ_ECM", "dim: baseline"] {
        assert!(t.contains(legend), "{legend}: {t}");
    }
    // Without colours the line styles alone tell the fractions apart, named in the legend.
    let mut n = session(120, 36, ColorMode::NoColor);
    advance(&mut n, 120);
    key(&mut n, 'a');
    let t = text(buffer(&n));
    assert!(
        t.contains("╌╌ φ_v") && t.contains("┈┈ φ_q") && t.contains("─· φ_ECM"),
        "{t}"
    );
    key(&mut n, 'a');
    // A strip each again, with its y ticks.
    assert!(!n.app.display.shared_axis && text(buffer(&n)).contains("┤"));
}

fn rgb((r, g, b): (u8, u8, u8)) -> Color {
    Color::Rgb(r, g, b)
}

/// Replaces the session's run by a synthetic one over `end_days` on 21 nodes, intervals of
/// 1 h and 3 h in turn: nodes 0–6 always isotropic, 14–20 always anisotropic, 7–13 (the
/// probe's, 10, among them) anisotropic in the short intervals only, a time share of 1/4
/// over each 4 h (an unweighted mean of the rows would say 1/2).
fn synthetic_run(s: &mut S, end_days: f64) {
    for p in [&mut s.app.params, &mut s.app.preset.params] {
        p.time.end_days = end_days;
    }
    s.app.history = History::default();
    let share = |node: usize, short: bool| match node {
        0..7 => 0.0,
        7..14 => f64::from(u8::from(short)),
        _ => 1.0,
    };
    let (mut t, mut a) = (0.0, [0.0; 21]);
    let mut snapshots = Vec::new();
    let mut k = 0;
    while t <= end_days + 1e-9 {
        let short = k % 2 == 1;
        let xi: Vec<u8> = (0..21).map(|i| u8::from(share(i, short) == 0.0)).collect();
        snapshots.push(Snapshot {
            t_days: t,
            step: k,
            xi: xi.clone(),
            anisotropic_days: a.to_vec(),
            probe: Probe {
                node: 10,
                xi: xi[10],
                anisotropic_days: a[10],
                ..Default::default()
            },
            ..Default::default()
        });
        k += 1;
        let dt = if k % 2 == 1 { 1.0 } else { 3.0 } / 24.0;
        for (i, v) in a.iter_mut().enumerate() {
            *v += share(i, k % 2 == 1) * dt;
        }
        t += dt;
    }
    let epoch = s.app.control.epoch;
    s.handle(Event::Sim(SimEvent::Update { epoch, snapshots }))
        .expect("draw");
}

/// The (fg, bg) colours and symbols of the cells of `area`.
fn cells(buf: &Buffer, area: ratatui::layout::Rect) -> Vec<(Color, Color, String)> {
    let mut out = Vec::new();
    for y in area.top()..area.bottom() {
        for x in area.left()..area.right() {
            let c = &buf[(x, y)];
            out.push((c.fg, c.bg, c.symbol().to_string()));
        }
    }
    out
}

#[test]
fn the_xi_heatmap_colours_the_time_weighted_anisotropic_share() {
    let mut s = session(100, 30, ColorMode::TrueColor);
    let map = s.app.screen.drawn.heatmap_map.unwrap();
    // 12 h per column: three pairs of intervals, a share of exactly 1/4 at nodes 7–13.
    synthetic_run(&mut s, f64::from(map.width) * 0.5);
    let b = buffer(&s);
    let mut seen: Vec<Color> = cells(b, map)
        .into_iter()
        .flat_map(|(fg, bg, _)| [fg, bg])
        .collect();
    seen.sort_by_key(|c| format!("{c:?}"));
    seen.dedup();
    let mut want = vec![
        rgb(ISOTROPIC_RGB),
        rgb(share_rgb(0.25)),
        rgb(ANISOTROPIC_RGB),
    ];
    want.sort_by_key(|c| format!("{c:?}"));
    assert_eq!(seen, want, "{}", screen(&s));
    // The graded middle is neither end, nor the plain mean's ½.
    assert_eq!(share_rgb(0.5), HALF_SHARE_RGB);
    assert_ne!(share_rgb(0.25), share_rgb(0.5));
    // The legend: the share, a gradient from the isotropic colour to the anisotropic one.
    let t = text(b);
    assert!(t.contains("anisotropic share (1 − ξ) 0▕      ▏1"), "{t}");
    let (x, y) = find(b, "anisotropic share (1 − ξ) 0▕").unwrap();
    let x = x + "anisotropic share (1 − ξ) 0▕".chars().count() as u16;
    assert_eq!(b[(x, y)].bg, rgb(ISOTROPIC_RGB));
    assert_eq!(b[(x + 5, y)].bg, rgb(ANISOTROPIC_RGB));
    // The probe's band: its share in every column, between isotropic and ½.
    let (bx, by) = find(b, "aniso ").expect("the probe's share band");
    let band = ratatui::layout::Rect::new(bx + 17, by, 30, 1);
    for (_, bg, _) in cells(b, band) {
        let Color::Rgb(r, ..) = bg else {
            panic!("{bg:?}: {}", screen(&s));
        };
        assert!(
            ISOTROPIC_RGB.0 < r && r < HALF_SHARE_RGB.0,
            "{bg:?}: {}",
            screen(&s)
        );
    }
    insta::assert_snapshot!("xi_share_synthetic", screen(&s));
    // Without colours: a glyph per share, denser the more anisotropic, as the colours
    // (isotropic ░, below ½ ▒, anisotropic █).
    let mut n = session(100, 30, ColorMode::NoColor);
    synthetic_run(&mut n, f64::from(map.width) * 0.5);
    let b = buffer(&n);
    let mut glyphs: Vec<String> = cells(b, map).into_iter().map(|(.., g)| g).collect();
    glyphs.sort();
    glyphs.dedup();
    assert_eq!(glyphs, ["█", "░", "▒"]);
    assert!(
        text(b).contains("anisotropic share (1 − ξ) 0▕░▒▒▓▓█▏1"),
        "{}",
        text(b)
    );
}

#[test]
fn the_xi_legend_says_the_most_that_fits() {
    let mut s = session(80, 24, ColorMode::TrueColor);
    advance(&mut s, 2);
    let t = text(buffer(&s));
    assert!(t.contains("aniso share (1 − ξ) 0▕"), "{t}");
    let meaning = "0: isotropic (ξ=1), cells make matrix; 1: anisotropic (ξ=0), cells proliferate";
    let short = "0: cells make matrix, 1: cells proliferate";
    for (w, h, words) in [
        (
            400,
            50,
            format!("anisotropic share (1 − ξ) 0▕      ▏1 · {meaning}"),
        ),
        (
            179,
            40,
            format!("anisotropic share (1 − ξ) of each interval 0▕      ▏1 · {short}"),
        ),
        (
            160,
            40,
            format!("anisotropic share (1 − ξ) 0▕      ▏1 · {short}"),
        ),
        (120, 36, "anisotropic share (1 − ξ) 0▕      ▏1".into()),
        (80, 24, "aniso share (1 − ξ) 0▕     ▏1".into()),
        (60, 16, "aniso share 0▕    ▏1".into()),
    ] {
        resize(&mut s, w, h);
        let t = text(buffer(&s));
        assert!(t.contains(&words), "{w}×{h}: {t}");
    }
}

#[test]
fn the_probe_has_a_band_of_its_anisotropic_share() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 480); // day 20: nodes go anisotropic
    key(&mut s, ' ');
    let b = buffer(&s);
    let (x, y) = find(b, "aniso ").expect("the probe's share band");
    let shown = |s: &S, v: f64| poromix::model::units::show(Field::Xi, &s.app.params, v);
    // Live: the share of the newest interval at the solver's probe.
    let last = *s.app.history.curves.share.last().unwrap();
    let line: String = text(b).lines().nth(usize::from(y)).unwrap().to_string();
    assert!(
        line.contains(&format!("aniso {}", shown(&s, last))),
        "{line}"
    );
    // After the label column (17) and the y-tick column (8).
    let band = ratatui::layout::Rect::new(x + 25, y, 20, 1);
    assert!(
        cells(b, band)
            .iter()
            .all(|(_, bg, _)| matches!(bg, Color::Rgb(..))),
        "{}",
        screen(&s)
    );
    // At the cursor the band, the strips and the header read the same time.
    press(&mut s, KeyCode::Left);
    let t = s.app.display.cursor.unwrap();
    let at = s.app.history.curves.share_at(t).unwrap();
    assert_eq!(s.app.probe_share(), Some(at));
    let screen_text = text(buffer(&s));
    assert!(
        screen_text.contains(&format!("aniso {}", shown(&s, at))),
        "{screen_text}"
    );
    // A moved probe reads its node's rows.
    press(&mut s, KeyCode::Up);
    let row = s.app.view_row().unwrap();
    let v = f64::from(row.fields[Field::Xi.index()][11]);
    assert_eq!(s.app.probe_share(), Some(v));
}

#[test]
fn the_panel_cycles_kinematics_and_switch_timing_and_restarts() {
    let mut s = session(100, 40, ColorMode::TrueColor);
    advance(&mut s, 6);
    key(&mut s, 'e');
    // The rows before the last two (the time scheme, the O₂ flux scheme): ↑ from the first
    // wraps to them.
    for _ in 0..4 {
        press(&mut s, KeyCode::Up);
    }
    let t = text(buffer(&s));
    let row = |t: &str| {
        t.lines()
            .find(|l| l.contains("finite-strain material form"))
            .map(str::to_string)
            .unwrap_or_else(|| panic!("{t}"))
    };
    assert!(row(&t).contains("   finite "), "{t}");
    assert!(
        t.contains(
            r#"mechanics.kinematics = "finite" in a preset file · allowed "finite" | "small""#
        ),
        "{t}"
    );
    press(&mut s, KeyCode::Right);
    let t = text(buffer(&s));
    let r = row(&t);
    assert!(
        r.contains("│* finite-strain") && r.contains(" small ") && r.contains(" preset finite "),
        "{t}"
    );
    press(&mut s, KeyCode::Down);
    press(&mut s, KeyCode::Left);
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.params.mechanics.kinematics, Kinematics::Small);
    assert_eq!(s.app.params.solver.switch_timing, SwitchTiming::Implicit);
    assert_eq!(step(&s), 0, "a choice restarts the run");
    advance(&mut s, 2);
    assert!(
        !s.app.latest.as_ref().unwrap().finite,
        "the worker runs small strain"
    );
    let t = text(buffer(&s));
    assert!(
        t.contains("what-if: kinematics finite → small, switch_timing lagged → implicit"),
        "{t}"
    );
    // Cycling on comes back round.
    key(&mut s, 'e');
    for _ in 0..4 {
        press(&mut s, KeyCode::Up);
    }
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.params.mechanics.kinematics, Kinematics::Finite);
    // The last row cycles the O₂ flux scheme (MODEL.md §6.8), a what-if that restarts the run.
    key(&mut s, 'e');
    press(&mut s, KeyCode::Up);
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    assert_eq!(
        s.app.params.oxygen.scheme,
        poromix::model::params::OxygenScheme::CompleteFlux
    );
    assert_eq!(step(&s), 0, "a choice restarts the run");
    advance(&mut s, 2);
    // The row before it cycles the time scheme (MODEL.md §11), a what-if that restarts the run.
    key(&mut s, 'e');
    press(&mut s, KeyCode::Up);
    press(&mut s, KeyCode::Up);
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    assert_eq!(
        s.app.params.time.scheme,
        poromix::model::params::TimeScheme::Bdf2
    );
    assert_eq!(step(&s), 0, "a choice restarts the run");
    advance(&mut s, 2);
    let t = text(buffer(&s));
    assert!(t.contains("scheme euler → bdf2"), "{t}");
}

fn explore_args(target: &str, sets: &[&str]) -> poromix::cli::explore::ExploreArgs {
    poromix::cli::explore::ExploreArgs {
        target: Some(target.to_string()),
        overrides: poromix::cli::SetArgs {
            set: sets.iter().map(|s| s.to_string()).collect(),
            ..Default::default()
        },
        ..Default::default()
    }
}

/// `explore --set`: the session as `poromix explore TARGET --set ...` opens it.
fn explore_session(target: &str, sets: &[&str]) -> S {
    let poromix::explorer::Opening {
        mut preset, sets, ..
    } = poromix::cli::explore::explore_preset(&explore_args(target, sets)).expect("valid --set");
    preset.params.domain.elements = 20;
    let app = App::new(
        preset,
        Options {
            sets,
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let worker = Worker::new(
        app.params.clone(),
        false,
        Speed::LADDER[Speed::DEFAULT_INDEX],
    )
    .expect("valid parameters");
    let mut s = Session::new(
        Terminal::new(TestBackend::new(120, 30)).expect("test terminal"),
        app,
        SyncDriver::new(worker),
    );
    s.run().expect("session");
    s
}

#[test]
fn explore_set_applies_to_every_preset_of_the_session() {
    let mut s = explore_session("static-ic2-kg1-csat", &["mechanics.kinematics=small"]);
    let finite = |s: &S| s.app.latest.as_ref().unwrap().finite;
    assert_eq!(s.app.params.mechanics.kinematics, Kinematics::Small);
    assert!(s.app.is_what_if());
    advance(&mut s, 1);
    assert!(!finite(&s));
    let t = text(buffer(&s));
    assert!(
        t.contains("static-ic2-kg1-csat (what-if)")
            && t.contains("what-if: kinematics finite → small · base: "),
        "{t}"
    );
    // The next preset, and one from the picker, run with it too.
    key(&mut s, ']');
    assert_eq!(s.app.preset.name, "static-ic2-kg1-cthr");
    assert_eq!(s.app.params.mechanics.kinematics, Kinematics::Small);
    advance(&mut s, 1);
    assert!(!finite(&s));
    key(&mut s, 'p');
    press(&mut s, KeyCode::Home);
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.preset.name, presets::BUILTIN[0].0);
    advance(&mut s, 1);
    assert!(!finite(&s));
    // Quitting does not warn about the command line's own changes.
    key(&mut s, 'q');
    assert!(s.app.should_quit());
    // Changes that do not apply to a preset: said, and the preset runs without them.
    let mut s = explore_session(presets::DEFAULT_PRESET, &["initial.a_ecm=0.96"]);
    assert_eq!(s.app.params.initial.a_ecm, 0.96);
    key(&mut s, 'p');
    let ic2 = s
        .app
        .control
        .presets
        .iter()
        .position(|p| p.name == "static-ic2-kg1-csat")
        .unwrap();
    press(&mut s, KeyCode::Home);
    for _ in 0..ic2 {
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.preset.name, "static-ic2-kg1-csat");
    assert!(!s.app.is_what_if());
    let m = s.app.message.clone().unwrap();
    assert!(m.error, "{m:?}");
    assert!(
        m.text.starts_with("--set initial.a_ecm=0.96: ")
            && m.text
                .ends_with("loaded preset static-ic2-kg1-csat without the --set changes"),
        "{m:?}"
    );
}

#[test]
fn explore_set_errors_are_those_of_run_set() {
    use poromix::model::overrides;
    let preset = presets::builtin(presets::DEFAULT_PRESET).unwrap();
    for bad in [
        &["mechanics.kinematics=big"][..],
        &["mechanics.kinematic=small"],
        &["time.dt_hours"],
        &["domain.elements=1"],
    ] {
        let e = poromix::cli::explore::explore_preset(&explore_args(presets::DEFAULT_PRESET, bad))
            .unwrap_err();
        let raw: Vec<String> = bad.iter().map(|s| s.to_string()).collect();
        let run = overrides::parse_sets(&raw)
            .and_then(|sets| overrides::apply(&preset.params, &sets))
            .unwrap_err();
        assert_eq!(e.to_string(), run.to_string());
        assert_eq!(e.exit_code(), poromix::cli::EXIT_INPUT);
    }
    // Values that run but not in the explorer are refused there too.
    let e = poromix::cli::explore::explore_preset(&explore_args(
        presets::DEFAULT_PRESET,
        &["domain.elements=1000000"],
    ))
    .unwrap_err();
    assert!(e.to_string().contains("too costly"), "{e}");
}

/// With a frame interval (`--fps`), the worker's news is drawn at most once per interval,
/// while a key is drawn at once; the news not drawn yet is drawn when its frame is due.
#[test]
fn news_waits_for_its_frame_and_keys_are_drawn_at_once() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    s.frame_interval = Some(std::time::Duration::from_secs(3600));
    s.draw().unwrap();
    let drawn = s.frames;
    advance(&mut s, 5);
    assert_eq!(s.frames, drawn, "news drew a frame before its interval");
    assert!(s.app.is_dirty(), "the news is waiting to be drawn");
    key(&mut s, 'v');
    assert_eq!(s.frames, drawn + 1, "a key is drawn at once");
    assert!(!s.app.is_dirty());
    // Without an interval (a test's session, or the frame is due) every change is drawn.
    s.frame_interval = None;
    advance(&mut s, 2);
    assert!(s.frames > drawn + 1);
    assert!(!s.app.is_dirty());
}

/// A session over `lesson` (its presets on a small mesh) as `explore --lesson` opens it:
/// the worker made with the first scene's parameters and told the opening's commands.
fn lesson_session(mut lesson: poromix::lesson::Lesson, w: u16, h: u16) -> S {
    for scene in &mut lesson.scenes {
        scene.preset.params.domain.elements = 20;
        if let Some(c) = &mut scene.compare {
            c.params.domain.elements = 20;
        }
    }
    let first = lesson.scenes[0].preset.clone();
    let app = App::new(
        first,
        Options {
            lesson: Some(lesson),
            paused: true,
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let worker = app
        .worker(true, Speed::LADDER[Speed::DEFAULT_INDEX])
        .expect("valid parameters");
    let mut s = Session::new(
        Terminal::new(TestBackend::new(w, h)).expect("test terminal"),
        app,
        SyncDriver::new(worker),
    );
    s.run().expect("session");
    s
}

/// Advances until the worker stops on its own (a scene's day, "go to day"), at most `n` steps.
fn advance_until_paused(s: &mut S, n: usize) {
    for _ in 0..n {
        if !s.driver.worker.is_active() {
            break;
        }
        advance(s, 1);
    }
    advance(s, 0);
}

const LESSON: &str = r#"
title = "A test lesson"

[[scene]]
title = "First"
preset = "static-ic1-kg2-csat"
field = "xi"
day = 0.5
caption = """
The first scene's caption.
"""

[[scene]]
title = "Second"
preset = "perfused-ic1-kg1-csat"
set = { "cells.k_g" = 2e-6 }
view = "profiles"
field = "c"
day = 1.25
caption = "The second scene's caption."
"#;

#[test]
fn a_lesson_steps_through_its_scenes_and_pauses_at_each_day() {
    let lesson = poromix::lesson::parse(LESSON, "test.toml", None).unwrap();
    let mut s = lesson_session(lesson, 100, 32);
    advance_until_paused(&mut s, 1000);
    assert_eq!(s.app.latest_t(), 0.5);
    assert!(s.app.paused && s.app.run_to.is_none());
    let t = text(buffer(&s));
    assert!(
        t.contains("A test lesson · scene 1/2 · First") && t.contains("The first scene's caption."),
        "{t}"
    );
    // PageDown: the next scene, its preset with its change, its view and field, its day.
    press(&mut s, KeyCode::PageDown);
    advance_until_paused(&mut s, 1000);
    assert_eq!(s.app.preset.name, "perfused-ic1-kg1-csat");
    assert_eq!(s.app.params.cells.k_g, 2e-6);
    assert_eq!(
        (s.app.field, s.app.view),
        (Field::C, poromix::explorer::app::View::Profiles)
    );
    // The first step at or after day 1.25 (steps of 1 h): 1.25 itself.
    assert!(
        (s.app.latest_t() - 1.25).abs() < 1e-9,
        "{}",
        s.app.latest_t()
    );
    // Past the last scene nothing happens; PageUp goes back to the first, from t = 0.
    press(&mut s, KeyCode::PageDown);
    assert_eq!(s.app.lesson.as_ref().unwrap().scene, 1);
    press(&mut s, KeyCode::PageUp);
    advance_until_paused(&mut s, 1000);
    assert_eq!(
        (s.app.lesson.as_ref().unwrap().scene, s.app.latest_t()),
        (0, 0.5)
    );
    assert_eq!(s.app.preset.name, "static-ic1-kg2-csat");
    assert!(s.app.control.sets.is_empty());
}

const QUESTION_LESSON: &str = r#"
title = "Predict, then reveal"

[[scene]]
title = "Which makes more matrix?"
preset = "perfused-ic1-kg2-csat"
compare = "static-ic1-kg2-csat"
field = "phi_ecm"
day = 1
ask = "A is perfused, B is not. Which makes more matrix in a day?"
caption = "B, the static one: the flow turns A anisotropic at once."

[[scene.expect]]
what = "phi_ecm"
where = "probe"
run = "compare"
from_day = 0
to_day = 1
is = "rising"

[[scene]]
title = "Next"
preset = "static-ic1-kg2-csat"
field = "phi_n"
range = [0, 0.01]
day = 0.5
caption = "The next scene."

[[scene.expect]]
what = "aniso_share"
where = "max"
from_day = 0
to_day = 0.5
is = "below"
value = 0.01
"#;

/// A question scene opens paused at t = 0 with its question; PageDown reveals it (runs both
/// runs to its day and shows the caption), and the next PageDown goes on to the next scene.
#[test]
fn a_question_scene_waits_at_t0_and_page_down_reveals_its_compare_scene() {
    let lesson = poromix::lesson::parse(QUESTION_LESSON, "q.toml", None).unwrap();
    let mut s = lesson_session(lesson, 100, 32);
    advance_until_paused(&mut s, 1000);
    assert_eq!(s.app.latest_t(), 0.0);
    assert!(s.app.paused && !s.app.lesson.as_ref().unwrap().revealed);
    let t = text(buffer(&s));
    assert!(
        t.contains("Question: A is perfused, B is not.")
            && t.contains("PgDn reveal")
            && !t.contains("the flow turns A anisotropic"),
        "{t}"
    );
    press(&mut s, KeyCode::PageDown);
    advance_until_paused(&mut s, 1000);
    assert!(
        (s.app.latest_t() - 1.0).abs() < 1e-9,
        "{}",
        s.app.latest_t()
    );
    assert_eq!(s.app.lesson.as_ref().unwrap().scene, 0);
    let t = text(buffer(&s));
    assert!(
        t.contains("B, the static one") && t.contains("PgDn next") && !t.contains("Question:"),
        "{t}"
    );
    assert!(
        t.contains("A: perfused-ic1-kg2-csat") && t.contains("B: static-ic1-kg2-csat"),
        "{t}"
    );
    assert_eq!(s.app.locked_range(Field::PhiN), None);
    press(&mut s, KeyCode::PageDown);
    advance_until_paused(&mut s, 1000);
    assert_eq!(s.app.lesson.as_ref().unwrap().scene, 1);
    assert!((s.app.latest_t() - 0.5).abs() < 1e-9);
    // Its range, a fraction of 0.01 in the file: 0 to 1 % locked on the screen.
    assert_eq!(s.app.locked_range(Field::PhiN), Some((0.0, 1.0)));
    let t = text(buffer(&s));
    assert!(t.contains("locked"), "{t}");
    // Back to the first scene: its own state, no lock.
    press(&mut s, KeyCode::PageUp);
    assert_eq!(s.app.locked_range(Field::PhiN), None);
}

#[test]
fn go_to_day_runs_there_and_pauses_or_moves_the_cursor_back() {
    let mut s = session(100, 30, ColorMode::TrueColor);
    key(&mut s, ' ');
    key(&mut s, 'g');
    for ch in "2.5".chars() {
        key(&mut s, ch);
    }
    assert!(
        text(buffer(&s)).contains("day 2.5_"),
        "{}",
        text(buffer(&s))
    );
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.run_to, Some(2.5));
    advance_until_paused(&mut s, 1000);
    assert!((s.app.latest_t() - 2.5).abs() < 1e-9);
    assert!(s.app.paused && s.app.run_to.is_none());
    // A day already run: the cursor goes there.
    key(&mut s, 'g');
    key(&mut s, '1');
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.display.cursor, Some(1.0));
    // Not a day of the run: said, nothing runs.
    key(&mut s, 'g');
    for ch in "99".chars() {
        key(&mut s, ch);
    }
    press(&mut s, KeyCode::Enter);
    assert!(s.app.run_to.is_none());
    assert!(text(buffer(&s)).contains("is not a day from 0 to 30"));
    // Esc closes the prompt without going anywhere; letters are not typed.
    key(&mut s, 'g');
    key(&mut s, 'x');
    press(&mut s, KeyCode::Esc);
    assert_eq!(
        s.app.display.overlay,
        poromix::explorer::overlays::Overlay::None
    );
}

#[test]
fn bookmarks_mark_days_jump_between_them_and_are_written_as_a_lesson() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = session_with(
        small(presets::DEFAULT_PRESET),
        100,
        30,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    key(&mut s, ' ');
    s.driver.worker.handle(SimCommand::Resume);
    advance(&mut s, 72);
    key(&mut s, ' ');
    key(&mut s, 'g');
    key(&mut s, '1');
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'm');
    key(&mut s, 'g');
    key(&mut s, '2');
    press(&mut s, KeyCode::Enter);
    key(&mut s, 'm');
    assert_eq!(s.app.display.bookmarks, [1.0, 2.0]);
    press(&mut s, KeyCode::End);
    key(&mut s, '\'');
    assert_eq!(s.app.display.cursor, Some(1.0));
    key(&mut s, '\'');
    assert_eq!(s.app.display.cursor, Some(2.0));
    // m again on a mark removes it.
    key(&mut s, 'm');
    assert_eq!(s.app.display.bookmarks, [1.0]);
    key(&mut s, 'm');
    key(&mut s, 'w');
    let written = dir.path().join("static-ic1-kg2-csat-lesson.toml");
    let lesson = poromix::lesson::load(&written.to_string_lossy()).unwrap();
    let days: Vec<f64> = lesson.scenes.iter().map(|s| s.day).collect();
    assert_eq!(days, [1.0, 2.0]);
    // The session's mesh of 20 elements is a change from the builtin preset, written as one.
    assert_eq!(lesson.scenes[0].preset.name, "static-ic1-kg2-csat");
    let p =
        poromix::model::overrides::apply(&lesson.scenes[0].preset.params, &lesson.scenes[0].sets)
            .unwrap();
    assert_eq!(p, s.app.params);
    // The marks are drawn on the heatmap's time axis (live: no cursor's mark over them).
    press(&mut s, KeyCode::End);
    assert_eq!(
        text(buffer(&s)).matches('▴').count(),
        2,
        "{}",
        text(buffer(&s))
    );
}

#[test]
fn a_compared_run_goes_in_step_with_two_heatmaps_and_both_in_the_strips() {
    let mut preset = small("perfused-ic1-kg2-csat");
    preset.params.time.end_days = 2.0;
    let mut other = small("static-ic1-kg2-csat");
    other.params.time.end_days = 2.0;
    let app = App::new(
        preset,
        Options {
            compare: Some(other),
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let mut s = running(app, 120, 40);
    advance(&mut s, 24);
    let b = s.app.compare.as_ref().unwrap();
    assert_eq!(b.latest_t, s.app.latest_t());
    assert_eq!(b.history.curves.t_days, s.app.history.curves.t_days);
    let t = text(buffer(&s));
    assert!(
        t.contains("A: perfused-ic1-kg2-csat") && t.contains("B: static-ic1-kg2-csat"),
        "{t}"
    );
    assert!(t.contains("╌╌ B "), "{t}");
    key(&mut s, ' ');
    // c: one colour scale over both runs, or (i) each its own.
    for _ in 0..3 {
        key(&mut s, 'h');
    }
    assert_eq!(s.app.field, Field::C);
    assert_eq!(text(buffer(&s)).matches("both runs").count(), 2);
    key(&mut s, 'i');
    assert!(s.app.display.independent_scales);
    let t = text(buffer(&s));
    assert!(!t.contains("both runs"), "{t}");
    // Each run its own ticks: B's range in the label column where the plot has no room
    // beside it, on the plot's right (`├`) where it has.
    assert!(t.contains("B max ") && t.contains("B min "), "{t}");
    resize(&mut s, 200, 50);
    let t = text(buffer(&s));
    assert!(t.matches('├').count() >= 14, "{t}");
    resize(&mut s, 120, 40);
    // A restart restarts both, in step again.
    key(&mut s, 'r');
    assert_eq!(s.app.compare.as_ref().unwrap().latest_t, 0.0);
    s.driver.worker.handle(SimCommand::Resume);
    advance(&mut s, 6);
    assert_eq!(s.app.compare.as_ref().unwrap().latest_t, s.app.latest_t());
}

/// The strips' curves, their share band and the time axis under them share their columns
/// (the y-tick column shifts all three alike): a run at day 10 of 30 ends its curves over
/// the axis' "10".
#[test]
fn the_strips_curves_end_over_their_time_axis_label() {
    for width in [80, 120, 200] {
        let mut s = session(width, 40, ColorMode::TrueColor);
        advance(&mut s, 240);
        key(&mut s, ' ');
        let t = text(buffer(&s));
        let lines: Vec<&str> = t.lines().collect();
        let axis = lines
            .iter()
            .find(|l| l.contains("t, days"))
            .expect("axis line");
        let col_of = |l: &str, pat: &str| l.find(pat).map(|b| l[..b].chars().count());
        // "10" centred on its column (its second digit).
        let ten = col_of(axis, " 10 ").expect("a tick at 10") + 2;
        // The probe panel's width: to its top right corner.
        let top = lines
            .iter()
            .find(|l| l.contains("probe x"))
            .expect("probe panel");
        let panel = col_of(top, "┐").expect("corner");
        let first = lines.iter().position(|l| l.contains("φ_n ")).expect("φ_n");
        let next = lines.iter().position(|l| l.contains("φ_v ")).expect("φ_v");
        let last_dot = lines[first..next]
            .iter()
            .flat_map(|l| {
                l.chars()
                    .enumerate()
                    .take(panel)
                    .filter(|(_, c)| ('\u{2801}'..='\u{28ff}').contains(c))
                    .map(|(i, _)| i)
            })
            .max()
            .expect("a curve");
        assert!(
            last_dot.abs_diff(ten) <= 1,
            "{width}: the curve ends at {last_dot}, the 10 is at {ten}\n{t}"
        );
    }
}

/// A preset from a file: the bookmarks' lesson names the preset file `w` wrote beside it,
/// under the free name it took when its own was taken.
#[test]
fn a_bookmarks_lesson_names_the_preset_file_as_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut preset = small(presets::DEFAULT_PRESET);
    preset.name = "mine".into();
    let mut s = session_with(
        preset,
        100,
        30,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    advance(&mut s, 30);
    key(&mut s, ' ');
    key(&mut s, 'm');
    key(&mut s, 'w');
    key(&mut s, 'w');
    for (lesson, preset) in [
        ("mine-lesson.toml", "mine.toml"),
        ("mine-lesson-2.toml", "mine-2.toml"),
    ] {
        let text = std::fs::read_to_string(dir.path().join(lesson)).unwrap();
        assert!(text.contains(&format!("preset = \"{preset}\"")), "{text}");
        let l = poromix::lesson::load(&dir.path().join(lesson).to_string_lossy()).unwrap();
        assert_eq!(l.scenes[0].preset.params, s.app.params);
    }
}

/// c_thr is named on the c strip and, where the legend has room, on the c heatmap's legend.
#[test]
fn c_thr_is_named_on_the_c_strip_and_the_c_legend() {
    let mut s = session(160, 40, ColorMode::TrueColor);
    advance(&mut s, 48);
    key(&mut s, ' ');
    for _ in 0..3 {
        key(&mut s, 'h');
    }
    assert_eq!(s.app.field, Field::C);
    let t = text(buffer(&s));
    assert!(
        t.contains("c_thr 25.0 % sat ") && t.contains("· c_thr 25.0 % sat"),
        "{t}"
    );
}

/// `a` refused by the worker (the run is at its end) brings the panel back with the edits,
/// as a refused key keeps them: Enter then restarts with the edited value.
#[test]
fn a_refused_continue_keeps_the_panel_and_its_edits() {
    let mut p = small(presets::DEFAULT_PRESET);
    p.params.time.end_days = 0.25;
    let mut s = session_with(
        p,
        120,
        40,
        ColorMode::TrueColor,
        tempfile::tempdir().unwrap().keep(),
    );
    advance(&mut s, 12);
    assert_eq!(s.app.run, RunState::Finished);
    key(&mut s, 'e');
    select_knob(&mut s, "cells.k_g");
    press(&mut s, KeyCode::Left);
    key(&mut s, 'a');
    advance(&mut s, 1);
    let said = s.app.message.as_ref().unwrap();
    assert!(said.error, "{}", said.text);
    assert!(
        said.text.contains("cannot continue: the run is at its end"),
        "{}",
        said.text
    );
    let poromix::explorer::overlays::Overlay::Params(ed) = &s.app.display.overlay else {
        panic!("the panel closed: {}", text(buffer(&s)));
    };
    assert_eq!(ed.params.cells.k_g, 1e-6, "the edit is kept");
    press(&mut s, KeyCode::Enter);
    assert_eq!(s.app.params.cells.k_g, 1e-6);
    assert_eq!(step(&s), 0);
}

/// The panel's `a` at day 7 with T_b = 100 mPa and V_b = 50 µm/s: the run goes on from its
/// state (no restart), the change is a protocol step marked on both time axes, and the
/// saved probe.csv is that of `poromix run` of the same protocol in a preset; `w` writes
/// a preset that runs it again.
#[test]
fn continuing_live_is_a_protocol_step_that_run_reproduces_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let preset = presets::builtin("static-ic1-kg2-csat").unwrap();
    let mut s = session_with(
        preset.clone(),
        120,
        40,
        ColorMode::TrueColor,
        dir.path().to_path_buf(),
    );
    advance(&mut s, 168);
    assert_eq!(step(&s), 168);
    let epoch = s.app.control.epoch;
    key(&mut s, 'e');
    select_knob(&mut s, "culture.traction");
    // From 0, → goes to the ladder's lowest rung and 12 more reach the paper's 1.0
    // dyne/cm² (the ladder of ×1.5 through the seed), likewise 5e-3 cm/s for V_b.
    for _ in 0..13 {
        press(&mut s, KeyCode::Right);
    }
    press(&mut s, KeyCode::Down);
    for _ in 0..13 {
        press(&mut s, KeyCode::Right);
    }
    key(&mut s, 'a');
    assert_eq!(s.app.control.epoch, epoch, "no restart");
    let p = &s.app.params;
    assert_eq!(p.culture.traction, 0.0, "the values at t = 0 stay");
    assert_eq!(p.protocol.len(), 1);
    assert_eq!(p.protocol[0].day, 7.0);
    let in_force = s.app.in_force();
    assert_eq!(
        (in_force.culture.traction, in_force.culture.inflow_velocity),
        (0.0, 0.0),
        "not applied before the next step"
    );
    let said = s.app.message.as_ref().unwrap();
    assert!(!said.error, "{}", said.text);
    assert!(said.text.contains("continued from day 7"), "{}", said.text);
    advance(&mut s, 24);
    assert_eq!(step(&s), 192);
    let in_force = s.app.in_force();
    assert_eq!(
        (in_force.culture.traction, in_force.culture.inflow_velocity),
        (1.0, 5e-3)
    );
    // The change is marked on the heatmap's and the strips' time axes, its keys said.
    let screen = text(buffer(&s));
    assert_eq!(screen.matches('◆').count(), 3, "{screen}");
    assert!(screen.contains("◆ day 7: T_b, V_b"), "{screen}");
    assert!(
        screen.contains("what-if: from day 7: T_b 0 → 0.1 Pa, V_b 0 → 50 µm/s"),
        "{screen}"
    );
    advance(&mut s, 600);
    assert_eq!(s.app.run, RunState::Finished);
    key(&mut s, 's');
    let saved = dir.path().join(format!("{}-step720", s.app.file_stem()));
    // The same protocol in a preset, run headless.
    let file = dir.path().join("static-then-perfused.toml");
    std::fs::write(
        &file,
        "[[protocol]]\nday = 7\nset = { \"culture.traction\" = 1.0, \"culture.inflow_velocity\" = 5e-3 }\n",
    )
    .unwrap();
    let headless = dir.path().join("headless");
    crate::common::poromix()
        .args(["run", file.to_str().unwrap(), "--out"])
        .arg(&headless)
        .assert()
        .success();
    for f in ["probe.csv", "fields.csv"] {
        assert_eq!(
            std::fs::read_to_string(saved.join(f)).unwrap(),
            std::fs::read_to_string(headless.join(f)).unwrap(),
            "{f}"
        );
    }
    // `s` saved the protocol as applied in the run's summary.
    let summary = poromix::artifacts::summary::Summary::read(&saved.join("summary.json")).unwrap();
    assert_eq!(summary.protocol.len(), 1);
    assert_eq!(
        (summary.protocol[0].step, summary.protocol[0].t_days),
        (168, 7.0)
    );
    // `w` writes a preset whose run is the same again (and with a bookmark, a lesson whose
    // scene runs that preset file, protocol included).
    key(&mut s, 'm');
    key(&mut s, 'w');
    let lesson = dir
        .path()
        .join(format!("{}-lesson.toml", s.app.file_stem()));
    let lesson = poromix::lesson::load(&lesson.to_string_lossy()).unwrap();
    assert_eq!(lesson.scenes[0].preset.params, s.app.params);
    let written = dir.path().join(format!("{}.toml", s.app.file_stem()));
    let again = presets::load(written.to_str().unwrap()).unwrap();
    assert_eq!(again.params.protocol, s.app.params.protocol);
    assert_eq!(again.params, s.app.params);
    assert!(
        again.description.contains(
            "from day 7: culture.traction 0 → 1 dyne/cm², culture.inflow_velocity 0 → 5.000e-3 cm/s"
        ),
        "{}",
        again.description
    );
}

/// `--at` goes to both compared runs (as `--set` does), each heatmap marks its own run's
/// changes, a live `a` changes the main run only, and a baseline of a protocol run is kept
/// and drawn after a restart like any other.
#[test]
fn protocols_work_with_a_compared_run_and_a_baseline() {
    let mut preset = small("static-ic1-kg2-csat");
    preset.params.time.end_days = 3.0;
    let mut other = small("static-ic1-kg1-csat");
    other.params.time.end_days = 3.0;
    let at = poromix::model::overrides::parse_at("1.2:culture.traction=1.0").unwrap();
    let app = App::new(
        preset,
        Options {
            compare: Some(other),
            sets: vec![at],
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let mut s = running(app, 120, 40);
    advance(&mut s, 36);
    let b = s.app.compare.as_ref().unwrap();
    assert_eq!(b.params.protocol.len(), 1, "the --at applies to B too");
    assert_eq!(b.history.changes.len(), 1);
    assert_eq!(s.app.history.changes.len(), 1);
    // Two heatmap axes and the strips' axis carry the mark, and the legend.
    let t = text(buffer(&s));
    assert_eq!(t.matches('◆').count(), 4, "{t}");
    assert!(t.contains("◆ day 1.2083: T_b"), "{t}");
    // A live change at day 1.5: the main run only.
    key(&mut s, 'e');
    select_knob(&mut s, "cells.k_g");
    press(&mut s, KeyCode::Left);
    key(&mut s, 'a');
    advance(&mut s, 12);
    assert_eq!(s.app.history.changes.len(), 2);
    assert_eq!(s.app.compare.as_ref().unwrap().history.changes.len(), 1);
    assert_eq!(s.app.params.protocol.len(), 2);
    assert_eq!(s.app.in_force().cells.k_g, 1e-6);
    // Kept as a baseline, then a restart: the ghost is there, the protocol replays.
    key(&mut s, 'b');
    assert!(s.app.display.baseline.is_some());
    key(&mut s, 'r');
    advance(&mut s, 48);
    assert!(s.app.display.baseline.is_some());
    assert_eq!(s.app.history.changes.len(), 2, "the live step replays");
    assert!(text(buffer(&s)).contains("base "), "the baseline's row");
    // Enter puts an edit at t = 0; a key the protocol sets again later is said to be.
    key(&mut s, 'e');
    select_knob(&mut s, "culture.traction");
    press(&mut s, KeyCode::Right);
    press(&mut s, KeyCode::Enter);
    let said = &s.app.message.as_ref().unwrap().text;
    assert!(
        said.contains("protocol step 1 (day 1.2) sets T_b again"),
        "{said}"
    );
    assert_eq!(s.app.params.culture.traction, 1.5);
    assert_eq!(s.app.params.protocol.len(), 2, "the protocol stays");
}

/// The heatmap legend's line of the screen (the one with the colour bar).
fn legend(s: &S) -> String {
    text(buffer(s))
        .lines()
        .find(|l| l.contains('▕') && !l.contains("share"))
        .map(|l| l.rsplit('│').nth(1).unwrap_or(l).trim().to_string())
        .unwrap_or_default()
}

/// The top of the range a legend says (`0 % ▕…▏ 2.00 % so far`: 2).
fn legend_top(legend: &str) -> f64 {
    let after = legend.split('▏').nth(1).unwrap_or("");
    after
        .split_whitespace()
        .next()
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

/// 1, 2 or 5 × 10^k.
fn is_step(v: f64) -> bool {
    let m = v / 10f64.powf(v.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().any(|s| (m - s).abs() < 1e-6)
}

/// The φ_n map's range moves only when its top crosses a 1, 2, 5 step: between
/// crossings a column once drawn keeps its colours, frame after frame, the newest one too.
#[test]
fn the_map_recolours_only_when_its_range_crosses_a_step() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    for _ in 0..4 {
        key(&mut s, 'h');
    }
    assert_eq!(s.app.field, Field::PhiN);
    advance(&mut s, 6);
    let map = s.app.screen.drawn.heatmap_map.unwrap();
    let per_column = s.app.params.time.end_days / f64::from(map.width);
    // The columns whose days had started by the frame before, the newest one (which fills
    // up) too: each column shows its first state.
    let done = |s: &S, t: f64| {
        let n = ((t / per_column + 1e-9).floor() as u16 + 1).min(map.width);
        cells(
            buffer(s),
            ratatui::layout::Rect::new(map.x, map.y, n, map.height),
        )
    };
    let mut last = legend(&s);
    let mut crossings = Vec::new();
    // To day 27 (at the end the range is the finished run's, said "whole run").
    for _ in 0..108 {
        let (t, last_cells) = (s.app.latest_t(), done(&s, s.app.latest_t()));
        advance(&mut s, 6);
        let (now, now_cells) = (legend(&s), done(&s, t));
        let top = legend_top(&now);
        assert!(is_step(top), "{now}");
        assert!(now.starts_with("0 % ▕") && now.ends_with("so far"), "{now}");
        if now == last {
            assert_eq!(now_cells, last_cells, "recoloured within a step: {now}");
        } else {
            assert!(top > legend_top(&last), "{last} → {now}");
            crossings.push(format!("{last}\n{now}"));
        }
        last = now;
    }
    // 30 days: φ_n grows past several steps, each crossing seen once.
    assert!(crossings.len() >= 2, "{crossings:?}");
    insta::assert_snapshot!("stepped_range_crossing", crossings[0]);
}

/// `L` locks the range where it is: the map holds it as the field grows past it, the
/// legend and the footer say locked; `L` again unlocks it.
#[test]
fn l_locks_the_range_and_the_footer_says_so() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    for _ in 0..4 {
        key(&mut s, 'h');
    }
    advance(&mut s, 24);
    let before = legend(&s);
    key(&mut s, 'L');
    let (lo, hi) = s.app.locked_range(Field::PhiN).expect("locked");
    assert_eq!(lo, 0.0);
    assert_eq!(hi, legend_top(&before));
    let t = text(buffer(&s));
    assert!(t.contains("L locked"), "{t}");
    assert!(legend(&s).ends_with("locked"), "{}", legend(&s));
    advance(&mut s, 480);
    // Past the locked top: still the same range.
    let top = s.app.history.range(Field::PhiN).unwrap().1;
    assert!(f64::from(top) * 100.0 > hi, "{top}");
    assert_eq!(legend_top(&legend(&s)), hi);
    // Other fields keep their own ranges.
    key(&mut s, 'h');
    assert!(!text(buffer(&s)).contains("L locked"));
    key(&mut s, 'H');
    key(&mut s, 'L');
    assert_eq!(s.app.locked_range(Field::PhiN), None);
    assert!(legend(&s).ends_with("so far"), "{}", legend(&s));
    assert!(!text(buffer(&s)).contains("L locked"));
    // A lesson's range: in the screen's units, the bottom below the top.
    assert!(s.app.lock_range(Field::PhiN, 3.0, 1.0).is_err());
    assert!(s.app.lock_range(Field::PhiN, 0.0, f64::NAN).is_err());
    s.app.lock_range(Field::PhiN, 0.0, 20.0).unwrap();
    key(&mut s, 'h');
    key(&mut s, 'H');
    assert!(legend(&s).contains("▏ 20.0 % locked"), "{}", legend(&s));
    s.app.unlock_range(Field::PhiN);
    // The share's range is 0 to 1 anyway.
    for _ in 0..4 {
        key(&mut s, 'H');
    }
    key(&mut s, 'L');
    assert_eq!(s.app.locked_range(Field::Xi), None);
}

/// What a frame of `app` writes to a terminal of `w` × `h` through the explorer's
/// writer (16 colours as SGR 30–37 / 90–97 in 16-colour mode).
fn written(app: &App, w: u16, h: u16) -> String {
    use poromix::explorer::sgr::Basic16;
    use ratatui::backend::CrosstermBackend;
    /// What is written, kept where the test reads it.
    #[derive(Clone, Default)]
    struct Tap(std::rc::Rc<std::cell::RefCell<Vec<u8>>>);
    impl std::io::Write for Tap {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            self.0.borrow_mut().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let tap = Tap::default();
    let basic16 = app.screen.colors.mode == ColorMode::Ansi16;
    let backend = CrosstermBackend::new(Basic16::new(tap.clone(), basic16));
    let mut t = Terminal::with_options(
        backend,
        ratatui::TerminalOptions {
            viewport: ratatui::Viewport::Fixed(ratatui::layout::Rect::new(0, 0, w, h)),
        },
    )
    .unwrap();
    t.draw(|f| {
        poromix::explorer::ui::render(app, f);
    })
    .unwrap();
    drop(t);
    String::from_utf8_lossy(&tap.0.borrow()).into_owned()
}

/// The SGR colour codes of `out`: each `ESC [ … m` sequence's parameters.
fn sgr_codes(out: &str) -> Vec<String> {
    out.split("\x1b[")
        .skip(1)
        .filter_map(|seq| {
            let end = seq.find(|c: char| !(c.is_ascii_digit() || c == ';'))?;
            (seq[end..].starts_with('m')).then(|| seq[..end].to_string())
        })
        .collect()
}

/// On 16 colours the terminal gets the basic SGR codes (30–37, 90–97 and their
/// backgrounds), never the 256-colour `38;5;N`; on 256 colours it gets `38;5;N` with N from
/// 16 (the cube and the grey ramp, not the terminal's own 16).
#[test]
fn each_mode_writes_its_own_colour_codes() {
    for theme in [
        poromix::explorer::Theme::Dark,
        poromix::explorer::Theme::Light,
        poromix::explorer::Theme::Projector,
    ] {
        let mut s = session(120, 36, ColorMode::Ansi16);
        s.app.screen.colors.theme = theme;
        advance(&mut s, 240);
        for _ in 0..2 {
            let out = written(&s.app, 120, 36);
            let codes = sgr_codes(&out);
            assert!(
                !out.contains("38;5;") && !out.contains("48;5;"),
                "{theme:?}"
            );
            let basic = |c: &str| {
                c.split(';').any(|p| {
                    matches!(
                        p.parse::<u32>(),
                        Ok(30..=37 | 40..=47 | 90..=97 | 100..=107)
                    )
                })
            };
            assert!(codes.iter().filter(|c| basic(c)).count() > 20, "{codes:?}");
            key(&mut s, 'h');
        }
    }
    let mut s = session(120, 36, ColorMode::Ansi256);
    advance(&mut s, 240);
    let out = written(&s.app, 120, 36);
    let indices: Vec<u32> = out
        .split("8;5;")
        .skip(1)
        .filter_map(|r| r.split([';', 'm']).next()?.parse().ok())
        .collect();
    assert!(
        indices.len() > 20 && indices.iter().all(|&i| i >= 16),
        "{indices:?}"
    );
}

/// The distinct colours of the screen outside the heatmap's map (the text, borders, the
/// legend's bar, the share band), one line each: a mode's palette as written.
fn palette(s: &S) -> String {
    let b = buffer(s);
    let map = s.app.screen.drawn.heatmap_map.unwrap_or_default();
    let mut seen = std::collections::BTreeSet::new();
    for y in 0..b.area.height {
        for x in 0..b.area.width {
            if map.contains(ratatui::layout::Position::new(x, y)) {
                continue;
            }
            let c = &b[(x, y)];
            seen.insert(format!("fg {} bg {}", color(c.fg), color(c.bg)));
        }
    }
    seen.into_iter().collect::<Vec<_>>().join("\n")
}

/// Each mode's palette on each field's screen: RGB, the 256-colour palette's cube and
/// greys, or the 16 named colours.
#[test]
fn each_colour_mode_has_its_palette() {
    for (mode, name) in [
        (ColorMode::TrueColor, "palette_truecolor"),
        (ColorMode::Ansi256, "palette_256"),
        (ColorMode::Ansi16, "palette_16"),
    ] {
        let mut s = session(120, 36, mode);
        advance(&mut s, 240);
        key(&mut s, ' ');
        let mut all = Vec::new();
        for field in ["share", "r/r̄", "p", "c", "φ_n"] {
            all.push(format!("{field}:\n{}", palette(&s)));
            key(&mut s, 'h');
        }
        // The 16 colours' maps: only the ramps' own few colours.
        if mode == ColorMode::Ansi16 {
            let map = s.app.screen.drawn.heatmap_map.unwrap();
            for (fg, bg, _) in cells(buffer(&s), map) {
                for c in [fg, bg] {
                    assert!(
                        poromix::explorer::theme::basic16_rgb(c).is_some() || c == Color::Reset,
                        "{c:?}"
                    );
                }
            }
        }
        insta::assert_snapshot!(name, all.join("\n\n"));
    }
}

/// `--ascii`: every screen in ASCII, with no `?` for a character it could not draw (the
/// only `?` are the help key's), the share named `aniso share` and r/r̄ `r/rbar`.
#[test]
fn ascii_screens_say_everything_in_ascii() {
    let mut s = session(120, 36, ColorMode::TrueColor);
    advance(&mut s, 240);
    key(&mut s, ' ');
    let questions = |s: &mut S| {
        s.app.ascii = false;
        s.draw().unwrap();
        let unicode = text(buffer(s)).matches('?').count();
        s.app.ascii = true;
        s.draw().unwrap();
        let t = text(buffer(s));
        assert!(t.is_ascii(), "{t}");
        assert_eq!(t.matches('?').count(), unicode, "{t}");
        t
    };
    let t = questions(&mut s);
    assert!(t.contains("aniso share") && t.contains("r/rbar"), "{t}");
    assert!(!t.contains("x(x, t)"), "{t}");
    for _ in 0..Field::ALL.len() {
        key(&mut s, 'h');
        questions(&mut s);
    }
    key(&mut s, 'h');
    let t = questions(&mut s);
    assert!(t.contains("r/rbar(x, t)"), "{t}");
    key(&mut s, 'v');
    questions(&mut s);
    key(&mut s, 'v');
    // Help, every page of it; the panel on every row; the picker.
    key(&mut s, '?');
    for _ in 0..40 {
        questions(&mut s);
        press(&mut s, KeyCode::PageDown);
        press(&mut s, KeyCode::Down);
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Esc);
    key(&mut s, 'e');
    for _ in 0..poromix::explorer::knobs::KNOBS.len() {
        questions(&mut s);
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Esc);
    key(&mut s, 'p');
    for _ in 0..presets::BUILTIN.len() {
        questions(&mut s);
        press(&mut s, KeyCode::Down);
    }
    press(&mut s, KeyCode::Esc);
    // A lesson's caption.
    let lesson = poromix::lesson::load("isotropy-front").unwrap();
    let mut l = lesson_session(lesson, 120, 36);
    for _ in 0..4 {
        let t = questions(&mut l);
        assert!(t.contains("scene"), "{t}");
        press(&mut l, KeyCode::PageDown);
        advance_until_paused(&mut l, 2000);
    }
}

/// The main screen's cells of the heatmap's map, as the last frame drew them: there and
/// with something drawn in them (not a frame drawn empty).
fn map_is_drawn(s: &S) -> bool {
    let Some(map) = s.app.screen.drawn.heatmap_map else {
        return false;
    };
    let b = buffer(s);
    map.height >= 2
        && (map.y..map.bottom()).any(|y| (map.x..map.right()).any(|x| b[(x, y)].symbol() != " "))
}

/// 80×24, the size of most terminals, is the first layout: every view of a run paused at
/// day 10 (the probe, each heatmap field, the profiles, the fractions on one axis, help,
/// the parameter panel), with the map drawn in each and nothing cut without a word.
#[test]
fn every_view_at_80x24() {
    let mut s = session(80, 24, ColorMode::NoColor);
    advance(&mut s, 240);
    key(&mut s, ' ');
    assert!(s.app.paused);
    for field in Field::ALL {
        assert_eq!(s.app.field, field);
        assert!(map_is_drawn(&s), "{field:?}");
        key(&mut s, 'h');
    }
    key(&mut s, 'v');
    key(&mut s, 'v');
    key(&mut s, 'a');
    key(&mut s, 'a');
    key(&mut s, '?');
    press(&mut s, KeyCode::Esc);
    key(&mut s, 'e');
    press(&mut s, KeyCode::Esc);
    // Mouse on: the footer says so.
    key(&mut s, 'M');
    assert!(text(buffer(&s)).contains("M mouse on"));
}

/// Two runs at 80×24: stacked while both heatmaps have room; lower, one at a time, `c`
/// swapping A's and B's, the key on the frame; a strip that has no row is named with the
/// key that shows it.
#[test]
fn two_runs_at_80x24_and_lower() {
    let app = App::new(
        small(presets::DEFAULT_PRESET),
        Options {
            colors: ColorMode::NoColor,
            compare: Some(small("perfused-ic1-kg2-csat")),
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let mut s = running(app, 80, 24);
    advance(&mut s, 240);
    key(&mut s, ' ');
    let t = text(buffer(&s));
    assert!(t.contains("A: static-ic1-kg2-csat") && t.contains("B: perfused-ic1-kg2-csat"));
    assert!(map_is_drawn(&s));
    // Six rows fewer: one heatmap, A's, then B's with `c`.
    resize(&mut s, 80, 18);
    let t = text(buffer(&s));
    assert!(t.contains("A: static-ic1-kg2-csat") && !t.contains("B: perfused"));
    assert!(t.contains("c: B's heatmap") && map_is_drawn(&s), "{t}");
    key(&mut s, 'c');
    let t = text(buffer(&s));
    assert!(t.contains("B: perfused-ic1-kg2-csat") && t.contains("c: A's heatmap"));
    assert!(map_is_drawn(&s));
    // The smallest screen, with a message in the header: the strips that have no row are
    // named.
    resize(&mut s, 80, 16);
    key(&mut s, 'M');
    let t = text(buffer(&s));
    assert!(t.contains("p, r/r̄ hidden · a shows all"), "{t}");
    key(&mut s, 'a');
    assert!(!text(buffer(&s)).contains(" hidden · "));
}

/// Every scene of every builtin lesson at 80×24 (question scenes asked and answered): the
/// caption's paragraphs whole in their panel, and each heatmap drawn (run B's too).
#[test]
fn every_builtin_lesson_scene_at_80x24() {
    for (name, _) in poromix::lesson::BUILTIN {
        let lesson = poromix::lesson::builtin(name).unwrap();
        let n = lesson.scenes.len();
        let mut s = lesson_session(lesson, 80, 24);
        for k in 0..n {
            if k > 0 {
                press(&mut s, KeyCode::PageDown);
            }
            let scene = s.app.lesson.as_ref().unwrap().lesson.scenes[k].clone();
            if scene.ask.is_some() {
                advance_until_paused(&mut s, 3000);
                press(&mut s, KeyCode::PageDown);
            }
            advance_until_paused(&mut s, 3000);
            assert!((s.app.latest_t() - scene.day).abs() < 0.05, "{name} {k}");
            let t = text(buffer(&s));
            // The caption's last words are on the screen: nothing was cut.
            let last: String = scene
                .caption
                .split_whitespace()
                .rev()
                .take(3)
                .collect::<Vec<_>>()
                .into_iter()
                .rev()
                .collect::<Vec<_>>()
                .join(" ");
            let flat = t
                .replace('│', " ")
                .split_whitespace()
                .collect::<Vec<_>>()
                .join(" ");
            assert!(
                flat.contains(&last),
                "{name} scene {}: {last:?} not in\n{t}",
                k + 1
            );
            assert!(map_is_drawn(&s), "{name} scene {}:\n{t}", k + 1);
            assert!(!t.contains(" hidden · "), "{name} scene {}:\n{t}", k + 1);
        }
    }
}

// Layouts drawn from a fixture: a fixed run of known fields, no solver, no masks. The
// sessions' keys act on the app as in a real session; the worker's commands go nowhere
// and its news is the fixture's ([`feed`]).

/// A driver with no worker: commands are dropped, no news comes.
struct Fixed;

impl Driver for Fixed {
    fn send(&mut self, _: SimCommand) {}
    fn next(&mut self) -> Option<Event> {
        None
    }
    fn try_next(&mut self) -> Option<Event> {
        None
    }
    fn next_timeout(&mut self, _: std::time::Duration) -> Waited {
        Waited::Closed
    }
}

type F = Session<TestBackend, Fixed>;

/// The fixture's states of a run of `params` to `days`, every 6 h (and at `days`), on 21
/// nodes: fields that are polynomials in x/L and t/T (T the run's end), `k` their tilt
/// (1 for the main run), so their values are the same bits everywhere.
fn fixture(params: &poromix::Params, days: f64, k: f64) -> Vec<Snapshot> {
    const N: usize = 21;
    let (l, end) = (params.domain.length_cm, params.time.end_days);
    let (c_ext, rbar) = (params.culture.c_ext, params.isotropy_threshold_strain());
    let dt_hours = params.time.dt_hours;
    let mut times: Vec<f64> = (0..)
        .map(|i| f64::from(i) * 0.25)
        .take_while(|t| *t < days - 1e-9)
        .collect();
    times.push(days);
    let mut aniso = [0.0; N];
    let mut last_t = 0.0;
    let mut last_xi = [1u8; N];
    let mut out = Vec::new();
    for &t in &times {
        let tau = t / end;
        let s = |i: usize| i as f64 / (N - 1) as f64;
        let of = |f: &dyn Fn(f64) -> f64| (0..N).map(|i| f(s(i))).collect::<Vec<f64>>();
        for (a, xi) in aniso.iter_mut().zip(last_xi) {
            *a += f64::from(1 - xi) * (t - last_t);
        }
        let phi = [
            of(&|s| 0.02 + 0.08 * tau * (0.5 + s) * k),
            of(&|s| 0.05 + 0.1 * tau * s),
            of(&|s| 0.03 * (1.0 + tau * (1.0 - s))),
            of(&|s| 0.1 + 0.2 * tau * s * s * k),
        ];
        let phi_fl: Vec<f64> = (0..N)
            .map(|i| 1.0 - phi[0][i] - phi[1][i] - phi[2][i] - phi[3][i])
            .collect();
        let r = of(&|s| rbar * (0.4 + 2.4 * s * tau * k));
        let xi: Vec<u8> = r.iter().map(|&r| u8::from(r < rbar)).collect();
        let c = of(&|s| c_ext * (1.0 - 0.7 * (1.0 - s) * tau * k));
        let p = of(&|s| -200.0 * s * (1.0 - s) * tau * k);
        let u = of(&|s| 0.001 * l * s * tau);
        // The mesh is material for finite strain (x = X + u), fixed for small (X = x − u).
        let mesh = of(&|s| s * l);
        let moved: Vec<f64> = mesh.iter().zip(&u).map(|(m, u)| m + u).collect();
        let finite = params.mechanics.kinematics == Kinematics::Finite;
        let (x, x_material) = if finite {
            (moved, mesh)
        } else {
            let back = mesh.iter().zip(&u).map(|(m, u)| m - u).collect();
            (mesh, back)
        };
        let j = N / 2;
        let step = (t * 24.0 / dt_hours).round() as u64;
        out.push(Snapshot {
            t_days: t,
            step,
            finite,
            x,
            x_material,
            u: u.clone(),
            probe: Probe {
                node: j,
                x_cm: l / 2.0,
                phi: [phi[0][j], phi[1][j], phi[2][j], phi[3][j]],
                phi_fl: phi_fl[j],
                c: c[j],
                p: p[j],
                u: u[j],
                r: r[j],
                xi: xi[j],
                anisotropic_days: aniso[j],
            },
            p,
            c,
            phi,
            phi_fl,
            r,
            xi: xi.clone(),
            anisotropic_days: aniso.to_vec(),
            max_strain: 0.001 * tau,
            max_strain_x_cm: l / 2.0,
            report: (step > 0).then_some(poromix::sim::StepReport {
                iterations: 4,
                total_iterations: 4,
                converged: true,
                increment: 1e-9,
                substeps: 1,
                min_dt_s: dt_hours * 3600.0,
                ..Default::default()
            }),
            ..Default::default()
        });
        last_t = t;
        last_xi.copy_from_slice(&xi);
    }
    out
}

/// Hands the app the fixture's run to `days` (and the compared run's, tilted, if any),
/// as news of the current run.
fn feed(s: &mut F, days: f64) {
    let epoch = s.app.control.epoch;
    let after = |t: Option<f64>| move |x: &Snapshot| t.is_none_or(|t| x.t_days > t + 1e-9);
    let mut snapshots = fixture(&s.app.params, days, 1.0);
    snapshots.retain(after(s.app.latest.as_ref().map(|l| l.t_days)));
    s.handle(Event::Sim(SimEvent::Update { epoch, snapshots }))
        .expect("draw");
    if let Some(c) = &s.app.compare {
        let mut snapshots = fixture(&c.params, days, 0.5);
        let newest = c.history.curves.t_days.last().copied();
        snapshots.retain(after(newest));
        s.handle(Event::Sim(SimEvent::Compare {
            epoch,
            snapshots,
            stopped: None,
        }))
        .expect("draw");
    }
}

/// A session of `app` on a `w` × `h` screen with no worker.
fn fixed(app: App, w: u16, h: u16) -> F {
    let mut s = Session::new(
        Terminal::new(TestBackend::new(w, h)).expect("test terminal"),
        app,
        Fixed,
    );
    s.run().expect("session");
    s
}

/// A session of the default preset (small) in `colors`, with no worker.
fn fixed_default(w: u16, h: u16, colors: ColorMode) -> F {
    let app = App::new(
        small(presets::DEFAULT_PRESET),
        Options {
            colors,
            out_dir: PathBuf::from("out"),
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    fixed(app, w, h)
}

fn fpress(s: &mut F, code: KeyCode) {
    s.handle(Event::Key(KeyEvent::new(code, KeyModifiers::NONE)))
        .expect("draw");
}

fn fkey(s: &mut F, c: char) {
    fpress(s, KeyCode::Char(c));
}

fn fresize(s: &mut F, w: u16, h: u16) {
    s.terminal.backend_mut().resize(w, h);
    s.handle(Event::Resize(w, h)).expect("draw");
}

fn ftext(s: &F) -> String {
    text(s.terminal.backend().buffer())
}

fn fscreen(s: &F) -> String {
    let b = s.terminal.backend().buffer();
    format!(
        "{}\n{}",
        text(b),
        styles(b, 0, 0, b.area.width, b.area.height)
    )
}

#[test]
fn the_fixture_is_a_run_the_app_takes_as_news() {
    let mut s = fixed_default(80, 24, ColorMode::NoColor);
    feed(&mut s, 10.0);
    assert_eq!(s.app.latest_t(), 10.0);
    assert_eq!(s.app.history.curves.len(), 41);
    // It goes anisotropic from the fluid side as it grows.
    let last = s.app.history.rows.last().unwrap();
    assert!(last.fields[Field::Xi.index()][20] > 0.0);
    assert_eq!(last.fields[Field::Xi.index()][0], 0.0);
}

/// The heatmap's cells in colour, ξ's share and φ_n, of the fixture at day 20.
#[test]
fn heatmap_cells_from_the_fixture() {
    let mut s = fixed_default(100, 30, ColorMode::TrueColor);
    feed(&mut s, 20.0);
    let b = s.terminal.backend().buffer();
    let (x, y) = find(b, "anisotropic share (1 − ξ) · h").expect("heatmap title");
    // The map region: below the title, right of the axis labels.
    let region = |s: &F| {
        let b = s.terminal.backend().buffer();
        styles(b, x + 6, y + 1, b.area.width - x - 7, 22)
    };
    insta::assert_snapshot!("heatmap_xi", region(&s));
    while s.app.field != Field::PhiN {
        fkey(&mut s, 'h');
    }
    insta::assert_snapshot!("heatmap_phi_n", region(&s));
}

/// The parameter panel over the fixture: a value stopped at its bound, values that cannot
/// run together, a choice of the last rows.
#[test]
fn the_panel_over_the_fixture() {
    let mut s = fixed_default(90, 30, ColorMode::TrueColor);
    feed(&mut s, 0.25);
    fkey(&mut s, 'e');
    for _ in 0..6 {
        fpress(&mut s, KeyCode::Left);
    }
    insta::assert_snapshot!("panel_stops_at_the_bound", ftext(&s));
    for _ in 0..6 {
        fpress(&mut s, KeyCode::Down);
    }
    for _ in 0..198 {
        fpress(&mut s, KeyCode::Right);
    }
    fpress(&mut s, KeyCode::Down);
    for _ in 0..3 {
        fpress(&mut s, KeyCode::Right);
    }
    insta::assert_snapshot!("panel_invalid", ftext(&s));
    fpress(&mut s, KeyCode::Esc);
    fresize(&mut s, 100, 40);
    fkey(&mut s, 'e');
    for _ in 0..4 {
        fpress(&mut s, KeyCode::Up);
    }
    fpress(&mut s, KeyCode::Right);
    insta::assert_snapshot!("panel_choices", ftext(&s));
}

/// Every view at 80×24 of the fixture paused at day 10 (the probe, each heatmap field, the
/// profiles, the fractions on one axis, help, the parameter panel).
#[test]
fn every_view_at_80x24_from_the_fixture() {
    let mut s = fixed_default(80, 24, ColorMode::NoColor);
    feed(&mut s, 10.0);
    fkey(&mut s, ' ');
    insta::assert_snapshot!("at_80x24_probe", ftext(&s));
    for field in Field::ALL {
        assert_eq!(s.app.field, field);
        if field != Field::Xi {
            insta::assert_snapshot!(
                format!("at_80x24_field_{}", format!("{field:?}").to_lowercase()),
                ftext(&s)
            );
        }
        fkey(&mut s, 'h');
    }
    fkey(&mut s, 'v');
    insta::assert_snapshot!("at_80x24_profiles", ftext(&s));
    fkey(&mut s, 'v');
    fkey(&mut s, 'a');
    insta::assert_snapshot!("at_80x24_one_axis", ftext(&s));
    fkey(&mut s, 'a');
    fkey(&mut s, '?');
    insta::assert_snapshot!("at_80x24_help", ftext(&s));
    fpress(&mut s, KeyCode::Esc);
    fkey(&mut s, 'e');
    insta::assert_snapshot!("at_80x24_panel", ftext(&s));
    fpress(&mut s, KeyCode::Esc);
    fkey(&mut s, 'p');
    insta::assert_snapshot!("picker", ftext(&s));
}

/// Two runs of the fixture at 80×24 and lower: stacked, one heatmap at a time (B's with
/// `c`), strips hidden on the smallest screen; at 120×40 side by side.
#[test]
fn two_runs_from_the_fixture() {
    let app = App::new(
        small(presets::DEFAULT_PRESET),
        Options {
            colors: ColorMode::NoColor,
            compare: Some(small("perfused-ic1-kg2-csat")),
            ..Options::default()
        },
    )
    .with_presets(small_presets());
    let mut s = fixed(app, 80, 24);
    feed(&mut s, 10.0);
    fkey(&mut s, ' ');
    insta::assert_snapshot!("at_80x24_compare", ftext(&s));
    fresize(&mut s, 80, 18);
    fkey(&mut s, 'c');
    insta::assert_snapshot!("at_80x18_compare_b", ftext(&s));
    fresize(&mut s, 80, 16);
    fkey(&mut s, 'M');
    insta::assert_snapshot!("at_80x16_hidden_strips", ftext(&s));
    fkey(&mut s, 'M');
    fresize(&mut s, 120, 40);
    fkey(&mut s, 'c');
    insta::assert_snapshot!("compare_120x40", ftext(&s));
    fresize(&mut s, 200, 50);
    fkey(&mut s, 'i');
    insta::assert_snapshot!("compare_independent_ticks_200x50", ftext(&s));
}

/// The fixture's screens at other sizes, in colour, in the themes, with the cursor, a
/// baseline, a locked range and a log scale.
#[test]
fn screens_from_the_fixture() {
    let mut s = fixed_default(80, 24, ColorMode::TrueColor);
    insta::assert_snapshot!("start_80x24", ftext(&s));
    feed(&mut s, 10.0);
    insta::assert_snapshot!("running_10_days", fscreen(&s));
    fresize(&mut s, 140, 40);
    insta::assert_snapshot!("large_140x40", ftext(&s));
    fresize(&mut s, 40, 10);
    insta::assert_snapshot!("too_small", ftext(&s));
    fresize(&mut s, 200, 50);
    insta::assert_snapshot!("wide_200x50", ftext(&s));
    fresize(&mut s, 80, 24);
    for _ in 0..10 {
        fpress(&mut s, KeyCode::Left);
    }
    insta::assert_snapshot!("cursor_at_day_5", fscreen(&s));
    fpress(&mut s, KeyCode::End);
    fkey(&mut s, 't');
    insta::assert_snapshot!("light_theme_80x24", fscreen(&s));
    fkey(&mut s, 't');
    insta::assert_snapshot!("projector_theme_80x24", fscreen(&s));
    fkey(&mut s, 't');
    // A baseline: the run kept, then a tilted one over it.
    fkey(&mut s, 'b');
    fkey(&mut s, 'r');
    let epoch = s.app.control.epoch;
    let snapshots = fixture(&s.app.params, 10.0, 0.6);
    s.handle(Event::Sim(SimEvent::Update { epoch, snapshots }))
        .expect("draw");
    fkey(&mut s, 'v');
    insta::assert_snapshot!("profiles_day_10_with_baseline", fscreen(&s));
    fkey(&mut s, 'v');
    fkey(&mut s, 'a');
    insta::assert_snapshot!("shared_axis_with_baseline", fscreen(&s));
    fkey(&mut s, 'a');
    // φ_n on a log scale, then its range locked.
    while s.app.field != Field::PhiN {
        fkey(&mut s, 'h');
    }
    fkey(&mut s, 'l');
    insta::assert_snapshot!("heatmap_phi_n_log", fscreen(&s));
    fkey(&mut s, 'l');
    fkey(&mut s, 'L');
    insta::assert_snapshot!("locked_range", fscreen(&s));
}

/// Every scene of every builtin lesson at 80×24 with the fixture's run to the scene's day
/// (question scenes asked at t = 0, then answered).
#[test]
fn every_builtin_lesson_scene_at_80x24_from_the_fixture() {
    for (name, _) in poromix::lesson::BUILTIN {
        let mut lesson = poromix::lesson::builtin(name).unwrap();
        for scene in &mut lesson.scenes {
            scene.preset.params.domain.elements = 20;
            if let Some(c) = &mut scene.compare {
                c.params.domain.elements = 20;
            }
        }
        let n = lesson.scenes.len();
        let first = lesson.scenes[0].preset.clone();
        let app = App::new(
            first,
            Options {
                lesson: Some(lesson),
                paused: true,
                ..Options::default()
            },
        )
        .with_presets(small_presets());
        let mut s = fixed(app, 80, 24);
        for k in 0..n {
            if k > 0 {
                fpress(&mut s, KeyCode::PageDown);
            }
            let scene = s.app.lesson.as_ref().unwrap().lesson.scenes[k].clone();
            if scene.ask.is_some() {
                feed(&mut s, 0.0);
                insta::assert_snapshot!(format!("at_80x24_{name}_{}_ask", k + 1), ftext(&s));
                fpress(&mut s, KeyCode::PageDown);
            }
            feed(&mut s, scene.day);
            assert!(s.app.run_to.is_none(), "{name} {k}");
            insta::assert_snapshot!(format!("at_80x24_{name}_{}", k + 1), ftext(&s));
        }
    }
}

/// `y`: the footer shows the screen's share string, whole, in lines of the screen's width,
/// and the file the header names holds it; it opens to this run's parameters, field and
/// day. The next key puts the keys back.
#[test]
fn y_shows_the_share_string_in_the_footer_and_writes_it() {
    let dir = tempfile::tempdir().unwrap();
    // A builtin, unchanged: carried by its name (a preset file's whole text may not fit the
    // four lines, and ends in `…`; its file has it whole).
    let mut s = session_with(
        presets::builtin(presets::DEFAULT_PRESET).unwrap(),
        80,
        24,
        ColorMode::NoColor,
        dir.path().to_path_buf(),
    );
    key(&mut s, 'h');
    advance(&mut s, 30);
    key(&mut s, ' ');
    key(&mut s, 'y');
    let screen = text(buffer(&s));
    let lines: Vec<&str> = screen.lines().collect();
    let footer: String = lines
        .iter()
        .skip_while(|l| !l.starts_with("pmx1:"))
        .map(|l| l.trim_end())
        .collect();
    let written: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(written.len(), 1, "{written:?}");
    let path = written[0].as_ref().unwrap().path();
    let file = std::fs::read_to_string(&path).unwrap();
    assert_eq!(file.trim(), footer, "{screen}");
    // The header names the file (as far as the width goes).
    let named = format!("wrote {}", path.display());
    assert!(
        lines.iter().any(|l| {
            let l = l.trim_end().trim_end_matches('…');
            l.len() > 20 && (l.starts_with(&named) || named.starts_with(l))
        }),
        "{screen}"
    );
    let o = poromix::explorer::share::open_text(&footer).unwrap();
    assert_eq!(o.params, s.app.params);
    assert_eq!(o.field, s.app.field);
    assert_eq!(o.share.t, Some(s.app.latest_t()));
    key(&mut s, 'h');
    assert!(!text(buffer(&s)).contains("pmx1:"));
}
