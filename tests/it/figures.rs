//! `poromix figure`: every kind of figure of a run, a sweep and a preset, in both styles and
//! every format, measured data over the model, and the refusals (a day past the run, a
//! wrong field of a data file, a kymograph's data of another field, a sweep figure of a run).

use super::common::poromix;
use std::path::Path;

/// Shortens a run to 3 days on 12 elements.
const SHORT: [&str; 4] = ["--set", "time.end_days=3", "--set", "domain.elements=12"];

/// Runs `poromix ARGS` in `dir`, expecting success; its stdout.
fn ok(dir: &Path, args: &[&str]) -> String {
    let out = poromix().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `poromix ARGS` in `dir`, expecting exit 2; its one stderr line.
fn refused(dir: &Path, args: &[&str]) -> String {
    let out = poromix().current_dir(dir).args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

/// The width and height of a PNG, from its header.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

/// A 3-day run of the default preset in `dir/run`.
fn a_run(dir: &Path) {
    let mut args = vec!["run", "default", "--out", "run"];
    args.extend(SHORT);
    ok(dir, &args);
}

#[test]
fn a_run_is_drawn_in_every_kind_style_and_format() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    a_run(d);
    ok(d, &["figure", "run", "--out", "probe.svg"]);
    let svg = std::fs::read_to_string(d.join("probe.svg")).unwrap();
    assert!(svg.contains("width=\"85mm\" height=\"62mm\""), "one column");
    // Three days' fractions are thousandths: the power of ten is in the title.
    assert!(svg.contains(">t (d)<") && svg.contains(">volume fraction (×10⁻³)<"));
    // The paper's four line styles, each in the legend.
    assert_eq!(svg.matches("<polyline").count(), 4);
    for sub in [">n<", ">v<", ">q<", ">ECM<"] {
        assert!(svg.contains(sub), "{sub}");
    }
    assert!(svg.contains("DejaVu Serif"));
    assert!(!svg.contains("NaN"));

    ok(
        d,
        &[
            "figure",
            "run",
            "--style",
            "slide",
            "--out",
            "probe-slide.svg",
        ],
    );
    let slide = std::fs::read_to_string(d.join("probe-slide.svg")).unwrap();
    assert!(slide.contains("width=\"254mm\"") && slide.contains("font-size=\"20\""));
    ok(d, &["figure", "run", "--columns", "2", "--out", "wide.svg"]);
    assert!(
        std::fs::read_to_string(d.join("wide.svg"))
            .unwrap()
            .contains("width=\"175mm\"")
    );

    let args = ["figure", "run", "--kind", "profiles", "--fields", "c"];
    ok(
        d,
        &[&args[..], &["--show-days", "1,3", "--out", "c.svg"]].concat(),
    );
    let c = std::fs::read_to_string(d.join("c.svg")).unwrap();
    assert!(c.contains(">X (cm)<") && c.contains("g/cm³") && c.contains(">day 3<"));
    assert_eq!(c.matches("<polyline").count(), 2, "two days");

    ok(
        d,
        &["figure", "run", "--kind", "kymograph", "--out", "xi.svg"],
    );
    let xi = std::fs::read_to_string(d.join("xi.svg")).unwrap();
    assert!(xi.contains("isotropic, ξ = 1") && xi.contains("anisotropic, ξ = 0"));
    let args = ["figure", "run", "--kind", "kymograph", "--fields", "p"];
    ok(d, &[&args[..], &["--out", "p.svg"]].concat());
    assert!(
        std::fs::read_to_string(d.join("p.svg"))
            .unwrap()
            .contains("dyne/cm²")
    );

    ok(d, &["figure", "run", "--out", "probe.pdf"]);
    let pdf = std::fs::read(d.join("probe.pdf")).unwrap();
    assert!(pdf.starts_with(b"%PDF-"));
    // 85 × 62 mm in points.
    assert!(String::from_utf8_lossy(&pdf).contains("/MediaBox [0 0 240.9"));
    ok(d, &["figure", "run", "--dpi", "96", "--out", "probe.png"]);
    let size = png_size(&std::fs::read(d.join("probe.png")).unwrap());
    assert_eq!(size, (321, 234), "85 × 62 mm at 96 dpi");
    ok(d, &["figure", "run", "--out", "probe300.png"]);
    assert_eq!(
        png_size(&std::fs::read(d.join("probe300.png")).unwrap()).0,
        1004
    );
    // Nothing temporary is left beside the figures.
    let left: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("poromix-tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn measurements_are_drawn_over_the_model_and_checked_against_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    a_run(d);
    std::fs::write(
        d.join("cells.csv"),
        "day,where,quantity,value,sigma\n1,probe,phi_n+phi_v+phi_q,0.02,0.002\n2,probe,phi_n+phi_v+phi_q,0.03,0.003\n2,wall,phi_n,0.02,0.004\n",
    )
    .unwrap();
    ok(
        d,
        &["figure", "run", "--data", "cells.csv", "--out", "d.svg"],
    );
    let svg = std::fs::read_to_string(d.join("d.svg")).unwrap();
    // Two model curves (the sum at the probe, φ_n at the wall), three points with error
    // bars, and two legend points.
    assert_eq!(svg.matches("<polyline").count(), 2, "{svg}");
    assert_eq!(svg.matches("<circle").count(), 5);
    assert_eq!(svg.matches("<path d=\"M").count(), 3, "error bars");
    assert!(svg.contains("(wall)") && svg.contains("measured"));

    std::fs::write(
        d.join("late.csv"),
        "day,where,quantity,value,sigma\n1,probe,c,1e-7,1e-8\n9,probe,c,1e-7,1e-8\n",
    )
    .unwrap();
    let e = refused(
        d,
        &["figure", "run", "--data", "late.csv", "--out", "x.svg"],
    );
    assert!(
        e.contains("late.csv:3: day 9 is after the run's last day 3"),
        "{e}"
    );
    std::fs::write(
        d.join("bad.csv"),
        "day,where,quantity,value,sigma\n1,middle,c,1e-7,1e-8\n",
    )
    .unwrap();
    let e = refused(d, &["figure", "run", "--data", "bad.csv", "--out", "x.svg"]);
    assert!(
        e.contains("bad.csv:2:3: where `middle`: one of probe, wall"),
        "{e}"
    );
    let args = [
        "figure",
        "run",
        "--kind",
        "kymograph",
        "--data",
        "cells.csv",
    ];
    // cells.csv measures sums and φ_n, not ξ; and `mean` is no position.
    let e = refused(d, &[&args[..], &["--out", "x.svg"]].concat());
    assert!(
        e.contains("cells.csv:2: a kymograph of xi draws measurements of xi only"),
        "{e}"
    );
    std::fs::write(
        d.join("c.csv"),
        "day,where,quantity,value,sigma\n1,0.02,c,6e-6,1e-7\n2,wall,c,5e-6,1e-7\n",
    )
    .unwrap();
    let args = ["figure", "run", "--kind", "kymograph", "--fields", "c"];
    ok(
        d,
        &[&args[..], &["--data", "c.csv", "--out", "ky.svg"]].concat(),
    );
    let ky = std::fs::read_to_string(d.join("ky.svg")).unwrap();
    assert_eq!(
        ky.matches("fill=\"white\"/><circle").count(),
        2,
        "two measured circles"
    );
    std::fs::write(
        d.join("mean.csv"),
        "day,where,quantity,value,sigma\n1,mean,c,6e-6,1e-7\n",
    )
    .unwrap();
    let e = refused(
        d,
        &[&args[..], &["--data", "mean.csv", "--out", "x.svg"]].concat(),
    );
    assert!(e.contains("not at `mean`"), "{e}");
    let e = refused(
        d,
        &["figure", "run", "--fields", "c,phi_n", "--out", "x.svg"],
    );
    assert!(e.contains("different units"), "{e}");
    let e = refused(d, &["figure", "run", "--fields", "cells", "--out", "x.svg"]);
    assert!(e.contains("`cells` is not one of phi_n"), "{e}");
    let e = refused(d, &["figure", "run", "--out", "x.jpg"]);
    assert!(e.contains(".svg, .pdf or .png"), "{e}");
    let e = refused(d, &["figure", "run", "--kind", "sweep", "--out", "x.svg"]);
    assert!(e.contains("not a sweep's or a study's folder"), "{e}");
    let e = refused(
        d,
        &["figure", "run", "--set", "cells.k_g=1e-6", "--out", "x.svg"],
    );
    assert!(e.contains("is a folder of results"), "{e}");
    assert!(!d.join("x.svg").exists());
}

/// A preset is run first, into a temporary folder that is removed; a run that stops is
/// marked where it stopped.
#[test]
fn a_preset_is_run_first_and_a_stop_is_marked() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut args = vec!["figure", "default", "--out", "p.svg"];
    args.extend(SHORT);
    ok(d, &args);
    let names: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["p.svg"]);
    // Small strain on perfused IC1 stops within hours (MODEL.md §8).
    let out = poromix()
        .current_dir(d)
        .args(["run", "perfused-ic1-kg1-csat", "--out", "stops"])
        .args([
            "--set",
            "mechanics.kinematics=small",
            "--set",
            "time.end_days=1",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    // Drawn, the stop marked, and the exit code 1 says the run stopped.
    let out = poromix()
        .current_dir(d)
        .args(["figure", "stops", "--out", "s.svg"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let said = String::from_utf8(out.stdout).unwrap();
    assert!(said.contains("the run stopped before its end"), "{said}");
    let svg = std::fs::read_to_string(d.join("s.svg")).unwrap();
    assert!(svg.contains("solver stopped, day"), "{svg}");
}

#[test]
fn a_sweep_is_one_curve_per_run_coloured_by_its_key() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut args = vec!["sweep", "default", "--vary", "cells.k_g=1e-6:1e-5:3:log"];
    args.extend(["--out", "kg"]);
    args.extend(SHORT);
    ok(d, &args);
    std::fs::write(
        d.join("ecm.csv"),
        "day,where,quantity,value,sigma\n2,probe,phi_ecm,0.003,0.001\n",
    )
    .unwrap();
    let args = ["figure", "kg", "--kind", "sweep", "--data", "ecm.csv"];
    ok(d, &[&args[..], &["--out", "kg.svg"]].concat());
    let svg = std::fs::read_to_string(d.join("kg.svg")).unwrap();
    assert_eq!(svg.matches("<polyline").count(), 3);
    // The colour bar is logarithmic, titled with the key and its unit.
    assert!(svg.contains("cells.k") && svg.contains("(1/s)"), "{svg}");
    assert!(svg.contains(">10⁻⁶<") && svg.contains(">10⁻⁵<"), "{svg}");
    assert!(svg.contains(">measured<"));
    let e = refused(
        d,
        &[
            "figure", "kg", "--kind", "sweep", "--fields", "c,p", "--out", "x.svg",
        ],
    );
    assert!(e.contains("one field"), "{e}");

    // A study's runs, kept: one curve per run, coloured by its first factor.
    let mut args = vec![
        "sensitivity",
        "default",
        "--vary",
        "cells.k_g=1e-6:1e-5:log",
    ];
    args.extend(["--vary", "cells.beta=5e-6:2e-5", "--method", "morris"]);
    args.extend(["--samples", "1", "--keep-runs", "--out", "study"]);
    args.extend(SHORT);
    ok(d, &args);
    let said = ok(
        d,
        &["figure", "study", "--kind", "sweep", "--out", "st.svg"],
    );
    assert!(said.contains("2 keys vary; the figure colours its runs by the first, cells.k_g"));
    let st = std::fs::read_to_string(d.join("st.svg")).unwrap();
    // Morris with one trajectory of two factors: three runs.
    assert_eq!(st.matches("<polyline").count(), 3, "{st}");
}
