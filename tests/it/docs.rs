//! The book in `docs/` and the README: the generated pages (parameters, outputs, the
//! explorer's keys, the outcomes, the man pages) are current, every section of MODEL.md the
//! code cites exists, every page of SUMMARY.md exists and every relative link resolves.
//!
//! A stale generated page fails with the command that rewrites it, as insta does:
//! `POROMIX_UPDATE_DOCS=1 cargo test --test it docs::` writes every generated page.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

const UPDATE: &str = "POROMIX_UPDATE_DOCS";

/// Compares the committed `rel` with `text` (or writes it when [`UPDATE`] is set); a stale
/// page is added to `stale`.
fn generated(rel: &str, text: &str, stale: &mut Vec<String>) {
    let path = root().join(rel);
    let now = std::fs::read_to_string(&path).ok();
    if now.as_deref() == Some(text) {
        return;
    }
    if std::env::var_os(UPDATE).is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, text).unwrap();
    } else {
        stale.push(rel.to_string());
    }
}

/// `page` with the text between `<!-- generated: NAME -->` and `<!-- end: NAME -->` replaced
/// by `body`.
fn with_region(page: &str, name: &str, body: &str) -> String {
    let (begin, end) = (
        format!("<!-- generated: {name} -->\n"),
        format!("<!-- end: {name} -->"),
    );
    let a = page
        .find(&begin)
        .unwrap_or_else(|| panic!("no `{}` marker", begin.trim()))
        + begin.len();
    let b = a + page[a..]
        .find(&end)
        .unwrap_or_else(|| panic!("no `{end}` marker"));
    format!("{}{body}{}", &page[..a], &page[b..])
}

/// A table cell: no line breaks, `|` escaped.
fn cell(text: &str) -> String {
    text.replace('\n', " ").replace('|', "\\|")
}

/// The fields of `pub struct NAME` in `source` with their doc comments and their names as
/// serde writes them (`rename`), in declaration order.
fn fields(source: &str, name: &str) -> Vec<(String, String)> {
    let start = source
        .find(&format!("pub struct {name} {{"))
        .unwrap_or_else(|| panic!("no struct {name}"));
    let body = &source[start..];
    let body = &body[..body.find("\n}").unwrap()];
    let (mut out, mut doc, mut rename) = (Vec::new(), Vec::new(), None);
    for line in body.lines().skip(1) {
        let line = line.trim();
        if let Some(d) = line.strip_prefix("///") {
            doc.push(d.trim().to_string());
        } else if line.starts_with("#[serde(") {
            if let Some(r) = line.split("rename = \"").nth(1) {
                rename = Some(r.split('"').next().unwrap().to_string());
            }
        } else if let Some(f) = line.strip_prefix("pub ") {
            let field = f.split(':').next().unwrap().trim().to_string();
            out.push((rename.take().unwrap_or(field), doc.join(" ")));
            doc.clear();
        }
    }
    out
}

/// A row of a page's column table: name, unit, type, description.
type Row = (String, String, String, String);

/// The row of a field of `datapackage.json`.
fn field_row(f: &poromix::artifacts::schema::Field) -> Row {
    (
        f.name.clone(),
        f.unit.as_ref().map_or("–".into(), |u| format!("`{u}`")),
        f.kind.to_string(),
        f.description.clone(),
    )
}

/// The declared columns of row struct `T` ([`poromix::artifacts::schema::Described`]),
/// checked against the header the `csv` crate writes for it.
fn declared<T: poromix::artifacts::schema::Described + serde::de::DeserializeOwned>() -> Vec<Row> {
    let fields = poromix::artifacts::schema::fields::<T>();
    let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        poromix::artifacts::rows::columns::<T>(),
        "{}'s declared columns and its header differ",
        std::any::type_name::<T>()
    );
    fields.iter().map(field_row).collect()
}

/// Rows of the columns `lead` declares.
fn lead(columns: &[poromix::artifacts::schema::Column]) -> Vec<Row> {
    poromix::artifacts::schema::fields_of(columns)
        .iter()
        .map(field_row)
        .collect()
}

