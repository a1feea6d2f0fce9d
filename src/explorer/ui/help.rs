//! `?`: what the variables are, what the isotropy switch does, which paper figures the
//! preset reproduces, and every key.

use super::super::app::App;
use super::super::keymap::KEYMAP;
use super::centered;
use crate::model::schema::Key;
use crate::model::units;

/// c_thr, which the help quotes.
const C_THR: Key = Key::named("oxygen.c_thr");
use crate::model::units::num;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Clear, Paragraph, Wrap};

/// The help's lines.
fn lines(app: &App) -> Vec<Line<'static>> {
    let c = app.screen.colors;
    let bold = Style::new().add_modifier(Modifier::BOLD);
    let h = |s: &'static str| Line::styled(s, c.key());
    let mut lines = vec![
        Line::from(vec![
            Span::styled("Preset ", bold),
            Span::raw(app.preset.name.clone()),
            Span::raw(if app.is_what_if() { " (what-if)" } else { "" }),
        ]),
        Line::from(units::plain(&app.preset.description)),
        Line::from(vec![
            // A what-if is not the paper's run: the figures are its base's.
            Span::styled(
                if app.is_what_if() {
                    "Paper figures of the base preset: "
                } else {
                    "Paper figures: "
                },
                bold,
            ),
            Span::raw(if app.preset.figures.is_empty() {
                "none given".to_string()
            } else {
                app.preset.figures.join(", ")
            }),
            Span::raw(" (Lelli, Sacco, Causin, Raimondi, Part II)"),
        ]),
        Line::from(""),
        h("Variables"),
        Line::from(
            "φ_n, φ_v, φ_q: volume fractions of proliferating, synthesising and quiescent cells",
        ),
        Line::from(
            "φ_ECM: extracellular matrix; φ_fl = 1 − (φ_n + φ_v + φ_q + φ_ECM) is the fluid",
        ),
        Line::from(format!(
            "c: dissolved O₂ in % sat, % of the saturation c_sat = {} g/cm³ (hypoxia below \
             c_thr = {} {})",
            num(app.params.oxygen.c_sat),
            C_THR.shown_value(&app.params),
            C_THR.shown(&app.params).1
        )),
        Line::from("p: fluid pressure, Pa; u: solid displacement, cm"),
        Line::from("x = 0 is the scaffold wall, x = L the interface with the culture fluid;"),
        Line::from("the curves follow the probe node nearest x = L/2."),
        Line::from(""),
        h("The isotropy switch ξ and its anisotropic share 1 − ξ"),
        Line::from("r = |φ_s ∂u/∂x − g_n φ_n| compares the solid strain with the growth strain."),
        Line::from(format!(
            "ξ = 1 (isotropic) while r ≤ r̄ = ({} Pa)/μ; ξ = 0 (anisotropic) above it.",
            Key::named("mechanics.isotropy_threshold").shown_value(&app.params)
        )),
        Line::from("Anisotropic: quiescent cells return to proliferation (q→n) and synthesising"),
        Line::from("cells become quiescent (v→q). Isotropic: quiescent cells synthesise (q→v)."),
        Line::from(
            "Perfusion loads the construct, so perfused runs are anisotropic from the start.",
        ),
        Line::from("The anisotropic share (1 − ξ) heatmap shows the share of each interval spent"),
        Line::from("anisotropic: isotropic colour at 0, anisotropic at 1, light between (a switch"),
        Line::from(
            "flipping back and forth); the probe's share is the aniso band under its curves.",
        ),
        Line::from("The g*(φ_v+φ_q+φ_ECM)/r̄ heatmap: the growth strain of the cells that do not"),
        Line::from(format!(
            "divide and of the matrix, over r̄. Unloaded, r/r̄ is H_B/H_A = {:.2} times it:",
            crate::model::laws::growth_modulus(&app.params.mechanics)
                / crate::model::laws::oedometric_modulus(&app.params.mechanics)
        )),
        Line::from("φ_n's own growth strain cancels out of r."),
        Line::from(""),
        h("Units"),
        Line::from(
            "Every screen shows volume fractions in %, O₂ in % sat, stresses and pressure in Pa",
        ),
        Line::from(
            "(1 Pa = 10 dyne/cm²), speeds in µm/s, time in days and the time step in hours;",
        ),
        Line::from(
            "rates stay in 1/s, as the paper gives them. Preset files keep CGS (dyne/cm², g/cm³,",
        ),
        Line::from("cm/s): the panel (e) shows each key as a file has it under its rows."),
        Line::from(""),
        h("Heatmap"),
        Line::from(
            "time grows to the right over [0, T_end], x = 0 at the bottom, x = L at the top;",
        ),
        Line::from("the legend gives the colours and the range: the share 0 to 1, r/r̄ on a log"),
        Line::from(
            "scale over 0.01 to 100 (blue below the switch at 1, orange above), c from 0 to c_ext,",
        ),
        Line::from(
            "p ±m and the fractions 0 to m, m the largest so far rounded up to 1, 2 or 5 × 10^k",
        ),
        Line::from("(the colours change only when m steps); L locks the range where it is."),
        Line::from(""),
        h("Protocols"),
        Line::from(
            "A ◆ on a time axis marks a protocol step: parameters that changed from then on",
        ),
        Line::from(
            "(a preset's [[protocol]], --at DAY:KEY=VALUE, or a in the panel, which continues",
        ),
        Line::from("the run from its state); the legend under the strips says its day and keys."),
        Line::from(""),
        h("Keys"),
    ];
    for b in KEYMAP {
        lines.push(Line::from(vec![
            Span::styled(format!("{:<17}", b.shown), c.key()),
            Span::raw(b.help),
        ]));
    }
    lines.push(Line::from(""));
    lines.push(Line::styled(
        format!(
            "w, s and x write into {}/ (shown when done).",
            app.out_dir.display()
        ),
        c.dim(),
    ));
    super::ascii_lines(app.ascii, lines)
}

/// Where the help is drawn in a screen of `area`.
fn popup(area: Rect) -> Rect {
    centered(
        area,
        area.width.saturating_sub(4).min(92),
        area.height.saturating_sub(2),
    )
}

/// The largest useful scroll at a screen of `area`: the last line at the bottom.
fn max_scroll(app: &App, area: Rect) -> u16 {
    let p = popup(area);
    let (w, h) = (p.width.saturating_sub(2), p.height.saturating_sub(2));
    let rows = Paragraph::new(lines(app))
        .wrap(Wrap { trim: false })
        .line_count(w);
    u16::try_from(rows.saturating_sub(usize::from(h))).unwrap_or(u16::MAX)
}

/// Draws the help scrolled by `scroll` lines (never past its last line); returns the
/// largest useful scroll.
pub fn render(app: &App, scroll: u16, frame: &mut Frame, area: Rect) -> u16 {
    let c = app.screen.colors;
    let at = popup(area);
    let end = max_scroll(app, area);
    let scroll = scroll.min(end);
    let block = super::panel(c, crate::explorer::keymap::HELP_KEYS.title());
    frame.render_widget(Clear, at);
    frame.render_widget(
        Paragraph::new(lines(app))
            .block(block)
            .wrap(Wrap { trim: false })
            .scroll((scroll, 0)),
        at,
    );
    end
}
