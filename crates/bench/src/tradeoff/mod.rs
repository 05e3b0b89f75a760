//! `harness tradeoff`: what accuracy costs in time, for the knobs a grader really has (the
//! image metric, the render resolution, the particle check), measured on the course's own
//! fixtures and hard cases, written as docs/tradeoff.md with a plot, docs/tradeoff.svg.

pub mod metrics;
pub mod particles;
pub mod plot;
pub mod resolution;
pub mod samples;

use crate::course::Course;
use crate::grade::CheckOptions;
use crate::workspace::Workspace;
use std::fmt::Write;
use std::path::PathBuf;

/// What `harness tradeoff` does.
#[derive(Debug, Clone)]
pub struct TradeoffOptions {
    /// Where tradeoff.md and tradeoff.svg go (docs/ of the workspace by default).
    pub out_dir: Option<PathBuf>,
    /// Repetitions of each metric over the samples, for the clock.
    pub repetitions: usize,
    /// Leave out the resolution knob (it renders every submission four more times).
    pub skip_resolution: bool,
    /// Leave out the particle knob.
    pub skip_particles: bool,
    /// How scenes render.
    pub check: CheckOptions,
}

/// Measures everything and writes the report; an error if it could not (the harness exits 2).
pub fn run(options: &TradeoffOptions) -> anyhow::Result<()> {
    let path = write_report(options)?;
    println!("wrote {}", path.display());
    Ok(())
}

fn write_report(options: &TradeoffOptions) -> anyhow::Result<PathBuf> {
    let quiet = options.check.quiet;
    let progress = |what: &str| {
        if !quiet {
            eprintln!("tradeoff: {what}…");
        }
    };
    // The metric timings depend on the build and on how busy the machine is.
    println!("# {}", crate::Context::now().line());
    let workspace = Workspace::locate();
    let course = Course::load()?;
    let built = samples::build_all(&workspace, &course, &options.check, &progress)?;
    let samples = samples::samples(&workspace, &course, &built, &options.check, &progress)?;
    anyhow::ensure!(
        !samples.is_empty(),
        "no labelled image rendered; nothing to measure"
    );
    progress("scoring every sample with every metric");
    let metric_rows = metrics::measure(&samples, options.repetitions);
    let resolution_rows = if options.skip_resolution {
        Vec::new()
    } else {
        resolution::measure(&workspace, &course, &built, &options.check, &progress)?
    };
    let particle_rows = if options.skip_particles {
        Vec::new()
    } else {
        particles::measure(&progress)
    };
    let out_dir = options
        .out_dir
        .clone()
        .unwrap_or_else(|| workspace.root.join("docs"));
    std::fs::create_dir_all(&out_dir)?;
    let svg = plot::svg(&panels(&metric_rows, &resolution_rows, &particle_rows));
    std::fs::write(out_dir.join("tradeoff.svg"), svg)?;
    let md = markdown(
        &samples,
        &metric_rows,
        &resolution_rows,
        &particle_rows,
        options,
    );
    let path = out_dir.join("tradeoff.md");
    std::fs::write(&path, md)?;
    Ok(path)
}

fn panels(
    metric_rows: &[metrics::MetricRow],
    resolution_rows: &[resolution::ResolutionRow],
    particle_rows: &[particles::ParticleRow],
) -> Vec<plot::Panel> {
    let mut panels = vec![plot::Panel {
        title: "Image metric".into(),
        x_label: "ms per image (log)".into(),
        y_label: "largest |score - canonical|".into(),
        points: metric_rows
            .iter()
            .map(|r| plot::Point {
                label: r.variant.name(),
                x: r.ms_per_image,
                y: r.max_disagreement,
                wrong: !r.misjudged.is_empty(),
            })
            .collect(),
    }];
    if !resolution_rows.is_empty() {
        panels.push(plot::Panel {
            title: "Render resolution".into(),
            x_label: "s per submission run (log)".into(),
            y_label: "verdicts flipped".into(),
            points: resolution_rows
                .iter()
                .map(|r| plot::Point {
                    label: format!("{}x", r.scale),
                    x: r.render_s,
                    y: (r.right.1 - r.right.0) as f64,
                    wrong: r.right.0 != r.right.1,
                })
                .collect(),
        });
    }
    if !particle_rows.is_empty() {
        panels.push(plot::Panel {
            title: "Particle check".into(),
            x_label: "ms to check 10,000 particles (log)".into(),
            y_label: "false alarms".into(),
            points: particle_rows
                .iter()
                .map(|r| plot::Point {
                    label: format!("{} {} {}", r.mode, r.steps, r.reference),
                    x: r.ms_ten_thousand,
                    y: r.false_alarms.0 as f64,
                    wrong: r.false_alarms.0 > 0,
                })
                .collect(),
        });
    }
    panels
}