/// A row of columns named by the run (`KEY …`): its unit and type in words.
fn named(name: &str, unit: &str, kind: &str, what: &str) -> Vec<Row> {
    vec![(name.into(), format!("*{unit}*"), kind.into(), what.into())]
}

fn column_table(out: &mut String, parts: &[Vec<Row>]) {
    out.push_str("| column | unit | type | what it is |\n|---|---|---|---|\n");
    for (c, u, k, d) in parts.iter().flatten() {
        let _ = writeln!(out, "| `{c}` | {} | {k} | {} |", cell(u), cell(d));
    }
    out.push('\n');
}

/// docs/src/parameters.md, from the schema.
fn parameters_page() -> String {
    use poromix::model::schema::{KEYS, defaults};
    let defaults = defaults();
    let mut s = String::from(
        "# Parameters\n\n\
         <!-- Generated from src/model/schema.rs by `POROMIX_UPDATE_DOCS=1 cargo test --test it docs::`; do not edit. -->\n\n\
         Every key of a preset, as `poromix check default --explain` prints it: a preset file is\n\
         TOML, `[section]` then `name = value`, every key optional, and `--set section.name=value`\n\
         takes the same keys on the command line. The defaults are the paper's values in the\n\
         default scenario (`static-ic1-kg2-csat`), except where the paper leaves a gap (the\n\
         [choice]s of [the model](MODEL.md)) and for two keys beyond the paper:\n\
         `mechanics.kinematics = \"finite\"` (the paper's model is `\"small\"`, [§9](MODEL.md))\n\
         and `solver.switch_timing = \"lagged\"` (the paper's iteration is `\"implicit\"`,\n\
         [§6.5](MODEL.md)). Units are CGS unless the name says otherwise. The last column says\n\
         who may set a key: *file* keys only a preset, `--set` or a lesson scene's `set` (the\n\
         explorer's panel restarts the run with them); *protocol* keys also change from a day\n\
         on, in a [protocol](protocols.md) step or with `--at`; *live* keys also change from\n\
         the explorer's panel while the run goes on (`a` in the panel).\n",
    );
    let mut section = "";
    for d in KEYS {
        let sec = d.key.split('.').next().unwrap();
        if sec != section {
            let _ = write!(
                s,
                "\n## [{sec}]\n\n| key | units | meaning | default | allowed | who sets it |\n|---|---|---|---|---|---|\n"
            );
            section = sec;
        }
        let default = defaults
            .iter()
            .find(|(k, _)| k == d.key)
            .map_or("–".to_string(), |(_, v)| format!("`{v}`"));
        let _ = writeln!(
            s,
            "| `{}` | {} | {} | {} | {} | {} |",
            d.key,
            cell(d.unit.cgs()),
            cell(d.meaning),
            cell(&default),
            cell(&d.allowed()),
            match d.access() {
                poromix::model::schema::Access::File => "file",
                poromix::model::schema::Access::Protocol => "protocol",
                poromix::model::schema::Access::Live => "live",
            }
        );
    }
    s
}

