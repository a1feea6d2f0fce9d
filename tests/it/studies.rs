//! `poromix sensitivity` and `poromix collect`, end to end on tiny runs: a study's files,
//! a killed study resumed, the same study run as slices elsewhere and collected, a sweep's
//! jobs collected, and bad input.

use super::common::poromix;
use std::path::Path;

/// A quarter day on 10 elements: tiny runs whose outcomes still vary.
const FAST: [&str; 4] = ["--set", "time.end_days=0.5", "--set", "domain.elements=10"];

fn study(out: &Path, method: &str, samples: &str) -> Vec<String> {
    let mut a: Vec<String> = [
        "sensitivity",
        "static-ic2-kg2-csat",
        "--vary",
        "cells.k_g=1e-7:1e-5:log",
        "--vary",
        "cells.beta=5e-6:2e-5",
        "--vary",
        "mechanics.g_star=2e-4:8e-4",
        "--method",
        method,
        "--samples",
        samples,
        "--seed",
        "3",
        "--out",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    a.push(out.to_string_lossy().into_owned());
    a.extend(FAST.iter().map(|s| s.to_string()));
    a
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Runs job lines as `--emit-jobs` prints them (`poromix ARGS…`, split as a shell would),
/// each of which must succeed.
fn run_jobs(jobs: &[impl AsRef<str>]) {
    for job in jobs {
        let job = job.as_ref();
        let words: Vec<&str> = job.split_whitespace().skip(1).collect();
        let o = poromix().args(&words).output().unwrap();
        assert!(
            o.status.success(),
            "{job}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

/// `poromix collect DIR`, which must succeed.
fn collect_ok(dir: &Path) {
    let o = poromix()
        .args(["collect", dir.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

fn bad_input(args: &[&str], needles: &[&str]) {
    let out = poromix().args(args).output().expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "{args:?}: {n:?} missing in {stderr}");
    }
}

#[test]
fn a_sobol_study_writes_its_samples_indices_charts_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sa");
    let o = poromix().args(study(&out, "sobol", "8")).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("40 runs"), "{stdout}");
    let samples = read(&out.join("samples.csv"));
    assert_eq!(samples.lines().count(), 41);
    assert!(
        samples
            .starts_with("run,cells.k_g,cells.beta,mechanics.g_star,phi_n,phi_v,phi_q,phi_ecm,c,")
    );
    let indices = read(&out.join("report/indices.csv"));
    assert!(indices.starts_with("outcome,key,first,first_lo,first_hi,total,"));
    assert_eq!(indices.lines().count(), 1 + 11 * 3);
    for chart in ["phi_n", "aniso_share", "completed"] {
        let svg = read(&out.join("report/charts").join(format!("{chart}.svg")));
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
    let md = read(&out.join("report/SENSITIVITY.md"));
    assert!(md.contains("## phi_n — final φ_n at the probe"), "{md}");
    assert!(md.contains("40 runs"), "{md}");
    assert!(
        md.contains("poromix sensitivity static-ic2-kg2-csat"),
        "{md}"
    );
    // The report is one set, swapped in whole under the study's lock: nothing else there.
    let mut report: Vec<String> = std::fs::read_dir(out.join("report"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    report.sort();
    assert_eq!(
        report,
        [
            "SENSITIVITY.md",
            "charts",
            "datapackage.json",
            "indices.csv"
        ]
    );
    // An earlier poromix's report beside samples.csv goes once the new set is in.
    std::fs::write(out.join("indices.csv"), "old").unwrap();
    std::fs::create_dir(out.join("charts")).unwrap();
    // Same command, same bits: the rerun finds every run done and changes nothing.
    let again = poromix().args(study(&out, "sobol", "8")).output().unwrap();
    assert!(again.status.success());
    assert!(String::from_utf8_lossy(&again.stdout).contains("40 runs already done"));
    assert_eq!(read(&out.join("report/indices.csv")), indices);
    assert!(!out.join("indices.csv").exists() && !out.join("charts").exists());
}

#[test]
fn a_killed_study_resumes_where_it_stopped_with_the_same_result() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    assert!(
        poromix()
            .args(study(&whole, "morris", "3"))
            .output()
            .unwrap()
            .status
            .success()
    );
    let reference = read(&whole.join("report/indices.csv"));
    assert!(reference.starts_with("outcome,key,mu_star,"));
    // Kill it: keep the design and the first rows, cut the next one in half.
    let killed = tmp.path().join("killed");
    std::fs::create_dir_all(&killed).unwrap();
    std::fs::copy(whole.join("design.json"), killed.join("design.json")).unwrap();
    let samples = read(&whole.join("samples.csv"));
    let lines: Vec<&str> = samples.split_inclusive('\n').collect();
    let mut partial: String = lines[..5].concat();
    partial.push_str(&lines[5][..lines[5].len() / 2]);
    std::fs::write(killed.join("samples.csv"), partial).unwrap();
    let o = poromix()
        .args(study(&killed, "morris", "3"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(stdout.contains("4 runs already done, 8 to go"), "{stdout}");
    assert_eq!(read(&killed.join("report/indices.csv")), reference);
    assert_eq!(read(&killed.join("samples.csv")).lines().count(), 13);
    // A different study in the same folder is refused.
    let out = poromix()
        .args(study(&killed, "morris", "4"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("holds another study"));
    // Rows whose design.json is gone are not taken for this study's.
    std::fs::remove_file(killed.join("design.json")).unwrap();
    let out = poromix()
        .args(study(&killed, "morris", "3"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("without its design.json"));
}

#[test]
fn emitted_slices_run_elsewhere_and_collect_to_the_same_study() {
    let tmp = tempfile::tempdir().unwrap();
    let local = tmp.path().join("local");
    assert!(
        poromix()
            .args(study(&local, "sobol", "6"))
            .output()
            .unwrap()
            .status
            .success()
    );
    let farm = tmp.path().join("farm");
    let mut emit = study(&farm, "sobol", "6");
    emit.extend(["--emit-jobs".to_string(), "4".to_string()]);
    let o = poromix().args(&emit).output().unwrap();
    assert!(o.status.success());
    let jobs: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(jobs.len(), 4);
    assert!(
        jobs[2].starts_with("poromix sensitivity --design "),
        "{}",
        jobs[2]
    );
    assert!(jobs[2].contains("--slice 3/4"));
    // Nothing yet: collect says which slices are short.
    let early = poromix()
        .args(["collect", farm.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(early.status.code(), Some(2));
    // Run three of the four jobs as printed (as a shell would split them).
    run_jobs(&jobs[..3]);
    let short = poromix()
        .args(["collect", farm.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&short.stderr);
    assert_eq!(short.status.code(), Some(2), "{err}");
    assert!(err.contains("slices 4/4 short"), "{err}");
    run_jobs(&jobs[3..]);
    collect_ok(&farm);
    assert_eq!(
        read(&farm.join("samples.csv")),
        read(&local.join("samples.csv"))
    );
    assert_eq!(
        read(&farm.join("report/indices.csv")),
        read(&local.join("report/indices.csv"))
    );
}

#[test]
fn a_second_order_study_runs_locally_or_in_slices_with_the_same_indices() {
    let tmp = tempfile::tempdir().unwrap();
    let local = tmp.path().join("local");
    let mut args = study(&local, "sobol", "4");
    args.push("--second-order".into());
    let o = poromix().args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // N(2d + 2) = 4 · 8 runs.
    assert!(stdout.contains("32 runs"), "{stdout}");
    let pairs = read(&local.join("report/indices2.csv"));
    assert!(pairs.starts_with("outcome,key_i,key_j,second,second_lo,second_hi,"));
    assert_eq!(pairs.lines().count(), 1 + 11 * 3);
    assert!(pairs.contains("phi_n,cells.k_g,cells.beta,"), "{pairs}");
    let svg = read(&local.join("report/charts").join("phi_n-pairs.svg"));
    assert!(svg.starts_with("<svg") && svg.contains("k_g × beta"));
    let md = read(&local.join("report/SENSITIVITY.md"));
    assert!(md.contains("| pair | S_ij | S_ij interval |"), "{md}");
    assert!(md.contains("--second-order"), "{md}");
    // A resume finds every run done.
    let again = poromix().args(&args).output().unwrap();
    assert!(String::from_utf8_lossy(&again.stdout).contains("32 runs already done"));
    assert_eq!(read(&local.join("report/indices2.csv")), pairs);
    // The same design in two slices with their runs kept, collected.
    let farm = tmp.path().join("farm");
    let mut emit = study(&farm, "sobol", "4");
    emit.extend(["--second-order", "--keep-runs", "--emit-jobs", "2"].map(String::from));
    let o = poromix().args(&emit).output().unwrap();
    assert!(o.status.success());
    let printed: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(String::from)
        .collect();
    run_jobs(&printed);
    collect_ok(&farm);
    assert_eq!(read(&farm.join("report/indices2.csv")), pairs);
    assert_eq!(
        read(&farm.join("report/indices.csv")),
        read(&local.join("report/indices.csv"))
    );
    assert!(
        farm.join("runs")
            .join("00031")
            .join("summary.json")
            .is_file()
    );
}

#[test]
fn a_swept_jobs_index_is_collected_from_their_summaries() {
    let tmp = tempfile::tempdir().unwrap();
    let args = |out: &Path| -> Vec<String> {
        let mut a: Vec<String> = [
            "sweep",
            "static-ic1-kg2-csat",
            "--vary",
            "cells.k_g=1e-7,1e-5",
            "--set",
            "time.end_days=0.25",
            "--set",
            "domain.elements=10",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.push(out.to_string_lossy().into_owned());
        a
    };
    let local = tmp.path().join("local");
    assert!(
        poromix()
            .args(args(&local))
            .output()
            .unwrap()
            .status
            .success()
    );
    let farm = tmp.path().join("farm");
    let mut emit = args(&farm);
    emit.push("--emit-jobs".into());
    let o = poromix().args(&emit).output().unwrap();
    let jobs: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(jobs.len(), 2);
    let run = |job: &str| {
        let words: Vec<&str> = job.split_whitespace().skip(1).collect();
        assert!(
            poromix().args(&words).output().unwrap().status.success(),
            "{job}"
        );
    };
    run(&jobs[0]);
    let half = poromix()
        .args(["collect", farm.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(half.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&half.stdout).contains("not done yet (1): 001_cells.k_g=1e-5"));
    run(&jobs[1]);
    let o = poromix()
        .args(["collect", farm.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));
    let sorted = |t: String| {
        let mut l: Vec<String> = t.lines().map(str::to_string).collect();
        l[1..].sort();
        l
    };
    assert_eq!(
        sorted(read(&farm.join("index.csv"))),
        sorted(read(&local.join("index.csv")))
    );
    // A folder holding another run's summary.json is refused, saying whose it is.
    let folder = |i: usize| farm.join(jobs[i].split_whitespace().nth(4).unwrap());
    std::fs::copy(
        folder(0).join("summary.json"),
        folder(1).join("summary.json"),
    )
    .unwrap();
    bad_input(
        &["collect", farm.to_str().unwrap()],
        &[
            "summary.json is another run's",
            "cells.k_g=1e-7",
            "cells.k_g=1e-5",
        ],
    );
}

/// `collect` of a sweep with a folder not done, one whose summary.json is garbage and one
/// whose summary.json was cut short says all three, not the first bad one alone.
#[test]
fn collect_lists_every_folder_it_cannot_collect() {
    let tmp = tempfile::tempdir().unwrap();
    let farm = tmp.path().join("farm");
    let o = poromix()
        .args([
            "sweep",
            "default",
            "--vary",
            "cells.k_g=1e-7,1e-6,1e-5",
            "--set",
            "time.end_days=0.25",
            "--set",
            "domain.elements=8",
            "--emit-jobs",
            "--out",
            farm.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let jobs: Vec<String> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect();
    assert_eq!(jobs.len(), 3);
    for job in &jobs[1..] {
        let words: Vec<&str> = job.split_whitespace().skip(1).collect();
        assert!(
            poromix().args(&words).output().unwrap().status.success(),
            "{job}"
        );
    }
    let summary = |i: usize| {
        farm.join(jobs[i].split_whitespace().nth(4).unwrap())
            .join("summary.json")
    };
    std::fs::write(summary(1), "garbage").unwrap();
    let whole = std::fs::read_to_string(summary(2)).unwrap();
    std::fs::write(summary(2), &whole[..whole.len() / 2]).unwrap();
    let o = poromix()
        .args(["collect", farm.to_str().unwrap()])
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert_eq!(o.status.code(), Some(2), "{stdout}{stderr}");
    assert!(
        stdout.contains("not done yet (1): 000_cells.k_g=1e-7"),
        "{stdout}"
    );
    assert!(
        stderr.contains("2 folder(s) hold no summary of this sweep's run"),
        "{stderr}"
    );
    for folder in ["001_cells.k_g=1e-6", "002_cells.k_g=1e-5"] {
        assert!(stderr.contains(folder), "{folder}: {stderr}");
    }
    assert_eq!(
        stderr.matches("not a poromix summary").count(),
        2,
        "{stderr}"
    );
}

#[test]
fn bad_study_input_is_one_line_and_exit_2() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("x");
    let o = out.to_str().unwrap();
    let base = ["sensitivity", "static-ic1-kg2-csat", "--out", o];
    let with = |extra: &[&'static str]| -> Vec<&str> {
        base.iter().copied().chain(extra.iter().copied()).collect()
    };
    bad_input(&with(&[]), &["at least one --vary"]);
    bad_input(
        &with(&["--vary", "cells.k_gg=1:2"]),
        &["--vary cells.k_gg=1:2", "cells.k_g"],
    );
    bad_input(
        &with(&["--vary", "cells.k_g=2e-5:1e-5"]),
        &["must be below"],
    );
    bad_input(
        &with(&[
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--vary",
            "cells.k_g=1e-7:1e-6",
        ]),
        &["varied twice"],
    );
    bad_input(
        &with(&["--vary", "cells.k_g=1e-7:1e-5", "--set", "cells.k_g=1e-6"]),
        &["also fixed by --set"],
    );
    bad_input(
        &with(&["--vary", "cells.k_g=1e-7:1e-5", "--samples", "1"]),
        &["--samples 1", "allowed"],
    );
    bad_input(
        &with(&[
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--samples",
            "18446744073709551615",
        ]),
        &["--samples 18446744073709551615", "at most 1000000 runs"],
    );
    bad_input(
        &with(&[
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--samples",
            "4",
            "--emit-jobs",
            "9",
        ]),
        &["--emit-jobs 9", "1..=4"],
    );
    bad_input(&["collect", o], &["neither design.json"]);
    bad_input(
        &with(&[
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--method",
            "morris",
            "--second-order",
        ]),
        &["--second-order", "only with --method sobol"],
    );
    bad_input(
        &[
            "sensitivity",
            "--design",
            "/nonexistent/design.json",
            "--slice",
            "1/2",
        ],
        &["cannot read /nonexistent/design.json"],
    );
    let ok = poromix()
        .args(with(&[
            "--vary",
            "cells.k_g=1e-7:1e-5",
            "--samples",
            "4",
            "--emit-jobs",
            "2",
        ]))
        .output()
        .unwrap();
    assert!(ok.status.success());
    let design = out.join("design.json");
    bad_input(
        &[
            "sensitivity",
            "--design",
            design.to_str().unwrap(),
            "--slice",
            "3/2",
        ],
        &["--slice 3/2", "1 <= I <= K"],
    );
    // A version-2 design (before --second-order) is still read: collect gets as far as the
    // missing runs.
    let current = read(&design);
    let v2 = current
        .replacen("\"version\": 3", "\"version\": 2", 1)
        .replacen("\n  \"second_order\": false,", "", 1);
    assert!(
        !v2.contains("second_order") && v2.contains("\"version\": 2"),
        "{v2}"
    );
    std::fs::write(&design, &v2).unwrap();
    bad_input(&["collect", out.to_str().unwrap()], &["not done yet"]);
    // A design written before `xi_switches` became `aniso_share` (version 1) is refused by
    // a slice, by collect and by a resume, with the reason.
    let old = v2.replacen("\"version\": 2", "\"version\": 1", 1);
    std::fs::write(&design, old).unwrap();
    let refused = [
        "design version 1 (this poromix reads 3)",
        "xi_switches",
        "version 2 designs",
    ];
    bad_input(
        &[
            "sensitivity",
            "--design",
            design.to_str().unwrap(),
            "--slice",
            "1/2",
        ],
        &refused,
    );
    bad_input(&["collect", out.to_str().unwrap()], &refused);
    bad_input(
        &with(&["--vary", "cells.k_g=1e-7:1e-5", "--samples", "4"]),
        &refused,
    );
    let help = poromix().args(["sensitivity", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&help.stdout);
    assert!(help.status.success() && text.contains("--emit-jobs") && text.contains("Examples"));
}

#[test]
fn the_viscosity_page_and_figures_are_what_reproduce_makes() {
    use poromix::report::viscosity as report_viscosity;
    use poromix::study::viscosity;
    let base = poromix::presets::load(viscosity::VISCOSITY_PRESET)
        .unwrap()
        .params;
    let runs = viscosity::compare(&base, 2).unwrap();
    assert!(runs.iter().all(|r| r.run.completed()));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (file, svg) in [
        (
            "viscosity-switches.svg",
            report_viscosity::switches_svg(&runs),
        ),
        ("viscosity-probe.svg", report_viscosity::probe_svg(&runs)),
    ] {
        assert_eq!(
            read(&root.join("assets").join(file)),
            svg,
            "assets/{file} is stale: `poromix reproduce --out DIR` and copy DIR/figures/{file}"
        );
    }
    let page = read(&root.join("docs/src/viscosity.md"));
    let table = report_viscosity::markdown(&runs, "poromix reproduce");
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| ")).collect();
    assert_eq!(rows.len(), 1 + viscosity::VISCOSITIES.len());
    for row in rows {
        assert!(
            page.contains(row),
            "docs/src/viscosity.md lacks the row `{row}` of `poromix reproduce`'s table"
        );
    }
    // What the paper hoped for, measured: enough viscosity stops the switching. The
    // switching episodes (crossings of ½ by the probe's daily anisotropic share) are a
    // property of the tissue: the same at Δt and Δt/2, where per-step switches double.
    let episodes = |r: &viscosity::ViscosityRun, half: bool| {
        let o = if half { &r.half_step } else { &r.outcomes };
        o.probe_switching_episodes()
    };
    assert!(episodes(&runs[0], false) >= 2);
    assert_eq!(episodes(&runs[0], true), episodes(&runs[0], false));
    assert_eq!(episodes(runs.last().unwrap(), false), 0);
    let share = |r: &viscosity::ViscosityRun| r.outcomes.outcomes().aniso_share;
    assert!(share(&runs[0]) > 0.05 && share(runs.last().unwrap()) == 0.0);
}

#[test]
fn kept_runs_are_the_same_runs_with_their_files() {
    let tmp = tempfile::tempdir().unwrap();
    let plain = tmp.path().join("plain");
    assert!(
        poromix()
            .args(study(&plain, "morris", "1"))
            .output()
            .unwrap()
            .status
            .success()
    );
    let kept = tmp.path().join("kept");
    let mut args = study(&kept, "morris", "1");
    args.push("--keep-runs".into());
    let o = poromix().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The outcomes do not depend on whether the files are kept.
    assert_eq!(
        read(&kept.join("samples.csv")),
        read(&plain.join("samples.csv"))
    );
    for run in 0..4 {
        let dir = kept.join("runs").join(format!("{run:05}"));
        let summary = read(&dir.join("summary.json"));
        assert!(summary.contains("\"completed\": true"), "{summary}");
        assert!(dir.join("probe.csv").is_file() && dir.join("fields.csv").is_file());
    }
    assert!(!kept.join("runs").join("00004").exists());
    // A slice keeps its runs beside the design too, not under slices/.
    let farm = tmp.path().join("farm");
    let mut emit = study(&farm, "morris", "1");
    emit.extend(["--keep-runs".into(), "--emit-jobs".into(), "1".into()]);
    let o = poromix().args(&emit).output().unwrap();
    let job = String::from_utf8_lossy(&o.stdout).trim().to_string();
    assert!(job.ends_with("--keep-runs"), "{job}");
    let words: Vec<&str> = job.split_whitespace().skip(1).collect();
    assert!(poromix().args(&words).output().unwrap().status.success());
    assert!(
        farm.join("runs")
            .join("00003")
            .join("summary.json")
            .is_file()
    );
}

/// `args` with its `--seed` value replaced.
fn with_seed(mut args: Vec<String>, seed: &str) -> Vec<String> {
    let i = args.iter().position(|a| a == "--seed").unwrap();
    args[i + 1] = seed.to_string();
    args
}

/// Emits a study's jobs (`--emit-jobs k`) and returns them.
fn emit(args: Vec<String>, k: usize) -> Vec<String> {
    let mut args = args;
    args.extend(["--emit-jobs".to_string(), k.to_string()]);
    let o = poromix().args(&args).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

/// Another study's rows are refused with exit 2, saying so: a slice of another study (of
/// another seed) among the slices, the slices of a design.json whose seed was edited since,
/// and a study into a folder of another design says what differs.
#[test]
fn collect_and_a_resume_refuse_another_studys_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    run_jobs(&emit(study(&a, "morris", "2"), 2));
    collect_ok(&a);
    let b = tmp.path().join("b");
    run_jobs(&emit(with_seed(study(&b, "morris", "2"), "4"), 2)[1..]);
    let slice = "slices/slice-0001-of-0002.csv";
    std::fs::copy(a.join(slice), b.join(slice)).unwrap();
    bad_input(
        &["collect", b.to_str().unwrap()],
        &[
            "slice-0001-of-0002.csv",
            "row is of study",
            "belongs to another study",
        ],
    );
    let design = a.join("design.json");
    std::fs::write(
        &design,
        read(&design).replacen("\"seed\": 3", "\"seed\": 5", 1),
    )
    .unwrap();
    bad_input(
        &["collect", a.to_str().unwrap()],
        &["row is of study", "the design was edited"],
    );
    let args = study(&a, "morris", "2");
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    bad_input(&args, &["holds another study", "seed: 5 ≠ 3"]);
}

/// A tampered design.json is refused with one line and exit 2, before anything is
/// allocated for it: `samples` = 1e18 or 1e9, an unknown factor, an inverted range.
#[test]
fn a_tampered_design_is_refused_before_anything_is_allocated() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("t");
    emit(study(&out, "morris", "2"), 1);
    let design = out.join("design.json");
    let good: serde_json::Value = serde_json::from_str(&read(&design)).unwrap();
    let tamper = |edit: &dyn Fn(&mut serde_json::Value), needles: &[&str]| {
        let mut d = good.clone();
        edit(&mut d);
        std::fs::write(&design, serde_json::to_string_pretty(&d).unwrap()).unwrap();
        let path = design.to_str().unwrap();
        bad_input(
            &["sensitivity", "--design", path, "--slice", "1/1"],
            needles,
        );
        bad_input(&["collect", out.to_str().unwrap()], needles);
    };
    tamper(
        &|d| d["samples"] = serde_json::json!(1_000_000_000_000_000_000u64),
        &[
            "samples 1000000000000000000: out of range",
            "at most 1000000 runs",
        ],
    );
    tamper(
        &|d| d["samples"] = serde_json::json!(1_000_000_000u64),
        &["samples 1000000000: out of range"],
    );
    tamper(
        &|d| d["factors"][0]["key"] = "cells.k_gg".into(),
        &["cells.k_gg"],
    );
    tamper(
        &|d| {
            let f = &mut d["factors"][1];
            let (lo, hi) = (f["lo"].clone(), f["hi"].clone());
            (f["lo"], f["hi"]) = (hi, lo);
        },
        &["cells.beta", "must be below"],
    );
}

/// A samples.csv cut inside a multi-byte character resumes (its damaged tail dropped); one
/// that is /dev/zero is refused after one row's bytes instead of being read without end.
#[test]
fn a_damaged_samples_file_resumes_and_a_device_is_not_read_to_its_end() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("d");
    let args = study(&out, "morris", "2");
    assert!(poromix().args(&args).output().unwrap().status.success());
    let samples = out.join("samples.csv");
    let whole = read(&samples);
    let lines: Vec<&str> = whole.split_inclusive('\n').collect();
    let mut cut = lines[..4].concat().into_bytes();
    // A row of a killed study cut inside the two bytes of an "é".
    cut.extend_from_slice(&"5,é".as_bytes()[..3]);
    std::fs::write(&samples, cut).unwrap();
    let o = poromix().args(&args).output().unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("3 runs already done, 5 to go"), "{stdout}");
    assert_eq!(read(&samples), whole);
    #[cfg(unix)]
    {
        std::fs::remove_file(&samples).unwrap();
        std::os::unix::fs::symlink("/dev/zero", &samples).unwrap();
        let o = poromix()
            .args(&args)
            .timeout(std::time::Duration::from_secs(120))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert!(stderr.contains("not a samples file"), "{stderr}");
    }
}