fn markdown(
    samples: &[samples::Sample],
    metric_rows: &[metrics::MetricRow],
    resolution_rows: &[resolution::ResolutionRow],
    particle_rows: &[particles::ParticleRow],
    options: &TradeoffOptions,
) -> String {
    let mut md = String::new();
    let must_fail = samples.iter().filter(|s| !s.must_pass).count();
    let _ = writeln!(
        md,
        "# What accuracy costs in time\n\nGenerated by `cargo run --release -p harness -- \
         tradeoff` (this copy: {}, adapter `{}`, {} metric repetitions, {} cores, load \
         average {} when it finished); do not edit by hand, run it again. Times are \
         wall-clock on that machine, so compare rows with each other, not with other machines. \
         The plot is [tradeoff.svg](tradeoff.svg): time on x, what it costs in accuracy on y, \
         red where a setting gets a verdict wrong.\n\n![trade-off plot](tradeoff.svg)\n",
        if cfg!(debug_assertions) {
            "a debug build: the harness at opt-level 2, its dependencies (image-compare among \
             them) unoptimised, which inflates image-compare's times"
        } else {
            "a release build"
        },
        options.check.adapter,
        options.repetitions,
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        std::fs::read_to_string("/proc/loadavg")
            .ok()
            .and_then(|l| l.split_whitespace().next().map(str::to_string))
            .unwrap_or_else(|| "unknown".into())
    );
    let _ = writeln!(
        md,
        "The samples are every SSIM scene of the solutions and of the fixtures under \
         `tests/fixtures/` that say what a scene must get: {} images, {} that must pass \
         (solutions, correct variants, the public scenes of cheats) and {must_fail} that must \
         fail. Each was rendered once through the normal build-and-run pipeline (kept under \
         `target/kata/tradeoff/`) and graded against its committed reference at the scene's own \
         pass mark.\n",
        samples.len(),
        samples.len() - must_fail
    );
    md.push_str("## The image metric\n\n");
    md.push_str(
        "| metric | ms per image | ns per px | largest \\|Δ\\| vs canonical | must-fail caught | \
         must-pass passed | misjudged |\n|---|---:|---:|---:|---:|---:|---|\n",
    );
    for r in metric_rows {
        let _ = writeln!(
            md,
            "| {} | {:.2} | {:.2} | {:.4} | {}/{} | {}/{} | {} |",
            r.variant.name(),
            r.ms_per_image,
            r.ns_per_px,
            r.max_disagreement,
            r.caught.0,
            r.caught.1,
            r.passed.0,
            r.passed.1,
            if r.misjudged.is_empty() {
                "none".to_string()
            } else {
                r.misjudged.join(", ")
            }
        );
    }
    md.push_str(&metric_notes(metric_rows, resolution_rows));
    if !resolution_rows.is_empty() {
        md.push_str(
            "\n## Render resolution\n\nEvery labelled submission rendered at a fraction of the \
             scenes' sizes (rounded to multiples of 64), graded with canonical SSIM against the \
             solution rendered at the same size (the cheats that copy references are left out: \
             at other sizes they fail, as hidden variants make them).\n\n\
             | scale | s per submission run | canonical ms per image | verdicts as labelled | flipped |\n\
             |---:|---:|---:|---:|---|\n",
        );
        for r in resolution_rows {
            let _ = writeln!(
                md,
                "| {}x | {:.3} | {:.2} | {}/{} | {} |",
                r.scale,
                r.render_s,
                r.metric_ms,
                r.right.0,
                r.right.1,
                if r.flipped.is_empty() {
                    "none".into()
                } else {
                    r.flipped.join(", ")
                }
            );
        }
        md.push_str(&resolution_notes(resolution_rows));
    }
    if !particle_rows.is_empty() {
        md.push_str(
            "\n## The particle check\n\nEvery hard case of `particles/initial.rs` but the \
             1,000,003-particle one (its 10,000 steps take minutes per setting; `harness bench` \
             times it), with the course's effects and with all five, run in each of the four \
             arithmetics a correct GPU may use, checked against one reference (unfused f32, \
             or f64 rounded to f32) by the policy's tolerances alone. A rejection is a false \
             alarm. The time is the CPU's for checking the course's 10,000-particle scene \
             (reference, bounce traces, comparisons); each readback also costs the GPU a copy.\n\n\
             | check | steps | reference | readbacks | ms (10,000 particles) | largest position error | false alarms | which |\n\
             |---|---:|---|---:|---:|---:|---:|---|\n",
        );
        for r in particle_rows {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {} | {:.1} | {:.3e} | {}/{} | {} |",
                r.mode,
                r.steps,
                r.reference,
                r.readbacks,
                r.ms_ten_thousand,
                r.max_error,
                r.false_alarms.0,
                r.false_alarms.1,
                if r.alarms.is_empty() {
                    "none".into()
                } else {
                    r.alarms.join(", ")
                }
            );
        }
        md.push_str(&particle_notes(particle_rows));
    }
    md
}