/// docs/src/outputs.md, from the declared columns and the typed summary.
fn outputs_page() -> String {
    use poromix::artifacts::rows::{
        BranchTail, FieldsRow, IndexTail, MorrisRow, PairRow, ProbeRow, SampleTail, SobolRow,
        StateRow,
    };
    use poromix::artifacts::schema::{BRANCH_LEAD, INDEX_LEAD, SAMPLE_LEAD};
    let summary = include_str!("../../src/artifacts/summary.rs");
    let mut s = String::from(
        "# Outputs\n\n\
         <!-- Generated from src/artifacts/schema.rs and summary.rs by `POROMIX_UPDATE_DOCS=1 cargo test --test it docs::`; do not edit. -->\n\n\
         Every file poromix writes, column by column. CSV files have one header line and use `,`\n\
         between fields (a field holding a comma, a quote or a line break is quoted); numbers are\n\
         written in Rust's shortest round-trip form (`1.5e-3`), units are CGS. A set of files is\n\
         committed as a whole: a reader sees the previous complete set or the new one, whatever\n\
         instant the command dies (see [`run`](commands/run.md)).\n\n\
         The unit and type of every column below are those its folder's `datapackage.json`\n\
         declares (next section): units in plain text, `d` for days, `1` for a volume fraction\n\
         or any other dimensionless number; – for text and flags. The isotropy indicator `r`\n\
         is a strain, dimensionless.\n\n\
         ## `datapackage.json`: the units of every CSV file\n\n\
         Every folder that holds CSV files (a run's, a sweep's, a sensitivity study's and its\n\
         `report/`, `steady`'s) holds a `datapackage.json` beside them, written in the same set\n\
         as the files it describes: a [Frictionless Data\n\
         Package](https://specs.frictionlessdata.io/data-package/) (`\"profile\":\n\
         \"tabular-data-package\"`) with one resource per CSV file of the folder, each with its\n\
         [Table Schema](https://specs.frictionlessdata.io/table-schema/): every column's `name`,\n\
         `type` (`number`, `integer`, `boolean`, `string`), `description` and, for a number,\n\
         its `unit` (a text or a flag has none), an empty field being a missing value. Readers that know the format (`frictionless`, R's\n\
         `frictionless` package, pandas through either) then know the units; the CSV headers\n\
         stay as they always were. The columns named by the run (a sweep's varied keys, a\n\
         study's factors and outcomes, the key `steady --continue` follows) take their unit and\n\
         meaning from the [parameters](parameters.md) and the outcomes below.\n\n\
         ## A run's folder: `probe.csv`, `fields.csv`, `summary.json`, `datapackage.json`\n\n\
         `poromix run` (and every run of a sweep, of `sensitivity --keep-runs`, and the\n\
         explorer's `s`) writes these four files.\n\n\
         ### `probe.csv`\n\n\
         One row per accepted step, at the probe (the node nearest x = L/2; under finite strain\n\
         the material point X = L/2).\n\n",
    );
    column_table(&mut s, &[declared::<ProbeRow>()]);
    s.push_str(
        "### `fields.csv`\n\n\
         Every node at every field time (every `--field-every-hours`, default 6 h, counted on the\n\
         step grid).\n\n",
    );
    column_table(&mut s, &[declared::<FieldsRow>()]);
    s.push_str(
        "### `summary.json`\n\n\
         One JSON object; the fields in the order written. `format_version` is the version of\n\
         its layout, 1; a summary written before it had one (read as version 0) is read the\n\
         same way.\n\n\
         | key | what it is |\n|---|---|\n",
    );
    for (k, d) in fields(summary, "Summary") {
        let _ = writeln!(s, "| `{k}` | {} |", cell(&d));
    }
    for (parent, name) in [
        ("final_probe", "FinalProbe"),
        ("iterations", "Iterations"),
        ("stop", "Stop"),
        ("validity", "Validity"),
    ] {
        for (k, d) in fields(summary, name) {
            let _ = writeln!(s, "| `{parent}.{k}` | {} |", cell(&d));
        }
    }
    s.push_str(
        "\n## A sweep's folder: `sweep.json`, `index.csv`, `datapackage.json`, one run folder per combination\n\n\
         `sweep.json` is the sweep's plan (its identity, the runs' folders, values and overrides).\n\
         `index.csv` has one row per finished run, in finishing order:\n\n",
    );
    column_table(
        &mut s,
        &[
            lead(INDEX_LEAD),
            named(
                "KEY …",
                "the key's",
                "*the key's*",
                "One column per varied key: the run's value.",
            ),
            named(
                "NAME@DAY …",
                "the quantity's",
                "number",
                "With `--outcome-days`: one column per day for each of phi_n, phi_v, phi_q, phi_ecm, c, p, u, r and aniso_share, the probe's value on that day, linear between the steps around it (aniso_share: the anisotropic time share from t = 0 to the day); empty when the run did not reach the day.",
            ),
            declared::<IndexTail>(),
        ],
    );
    s.push_str(
        "## A sensitivity study's folder\n\n\
         `design.json` is the whole study (base parameters, factors and ranges, method, second\n\
         order, samples, seed); `samples.csv` has one row per run, appended as each finishes\n\
         and rewritten in run order at the end (with `--emit-jobs`, each job writes\n\
         `slices/slice-I-of-K.csv` with the same columns, and `collect` writes `samples.csv`);\n\
         `datapackage.json` describes `samples.csv`. With `--keep-runs`, `runs/NNNNN/`\n\
         holds each run's folder. The derived report is the one set `report/`: `indices.csv`,\n\
         `indices2.csv` (with `--second-order`), `charts/OUTCOME.svg` (and\n\
         `charts/OUTCOME-pairs.svg`), `SENSITIVITY.md` and the `datapackage.json` of its CSV\n\
         files.\n\n\
         ### `samples.csv`\n\n",
    );
    column_table(
        &mut s,
        &[
            lead(SAMPLE_LEAD),
            named(
                "KEY …",
                "the key's",
                "number",
                "One column per factor: the run's value.",
            ),
            named(
                "OUTCOME …",
                "the outcome's",
                "number",
                "One column per outcome (below); empty where the run does not define it.",
            ),
            named(
                "NAME@DAY …",
                "the quantity's",
                "number",
                "With `--outcome-days`: one column per day for each of phi_n, phi_v, phi_q, phi_ecm, c, p, u, r and aniso_share, as in a sweep's `index.csv`; ranked like the outcomes.",
            ),
            declared::<SampleTail>(),
        ],
    );
    s.push_str("The outcomes, computed while each run runs:\n\n");
    column_table(
        &mut s,
        &[poromix::study::outcomes::OUTCOMES
            .iter()
            .map(|o| field_row(&o.field()))
            .collect()],
    );
    s.push_str("### `report/indices.csv`, Sobol (`--method sobol`)\n\n");
    column_table(&mut s, &[declared::<SobolRow>()]);
    s.push_str("### `report/indices.csv`, Morris (`--method morris`)\n\n");
    column_table(&mut s, &[declared::<MorrisRow>()]);
    s.push_str("### `report/indices2.csv` (`--second-order`)\n\n");
    column_table(&mut s, &[declared::<PairRow>()]);
    s.push_str(
        "## `steady`'s folder: `states.csv`, `branches.csv`, `bifurcation.svg`, `datapackage.json`\n\n\
         One set: a `steady` without `--continue` leaves no `branches.csv` or `bifurcation.svg`\n\
         of an earlier one.\n\n\
         ### `states.csv`\n\n",
    );
    column_table(&mut s, &[declared::<StateRow>()]);
    s.push_str("### `branches.csv` (`--continue KEY=LO:HI`)\n\n");
    column_table(
        &mut s,
        &[
            lead(BRANCH_LEAD),
            named(
                "KEY",
                "the key's",
                "number",
                "The continued key's value, in a column named by the key.",
            ),
            declared::<BranchTail>(),
        ],
    );
    s.push_str(
        "## `reproduce`'s folder: `REPORT.md`, `figures/`, `runs/`\n\n\
         One set, swapped in whole once every file is written (its lock beside it):\n\
         `REPORT.md` (the claims, the runs, the visco-elastic comparison), `figures/NAME-probe.svg`,\n\
         `figures/NAME-{xi,p,c}.svg` (kymographs), `figures/viscosity-{switches,probe}.svg`, and\n\
         `runs/NAME/summary.json` for each scenario.\n\n\
         ## `fit`'s folder: `fit.json`, `FIT.md`, `fit.svg`, `best/`\n\n\
         One set, swapped in whole at the end (an interrupted fit leaves none of it):\n\
         `fit.json` (the preset, the data file, the free keys with their bounds and starts, the\n\
         estimates, standard errors, intervals, correlations, χ², the residuals, the profiles with\n\
         `--profile-likelihood`, the warnings, the runs and the time), `FIT.md` (the same as tables),\n\
         `fit.svg` (the data over the fitted model) and `best/` (the fitted run's folder). See\n\
         [`fit`](commands/fit.md).\n\n\
         ## `figure`'s file\n\n\
         One file, `--out F.svg`, `.pdf` or `.png`, written atomically (see\n\
         [`figure`](commands/figure.md)).\n\n\
         ## The explorer's files, in `poromix-explorer/`\n\n\
         `w` writes `NAME.toml` (a preset), `s` a run folder `NAME-stepN/` (`probe.csv`,\n\
         `fields.csv`, `summary.json`, `datapackage.json`), `x` a picture `NAME-dayD.svg`; a name that is taken gets `-2`, `-3`, …\n\
         (nothing is overwritten).\n\n\
         ## Locks and temporaries\n\n\
         A folder swapped as a whole (a run's, `reproduce`'s, `steady`'s) is locked beside it,\n\
         `.NAME.poromix-lock` in its parent; a sweep's or a study's folder inside, `.poromix.lock`;\n\
         a slice file beside it. Temporaries are named `.poromix-tmp-…` (a set in progress, a\n\
         file being written) and `.poromix-old-…` (an old set being replaced where the file\n\
         system cannot exchange two folders); the next command into the folder removes stale ones.\n",
    );
    s
}

