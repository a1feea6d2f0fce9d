//! A lesson's caption: the scene's number, title and text, under the panels.

use super::super::app::App;
use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::Modifier;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Paragraph, Wrap};

/// The most rows the caption panel takes (its border included).
pub(crate) const MAX_HEIGHT: u16 = 8;

/// Rows the caption of the app's scene needs at `width` (0 without a lesson): its
/// paragraphs wrapped by words inside the border, as [`render`] draws them.
pub fn height(app: &App, width: u16) -> u16 {
    let Some((_, text)) = scene_text(app) else {
        return 0;
    };
    let rows = paragraph(app, &text).line_count(width.saturating_sub(2).max(1));
    (rows as u16 + 2).min(MAX_HEIGHT)
}

/// The caption's paragraphs (a line of the lesson file each), wrapped by words.
fn paragraph(app: &App, text: &str) -> Paragraph<'static> {
    let lines: Vec<Line> = text.lines().map(|l| Line::from(l.to_string())).collect();
    Paragraph::new(super::ascii_lines(app.ascii, lines)).wrap(Wrap { trim: true })
}

/// The panel's title and the caption of the app's scene.
fn scene_text(app: &App) -> Option<(String, String)> {
    let state = app.lesson.as_ref()?;
    let scene = state.lesson.scenes.get(state.scene)?;
    let n = state.lesson.scenes.len();
    let mut title = format!(" {} · scene {}/{n}", state.lesson.title, state.scene + 1);
    if !scene.title.is_empty() {
        title.push_str(&format!(" · {}", scene.title));
    }
    title.push(' ');
    let text = match &scene.ask {
        Some(question) if !state.revealed => format!("Question: {question}"),
        _ => scene.caption.clone(),
    };
    Some((title, text))
}

/// True while the app's scene is a question waiting for its answer.
fn asking(app: &App) -> bool {
    app.lesson.as_ref().is_some_and(|l| !l.revealed)
}

/// The caption panel: the scene's caption, or its question until `PageDown` reveals it.
pub fn render(app: &App, frame: &mut Frame, area: Rect) {
    let Some((title, text)) = scene_text(app) else {
        return;
    };
    let c = app.screen.colors;
    // Too long for the frame: the scene's part, without the lesson's title.
    let title = if title.chars().count() + 2 > usize::from(area.width) {
        title
            .split_once(" · ")
            .map_or(title.clone(), |(_, scene)| format!(" {scene}"))
    } else {
        title
    };
    let title = if app.ascii {
        super::ascii_text(&title).into_owned()
    } else {
        title
    };
    let mut block = super::panel(
        c,
        Line::from(Span::styled(title, c.key().add_modifier(Modifier::BOLD))),
    );
    if !app.figure {
        let keys = if asking(app) {
            " PgDn reveal · PgUp previous "
        } else {
            " PgDn next · PgUp previous "
        };
        block = block.title_bottom(Line::styled(keys, c.dim()).right_aligned());
    }
    frame.render_widget(paragraph(app, &text).block(block), area);
}
