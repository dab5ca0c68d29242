//! `report.html`: one page for a race (plots embedded as data URIs, no
//! network): the replay, when the folder has a `race.mp4`, as a `<video>`
//! of that relative path (the page's one outside file, next to it); the
//! result table (each runner's style, its congestion counts, its peak
//! lateral jerks and whether it fell), the summary figures, where this race falls beside the published
//! figures' bands (never a pass or fail: a band is for many races) and the
//! congestion events of every kind with their severity.

use crate::error::{InputError, SimError};
use crate::figures::RaceFigures;
use crate::output::OutputDir;
use crate::plots::PLOT_FILES;
use crate::race_folder::{RaceFolder, RaceSummary};
use crate::render::event_colour;
use crate::sim::RunnerResult;
use crate::sim::components::{CongestionEvent, EventKind};
use crate::validation::{tolerance_text, validate};
use base64::Engine;
use std::fmt::Write as _;
use std::path::Path;

/// `s` safe in HTML text and attributes.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The report's first script: counts the page's script errors (a headless
/// browser reads them from `<body>`).
const ERRORS_SCRIPT: &str = "window.__errors=0;window.addEventListener('error',function(){window.__errors++;});\
     window.addEventListener('unhandledrejection',function(){window.__errors++;});\
     (function(){var e=console.error;console.error=function(){window.__errors++;return e.apply(console,arguments);};})();";

/// The report's last script: how many images decoded and how many script
/// errors happened, and the video's readyState and duration (s) or its
/// media error, as attributes of `<body>`.
const CHECK_SCRIPT: &str = "var v=document.getElementById('replay');function videoState(){if(!v){return;}var b=document.body;\
     b.setAttribute('data-video-ready-state',v.readyState);b.setAttribute('data-video-duration',v.duration);\
     if(v.error){b.setAttribute('data-video-error',v.error.code+' '+v.error.message);}}\
     if(v){v.addEventListener('loadeddata',videoState);v.addEventListener('error',videoState);videoState();}\
     window.addEventListener('load',function(){var ok=0;var imgs=document.images;\
     for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0){ok++;}}\
     document.body.setAttribute('data-images-loaded',ok);document.body.setAttribute('data-images',imgs.length);\
     document.body.setAttribute('data-errors',window.__errors);videoState();});";

/// Whether the folder's `report.html` holds the Inspector (`render`
/// rewrites a report as it was: `race --no-inspector` leaves it out).
pub fn has_inspector(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("report.html")).is_ok_and(|h| h.contains("id=\"gi-meta\""))
}

/// The replay video a report embeds, next to `report.html`.
pub const VIDEO_FILE: &str = "race.mp4";

/// Checks that every plot `report.html` embeds is in `dir/plots/`: `render`
/// rewrites a folder's report, and a folder whose plots were removed is
/// refused (exit 2, the first missing plot named) before anything is drawn.
/// The plots are not made again: `render` replays a folder, and the plots
/// are `race`'s (`race --no-plots` writes no report either).
pub fn check_plots(dir: &Path) -> Result<(), InputError> {
    for name in PLOT_FILES {
        let path = dir.join("plots").join(name);
        if !path.is_file() {
            let mut e = InputError::file(
                path.display().to_string(),
                format!("missing: report.html embeds the race's plots, and plots/{name} is not a file"),
            );
            e.allowed = Some(
                "the plots/ folder `race` wrote beside report.html (run `race` again, or remove report.html)"
                    .to_string(),
            );
            return Err(e);
        }
    }
    Ok(())
}