/// The key table of docs/src/explorer.md, from the keymap.
fn keys_table() -> String {
    let mut s = String::from("| key | what it does |\n|---|---|\n");
    for b in poromix::explorer::keymap::KEYMAP {
        let keys: Vec<String> = b.shown.split("  ").map(|k| format!("`{k}`")).collect();
        let _ = writeln!(s, "| {} | {} |", keys.join(" "), cell(b.help));
    }
    s
}

/// The contrast tables of docs/src/explorer.md, from the colours the explorer writes in
/// each theme and colour mode, as the terminal shows them.
fn contrast_table() -> String {
    use poromix::explorer::picture::hex;
    use poromix::explorer::theme::{Palette, contrast};
    use poromix::explorer::{ColorMode, Theme};
    let themes = [
        (Theme::Dark, "dark"),
        (Theme::Light, "light"),
        (Theme::Projector, "projector"),
    ];
    let modes = [
        (ColorMode::TrueColor, "truecolor"),
        (ColorMode::Ansi256, "256"),
        (ColorMode::Ansi16, "16"),
    ];
    let mut s = String::from(
        "| theme | colours | background | body text | least of any text | highlighted row |\n\
         |---|---|---|---|---|---|\n",
    );
    let mut columns = Vec::new();
    for &(theme, t) in &themes {
        for &(mode, m) in &modes {
            let p = Palette::new(mode, theme);
            let bg = p.background_rgb();
            let colours = p.text_colours();
            let ratio = |rgb| contrast(rgb, bg);
            let (least, what) = colours
                .iter()
                .map(|(what, rgb)| (ratio(*rgb), *what))
                .fold((f64::INFINITY, ""), |a, b| if b.0 < a.0 { b } else { a });
            let _ = writeln!(
                s,
                "| {t} | {m} | `{}` | {:.1}:1 | {least:.1}:1 ({what}) | {:.1}:1 |",
                hex(bg),
                ratio(colours[0].1),
                p.selected_contrast()
            );
            columns.push((format!("{t}, {m}"), colours, bg));
        }
    }
    s.push_str("\nEach text colour, as written, against the background (same order):\n\n| text |");
    for (name, ..) in &columns {
        let _ = write!(s, " {name} |");
    }
    s.push_str("\n|---|");
    s.push_str(&"---|".repeat(columns.len()));
    s.push('\n');
    for i in 0..columns[0].1.len() {
        let _ = write!(s, "| {} |", columns[0].1[i].0);
        for (_, colours, bg) in &columns {
            let _ = write!(s, " {:.1}:1 |", contrast(colours[i].1, *bg));
        }
        s.push('\n');
    }
    s
}