/// The metric recommendation, from the figures: canonical SSIM stays the default unless a
/// variant that misjudges nothing saves a real share of a check.
fn metric_notes(
    rows: &[metrics::MetricRow],
    resolution_rows: &[resolution::ResolutionRow],
) -> String {
    let canonical = rows
        .iter()
        .find(|r| r.variant == crate::metric::variants::MetricVariant::Canonical);
    let run_s = resolution_rows
        .iter()
        .find(|r| r.scale == 1.0)
        .map(|r| r.render_s);
    let mut s = String::from("\n");
    let Some(c) = canonical else { return s };
    let cheapest_correct = rows
        .iter()
        .filter(|r| r.misjudged.is_empty() && r.variant != c.variant)
        .min_by(|a, b| a.ms_per_image.total_cmp(&b.ms_per_image));
    let wrong: Vec<String> = rows
        .iter()
        .filter(|r| !r.misjudged.is_empty())
        .map(|r| format!("`{}`", r.variant.name()))
        .collect();
    let _ = write!(
        s,
        "**Recommended (and the default): canonical SSIM over the drawn region, lowest \
         channel.** It costs {:.2} ms per image here",
        c.ms_per_image
    );
    if let Some(run) = run_s {
        let _ = write!(
            s,
            ", against {:.0} ms for the submission's run that renders the scenes, so the metric \
             is {:.1}% of a check's grading time",
            run * 1e3,
            c.ms_per_image / (run * 1e3) * 100.0
        );
    }
    s.push_str(". ");
    if !wrong.is_empty() {
        let _ = write!(
            s,
            "Of the others, {} get at least one fixture's verdict wrong at the scenes' pass \
             marks (see the last column). ",
            wrong.join(", ")
        );
    }
    if let Some(r) = cheapest_correct {
        let _ = write!(
            s,
            "The cheapest variant that misjudges none of these fixtures is `{}`, {:.2} ms per \
             image (it saves {:.2} ms) but disagrees with canonical SSIM by up to {:.4}: with \
             fixtures this far from the pass marks it happens to agree on verdicts, while a \
             submission near the mark could land on the other side, and scores would no longer \
             mean what the course and DESIGN.md say SSIM means. ",
            r.variant.name(),
            r.ms_per_image,
            c.ms_per_image - r.ms_per_image,
            r.max_disagreement
        );
    }
    s.push_str(
        "Luma-only SSIM cannot see a channel swap that keeps brightness, and the whole-image \
         mean lets the background vote; image-compare is a different measure (8x8 tiles, an \
         unnormalised covariance).\n",
    );
    s
}

fn resolution_notes(rows: &[resolution::ResolutionRow]) -> String {
    let full = rows.iter().find(|r| r.scale == 1.0);
    let smallest_stable = rows
        .iter()
        .filter(|r| r.right.0 == r.right.1)
        .min_by(|a, b| a.scale.total_cmp(&b.scale));
    let mut s = String::from("\n**Recommended (and the default): the scenes' own sizes.** ");
    if let (Some(f), Some(m)) = (full, smallest_stable) {
        if m.scale < 1.0 {
            let _ = write!(
                s,
                "{}x still gets every verdict right and saves {:.0} ms per run ({:.0}%), but a \
                 run's time is mostly the child's start-up and adapter, not pixels, and the \
                 diagnoses (mirrored, channel swaps, texture cells) need the detail; \
                 references are blessed at these sizes. ",
                m.scale,
                (f.render_s - m.render_s) * 1e3,
                (f.render_s - m.render_s) / f.render_s * 100.0
            );
        } else {
            s.push_str("Every smaller scale flips at least one verdict. ");
        }
    }
    s.push_str("Larger renders cost more and decide nothing the scenes' sizes do not.\n");
    s
}

fn particle_notes(rows: &[particles::ParticleRow]) -> String {
    let mut s = String::from(
        "\n**Recommended (and the default): an f32 reference in all four arithmetic variants, \
         lockstep every 1-100 steps for the course's scenes (k per scene in ex5.toml), end of \
         run only for the long scene.** ",
    );
    let alarms: Vec<String> = rows
        .iter()
        .filter(|r| r.false_alarms.0 > 0)
        .map(|r| {
            format!(
                "{} after {} steps with an {} reference",
                r.mode, r.steps, r.reference
            )
        })
        .collect();
    if alarms.is_empty() {
        s.push_str("No setting raised a false alarm on the hard cases; ");
    } else {
        let _ = write!(s, "False alarms: {}; ", alarms.join("; "));
    }
    s.push_str(
        "lockstep keeps the error bounded by k steps (it cannot accumulate), so its tolerance \
         stays tight and a wrong dt or bounce shows at the first checkpoint, while each readback \
         costs a GPU copy; an f64 reference is no closer to any real GPU than f32 is (the GPU \
         computes in f32) and costs more, so the f32 variants are the reference.\n",
    );
    s
}