/// Writes `dir/report.html` from the race folder `dir` (after its plots,
/// and after `race.mp4` where there is one: the page embeds the video
/// only when it exists as the report is written).
pub fn write_report(dir: &Path, inspector: bool) -> Result<(), SimError> {
    let folder = RaceFolder::read(dir)?;
    let summary = &folder.summary;
    let figures = RaceFigures::from_folder(&folder);
    let rows = validate(std::slice::from_ref(&figures));
    let mut h = String::new();
    let name = escape(&summary.scenario);
    let scripts: &[&str] = if inspector {
        &[ERRORS_SCRIPT, crate::inspector::SCRIPT, CHECK_SCRIPT]
    } else {
        &[ERRORS_SCRIPT, CHECK_SCRIPT]
    };
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">{}<title>{name} - race report</title>\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1250px}}table{{border-collapse:collapse;margin:1em 0}}\
         td,th{{border:1px solid #999;padding:3px 8px;text-align:right}}th{{background:#eee}}img{{max-width:100%;display:block;margin:1em 0}}\
         tr.fell td{{background:#eee;color:#555}}</style></head><body>\n\
         <script>{ERRORS_SCRIPT}</script>\n<h1>{name}</h1>\n<p>Seed {}, dt {} s, {} m, {} ticks; winning time {:.3} s.</p>\n",
        crate::csp::csp_meta(scripts),
        summary.seed,
        json(&summary.dt),
        json(&summary.race_distance_m),
        summary.ticks,
        summary.winner_time_s.unwrap_or(f64::NAN)
    );
    if dir.join(VIDEO_FILE).is_file() {
        // Relative: the page and the video move together, and nothing is
        // fetched from a network.
        let _ = writeln!(
            h,
            "<h2>Replay</h2>\n<video id=\"replay\" controls preload=\"auto\" src=\"{VIDEO_FILE}\" \
             style=\"max-width:100%;display:block;margin:1em 0\"></video>"
        );
    }
    if inspector {
        h.push_str(&crate::inspector::section(&folder));
    }
    result_table(&mut h, summary);
    figures_table(&mut h, &rows);
    h.push_str("</table>\n");
    events_table(&mut h, summary, &folder.events);
    h.push_str("<h2>Plots</h2>\n");
    for name in PLOT_FILES {
        let path = dir.join("plots").join(name);
        let label = path.display().to_string();
        let bytes = crate::input_file::read_bytes(&path, &label, "the race folder's plot")?;
        let _ = writeln!(
            h,
            "<img alt=\"{name}\" src=\"data:image/png;base64,{}\">",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        );
    }
    // Lets a headless browser check the page (CHECK_SCRIPT).
    let _ = writeln!(h, "<script>{CHECK_SCRIPT}</script>");
    h.push_str("</body></html>\n");
    let out = OutputDir::prepare(dir, true)?;
    out.write_with("report.html", |w| w.write_all(h.as_bytes()))
}

/// The published figures' rows for one race: where it falls beside each
/// band, never pass or fail.
fn figures_table(h: &mut String, rows: &[crate::validation::ValidationRow]) {
    // One race is one draw of the model: a band is for a figure over many
    // races (`validate` judges the model there), so this table says only
    // where the race falls, never pass or fail (issue #39, point 7).
    h.push_str(
        "</table>\n<h2>This race beside the published figures</h2>\n<p>The published bands are for a figure \
         over many races: one race varies from race to race, and falling outside a band says nothing about the \
         model. <code>greyhound-sim validate --races 200</code> judges the model against them.</p>\n\
         <table><tr><th>figure</th><th>published</th><th>source</th><th>this race</th><th>band (over many races)</th>\
         <th>this race is</th></tr>\n",
    );
    for r in rows {
        let tol = escape(&tolerance_text(r.tolerance));
        let _ = writeln!(
            h,
            "<tr><td style=\"text-align:left\">{} {}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{tol}</td><td>{}</td></tr>",
            escape(r.figure),
            if r.unit.is_empty() {
                String::new()
            } else {
                format!("({})", escape(r.unit))
            },
            escape(r.published),
            escape(r.source),
            r.mean,
            if !r.mean.is_finite() {
                "not measured"
            } else if r.pass {
                "inside the band"
            } else {
                "outside the band"
            }
        );
    }
}

/// A number of `digits` decimals, or `-` where the summary has none (a
/// fallen runner's finish time, a figure older folders lack).
fn cell(v: impl Into<Option<f64>>, digits: usize) -> String {
    v.into()
        .filter(|x| !x.is_nan())
        .map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// `v` as `summary.json` writes it (`525.0`, not `525`; a style's name).
fn json(v: &impl serde::Serialize) -> String {
    serde_json::to_string(v)
        .unwrap_or_default()
        .trim_matches('"')
        .to_string()
}

/// The result table: runners by place (those without one, fallen or not
/// finished, last), with style, time, top speed, path length, congestion
/// counts and peak lateral jerks (`-` in a folder written before them); a
/// fallen runner's row says so.
fn result_table(h: &mut String, summary: &RaceSummary) {
    h.push_str(
        "<h2>Result</h2>\n<table><tr><th>place</th><th>box</th><th>style</th><th>time (s)</th>\
         <th>top speed (m/s)</th><th>path (m)</th><th>bumps</th><th>checks</th><th>crowds</th>\
         <th>peak jerk (m/s³)</th><th>first-bend entry jerk (m/s³)</th><th>fell</th></tr>\n",
    );
    let mut runners: Vec<&RunnerResult> = summary.runners.iter().collect();
    runners.sort_by_key(|r| r.place.unwrap_or(usize::MAX));
    for r in runners {
        let fell = r.fell;
        let _ = writeln!(
            h,
            "<tr{}><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
             <td>{}</td><td>{}</td><td>{}</td></tr>",
            if fell { " class=\"fell\"" } else { "" },
            r.place.map_or("-".into(), |p| p.to_string()),
            r.box_number,
            escape(&json(&r.style)),
            cell(r.finish_time_s, 3),
            cell(r.top_speed_mps, 2),
            cell(r.path_length_m, 1),
            r.bumps,
            r.checks,
            r.crowds,
            cell(r.peak_jerk, 2),
            cell(r.peak_entry_jerk, 2),
            if fell { "fell" } else { "" }
        );
    }
    h.push_str("</table>\n");
}

/// What an event's severity measures, with its unit.
fn severity_meaning(kind: EventKind) -> &'static str {
    match kind {
        EventKind::Bump => "relative normal speed (m/s)",
        EventKind::Check => "speed lost (m/s) or forced yaw rate (rad/s)",
        EventKind::Crowd => "lateral room lacking (m)",
        EventKind::Fall => "speed at the fall (m/s)",
        EventKind::Fence => "speed into the fence (m/s)",
    }
}

