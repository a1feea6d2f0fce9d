//! The view: a pure function of the [`App`], one module per panel.

mod charts;
mod footer;
mod header;
mod heatmap;
pub mod help;
mod params;
mod picker;
mod profiles;
pub mod units;

use super::app::{App, Overlay, View};
use super::theme::Palette;
use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::text::Line;
use ratatui::widgets::{Block, Borders, Paragraph, Wrap};

/// From this width on (columns) the probe, the profiles and the heatmap show side by side.
pub const WIDE: u16 = 180;

/// Smallest usable terminal width, columns.
pub const MIN_WIDTH: u16 = 60;
/// Smallest usable terminal height, rows.
pub const MIN_HEIGHT: u16 = 16;

/// Draws the whole explorer.
pub fn render(app: &App, frame: &mut Frame) {
    let area = frame.area();
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT {
        too_small(frame, area);
        return;
    }
    let a = areas(app, area);
    header::render(app, frame, a.header);
    if let Some(probe) = a.probe {
        charts::render(app, frame, probe);
    }
    if let Some(profile) = a.profiles {
        profiles::render(app, frame, profile);
    }
    heatmap::render(app, frame, a.heatmap);
    footer::render(app, frame, a.footer);
    if app.ascii {
        asciify_braille(frame.buffer_mut(), area);
    }
    match &app.overlay {
        Overlay::None => {}
        Overlay::Help(scroll) => help::render(app, *scroll, frame, area),
        Overlay::Params(ed) => params::render(app, ed, frame, area),
        Overlay::Picker(sel) => picker::render(app, *sel, frame, area),
    }
}

/// Where the panels go on a screen of `area` (the one layout that drawing and the mouse
/// both use).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Areas {
    /// The header.
    pub header: Rect,
    /// The probe strips, when shown.
    pub probe: Option<Rect>,
    /// The profiles, when shown.
    pub profiles: Option<Rect>,
    /// The heatmap panel.
    pub heatmap: Rect,
    /// The footer.
    pub footer: Rect,
}

/// The layout of [`render`].
pub fn areas(app: &App, area: Rect) -> Areas {
    let header_h = header::height(app, area.width);
    let footer_h = footer::height(area.width);
    let [top, body, bottom] = Layout::vertical([
        Constraint::Length(header_h),
        Constraint::Min(0),
        Constraint::Length(footer_h),
    ])
    .areas(area);
    let (probe, profiles, heatmap) = if area.width >= WIDE {
        // Room for all three: the probe over time, the profiles over x, the heatmap.
        let [probe, profile, map] = Layout::horizontal([Constraint::Fill(1); 3]).areas(body);
        (Some(probe), Some(profile), map)
    } else {
        let charts_w = if area.width >= 140 {
            area.width * 2 / 5
        } else {
            area.width / 2
        };
        let [left, right] =
            Layout::horizontal([Constraint::Length(charts_w), Constraint::Min(0)]).areas(body);
        match app.view {
            View::Probe => (Some(left), None, right),
            View::Profiles => (None, Some(left), right),
        }
    };
    Areas {
        header: top,
        probe,
        profiles,
        heatmap,
        footer: bottom,
    }
}

/// The cells of the heatmap's (x, t) map on a screen of `area`, if it is drawn.
pub fn heatmap_map(app: &App, area: Rect) -> Option<Rect> {
    if area.width < MIN_WIDTH || area.height < MIN_HEIGHT || app.overlay != Overlay::None {
        return None;
    }
    heatmap::map_area(areas(app, area).heatmap)
}

/// `--ascii`: every braille cell of the curves becomes `*` (or a space when blank), for
/// fonts without braille.
fn asciify_braille(buf: &mut ratatui::buffer::Buffer, area: Rect) {
    for y in area.top()..area.bottom() {
        for x in area.left()..area.right() {
            let Some(cell) = buf.cell_mut((x, y)) else {
                continue;
            };
            let braille = cell
                .symbol()
                .chars()
                .next()
                .filter(|ch| ('\u{2800}'..='\u{28ff}').contains(ch));
            if let Some(ch) = braille {
                cell.set_symbol(if ch == '\u{2800}' { " " } else { "*" });
            }
        }
    }
}

fn too_small(frame: &mut Frame, area: Rect) {
    let text = vec![
        Line::from("poromix explorer"),
        Line::from(format!(
            "terminal too small: {}×{}, need at least {MIN_WIDTH}×{MIN_HEIGHT}",
            area.width, area.height
        )),
        Line::from("enlarge it, or press q to quit"),
    ];
    frame.render_widget(Paragraph::new(text).wrap(Wrap { trim: true }), area);
}

/// A rectangle of at most `w`×`h` centred in `area`.
/// The bordered, titled frame every panel and popup is drawn in.
pub(crate) fn panel<'a>(c: Palette, title: impl Into<Line<'a>>) -> Block<'a> {
    Block::new()
        .borders(Borders::ALL)
        .border_style(c.border())
        .title(title)
}

pub(crate) fn centered(area: Rect, w: u16, h: u16) -> Rect {
    let w = w.min(area.width);
    let h = h.min(area.height);
    Rect {
        x: area.x + (area.width - w) / 2,
        y: area.y + (area.height - h) / 2,
        width: w,
        height: h,
    }
}

/// A number in few characters: plain when moderate, else scientific.
pub fn num(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// `s` cut to at most `n` characters (with an ellipsis when cut).
pub(crate) fn fit(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else if n == 0 {
        String::new()
    } else {
        let mut t: String = s.chars().take(n - 1).collect();
        t.push('…');
        t
    }
}