/// The outcome table of docs/src/commands/sensitivity.md.
fn outcomes_table() -> String {
    let mut s = String::from("| outcome | units | what it is |\n|---|---|---|\n");
    for o in poromix::study::outcomes::OUTCOMES {
        let _ = writeln!(
            s,
            "| `{}` | {} | {} |",
            o.name,
            cell(o.units),
            cell(o.meaning)
        );
    }
    s
}

/// The man pages: `poromix.1` and `poromix-COMMAND.1`.
fn man_pages() -> Vec<(String, String)> {
    use clap::CommandFactory as _;
    let mut cmd = poromix::cli::Cli::command();
    cmd.build();
    let render = |c: clap::Command| {
        let mut out = Vec::new();
        clap_mangen::Man::new(c).render(&mut out).unwrap();
        String::from_utf8(out).unwrap()
    };
    let mut pages = vec![("docs/man/poromix.1".to_string(), render(cmd.clone()))];
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        // The page is named as the command is typed, `poromix-run` (clap's display name).
        let name: &'static str = format!("poromix-{}", sub.get_name()).leak();
        pages.push((
            format!("docs/man/{name}.1"),
            render(sub.clone().name(name).version(env!("CARGO_PKG_VERSION"))),
        ));
    }
    pages
}

#[test]
fn the_generated_pages_are_current() {
    let mut stale = Vec::new();
    generated("docs/src/parameters.md", &parameters_page(), &mut stale);
    generated("docs/src/outputs.md", &outputs_page(), &mut stale);
    for (page, region, body) in [
        ("docs/src/explorer.md", "keys", keys_table()),
        ("docs/src/explorer.md", "contrast", contrast_table()),
        (
            "docs/src/commands/sensitivity.md",
            "outcomes",
            outcomes_table(),
        ),
    ] {
        generated(page, &with_region(&read(page), region, &body), &mut stale);
    }
    let man = man_pages();
    for (path, text) in &man {
        generated(path, text, &mut stale);
    }
    // No man page of a command that is gone.
    let expected: BTreeSet<String> = man.iter().map(|(p, _)| p.clone()).collect();
    for e in std::fs::read_dir(root().join("docs/man")).unwrap() {
        let rel = format!("docs/man/{}", e.unwrap().file_name().to_string_lossy());
        if !expected.contains(&rel) {
            if std::env::var_os(UPDATE).is_some() {
                std::fs::remove_file(root().join(&rel)).unwrap();
            } else {
                stale.push(format!("{rel} (no such command)"));
            }
        }
    }
    assert!(
        stale.is_empty(),
        "stale generated docs: {stale:?}; rewrite them with `{UPDATE}=1 cargo test --test it docs::`"
    );
}