/// The congestion events: the race's totals by kind, then one row per
/// event in time order, its kind in the colour of its mark in the plot
/// and replay, with its severity.
fn events_table(h: &mut String, summary: &RaceSummary, events: &[CongestionEvent]) {
    h.push_str("<h2>Congestion events</h2>\n");
    let _ = writeln!(
        h,
        "<p>Bumps {}, checks {}, crowds {}, falls {}.</p>",
        summary.bumps, summary.checks, summary.crowds, summary.falls
    );
    if events.is_empty() {
        h.push_str("<p>No congestion events.</p>\n");
        return;
    }
    h.push_str(
        "<table><tr><th>tick</th><th>t (s)</th><th>kind</th><th>box</th><th>other box</th><th>section</th>\
         <th>distance (m)</th><th>x (m)</th><th>y (m)</th><th>severity</th></tr>\n",
    );
    for e in events {
        let [r, g, b] = event_colour(e.kind);
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{:.2}</td><td style=\"color:#{r:02x}{g:02x}{b:02x};font-weight:bold\">{}</td>\
             <td>{}</td><td>{}</td><td>{}</td><td>{:.1}</td><td>{:.2}</td><td>{:.2}</td><td>{:.3}</td></tr>",
            e.tick,
            e.time,
            e.kind.name(),
            e.box_a,
            e.box_b.map_or(String::new(), |b| b.to_string()),
            e.section.replace('_', " "),
            e.distance,
            e.position.x,
            e.position.y,
            e.severity
        );
    }
    h.push_str("</table>\n<p>Severity: ");
    let meanings: Vec<String> = EventKind::ALL
        .iter()
        .map(|&k| format!("{}: {}", k.name(), severity_meaning(k)))
        .collect();
    h.push_str(&meanings.join("; "));
    h.push_str(".</p>\n");
}

impl crate::sim::Race {
    /// Runs the race to its end into the folder `dir` and writes the same
    /// folder as the `race` command does: [`Race::run_to_folder`]'s files,
    /// then the plots (`plots/`) and `report.html` with its Inspector,
    /// own factors included (their columns in `runners.csv` are read by
    /// header, so they appear among the Inspector's arrows). `summary.json`
    /// says complete only once the plots and the report exist, as the
    /// command's does. Returns the outcome, or the fault that stopped it.
    ///
    /// [`Race::run_to_folder`]: crate::sim::Race::run_to_folder
    pub fn run_to_report_folder(
        &mut self,
        scenario: &crate::scenario::Scenario,
        dir: &Path,
        force: bool,
    ) -> Result<crate::sim::RaceOutcome, SimError> {
        use crate::race_files::{run_files, write_scenario, write_summary};
        let out = OutputDir::for_run(dir, force)?;
        write_scenario(&out, scenario)?;
        let (outcome, result) = run_files(self, &out, scenario.outputs.record_every)?;
        // The plots read the folder: a summary marked incomplete first, as
        // the command writes it.
        let pending = SimError::Runtime("stopped before the plots and report.html were written".into());
        write_summary(
            &out,
            scenario,
            &outcome,
            Some(result.as_ref().err().unwrap_or(&pending)),
        )?;
        let result = result.and_then(|()| {
            crate::plots::write_plots(out.path(), None)?;
            write_report(out.path(), true)
        });
        write_summary(&out, scenario, &outcome, result.as_ref().err())?;
        result.map(|()| outcome)
    }
}