/// The sections of MODEL.md the code and its runtime texts cite (`§6.5`) are headings of
/// docs/src/MODEL.md (`### 6.5 …`).
#[test]
fn every_section_the_code_cites_exists() {
    fn walk(dir: &Path, files: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, files);
            } else if p.extension().is_some_and(|x| x == "rs") {
                files.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&root().join("src"), &mut files);
    let mut cited = BTreeSet::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (i, _) in text.match_indices('§') {
            let n: String = text[i + '§'.len_utf8()..]
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            let n = n.trim_end_matches('.');
            if !n.is_empty() {
                cited.insert(n.to_string());
            }
        }
    }
    assert!(cited.len() >= 10, "{cited:?}");
    let model = read("docs/src/MODEL.md");
    let headings: BTreeSet<String> = model
        .lines()
        .filter(|l| l.starts_with('#'))
        .filter_map(|l| {
            let n = l.trim_start_matches('#').split_whitespace().next()?;
            Some(n.trim_end_matches('.').to_string())
        })
        .collect();
    let missing: Vec<&String> = cited.iter().filter(|c| !headings.contains(*c)).collect();
    assert!(
        missing.is_empty(),
        "cited in src/ but not a heading of docs/src/MODEL.md: {missing:?}"
    );
}

/// The relative links of a Markdown file (`](target)`), without their `#fragment`.
fn links(text: &str) -> Vec<String> {
    text.match_indices("](")
        .filter_map(|(i, _)| {
            let rest = &text[i + 2..];
            let target = &rest[..rest.find(')')?];
            let target = target.split_whitespace().next().unwrap_or("");
            let path = target.split('#').next().unwrap_or("");
            (!path.is_empty() && !path.contains("://") && !path.starts_with("mailto:"))
                .then(|| path.to_string())
        })
        .collect()
}

#[test]
fn every_page_of_the_book_exists_and_every_link_resolves() {
    let summary = read("docs/src/SUMMARY.md");
    let pages = links(&summary);
    assert!(pages.len() >= 20, "{pages:?}");
    for p in &pages {
        assert!(
            root().join("docs/src").join(p).is_file(),
            "SUMMARY.md names {p}, which is not there"
        );
    }
    let mut files = vec![root().join("README.md")];
    fn md(dir: &Path, files: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                md(&p, files);
            } else if p.extension().is_some_and(|x| x == "md") {
                files.push(p);
            }
        }
    }
    md(&root().join("docs/src"), &mut files);
    let mut broken = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for l in links(&text) {
            if !f.parent().unwrap().join(&l).exists() {
                broken.push(format!(
                    "{}: {l}",
                    f.strip_prefix(root()).unwrap().display()
                ));
            }
        }
    }
    assert!(
        broken.is_empty(),
        "links that resolve to nothing: {broken:?}"
    );
    // Every page of the book is in SUMMARY.md.
    for f in &files[1..] {
        let rel = f.strip_prefix(root().join("docs/src")).unwrap();
        let rel = rel.to_string_lossy();
        assert!(
            rel == "SUMMARY.md" || pages.iter().any(|p| *p == rel),
            "docs/src/{rel} is not in SUMMARY.md"
        );
    }
}

#[test]
fn the_readme_is_short_and_points_to_the_book() {
    let readme = read("README.md");
    let lines = readme.lines().count();
    assert!(lines <= 200, "README.md has {lines} lines (at most 200)");
    for must in ["cargo run --release", "cargo test", "docs/src/SUMMARY.md"] {
        assert!(readme.contains(must), "README.md lacks `{must}`");
    }
}

/// Every lesson the book shows (a ```toml block with a `[[scene]]`; an example of an error
/// is fenced ```toml invalid) is a valid lesson, and every statement it checks holds.
#[test]
fn the_lessons_the_book_shows_are_valid_and_true() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = std::fs::read_to_string(root.join("docs/src/lessons.md")).unwrap();
    let mut shown = 0;
    for block in page.split("```toml\n").skip(1) {
        let text = block.split("```").next().unwrap();
        if text.contains("[[scene]]") {
            let lesson = poromix::lesson::parse(text, "lessons.md", None)
                .unwrap_or_else(|e| panic!("{e}\n{text}"));
            for scene in poromix::lesson::check(&lesson, 2).unwrap() {
                for (st, v) in &scene.verdicts {
                    assert!(v.holds, "scene {}: {st}: {}", scene.number, v.detail);
                }
            }
            shown += 1;
        }
    }
    assert!(shown >= 1);
}

#[test]
fn the_protocols_the_book_shows_are_valid_and_the_bad_ones_refused_as_it_says() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let page = std::fs::read_to_string(root.join("docs/src/protocols.md")).unwrap();
    let mut shown = 0;
    for block in page.split("```toml\n").skip(1) {
        let text = block.split("```").next().unwrap();
        let p =
            poromix::presets::parse(text, "protocols.md").unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert!(!p.params.protocol.is_empty(), "{text}");
        shown += 1;
    }
    assert!(shown >= 1);
    // The invalid example fails with the message the page quotes.
    let bad = page.split("```toml invalid\n").nth(1).unwrap();
    let bad = bad.split("```").next().unwrap();
    let e = poromix::presets::parse(bad, "p.toml").unwrap_err();
    assert!(page.contains(&format!("poromix: error: {e}")), "{e}");
    let fixed = bad.replace("day = 7", "day = 12");
    let e = poromix::presets::parse(&fixed, "p.toml").unwrap_err();
    assert!(page.contains(&format!("poromix: error: {e}")), "{e}");
}
