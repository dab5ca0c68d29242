//! `report.html`: one self-contained page for a race (plots embedded as
//! data URIs, no network): the result table, the summary figures, the
//! validation rows for this race and the congestion events.

use crate::error::SimError;
use crate::figures::RaceFigures;
use crate::output::OutputDir;
use crate::plots::PLOT_FILES;
use crate::race_files::EVENTS_FILE;
use crate::race_folder::RaceFolder;
use crate::validation::{tolerance_text, validate};
use base64::Engine;
use std::fmt::Write as _;
use std::path::Path;

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Writes `dir/report.html` from the race folder `dir` (after its plots).
pub fn write_report(dir: &Path) -> Result<(), SimError> {
    let folder = RaceFolder::read(dir)?;
    let summary = &folder.summary;
    let figures = RaceFigures::from_folder(&folder);
    let rows = validate(std::slice::from_ref(&figures));
    let mut h = String::new();
    let name = escape(summary["scenario"].as_str().unwrap_or(""));
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name} - race report</title>\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1250px}}table{{border-collapse:collapse;margin:1em 0}}\
         td,th{{border:1px solid #999;padding:3px 8px;text-align:right}}th{{background:#eee}}img{{max-width:100%;display:block;margin:1em 0}}\
         .fail{{color:#b00;font-weight:bold}}</style></head><body>\n<h1>{name}</h1>\n<p>Seed {}, dt {} s, {} m, {} ticks; winning time {:.3} s.</p>\n",
        summary["seed"],
        summary["dt"],
        summary["race_distance_m"],
        summary["ticks"],
        summary["winner_time_s"].as_f64().unwrap_or(f64::NAN)
    );
    h.push_str("<h2>Result</h2>\n<table><tr><th>place</th><th>box</th><th>time (s)</th><th>top speed (m/s)</th><th>bumps</th><th>checks</th></tr>\n");
    let mut runners: Vec<&serde_json::Value> = summary["runners"]
        .as_array()
        .map(|a| a.iter().collect())
        .unwrap_or_default();
    runners.sort_by_key(|r| r["place"].as_u64().unwrap_or(u64::MAX));
    for r in runners {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.2}</td><td>{}</td><td>{}</td></tr>",
            r["place"].as_u64().map_or("-".into(), |p| p.to_string()),
            r["box"],
            r["finish_time_s"].as_f64().unwrap_or(f64::NAN),
            r["top_speed_mps"].as_f64().unwrap_or(f64::NAN),
            r["bumps"],
            r["checks"]
        );
    }
    h.push_str("</table>\n<h2>Published figures, this race</h2>\n<table><tr><th>figure</th><th>published</th><th>source</th><th>this race</th><th>tolerance</th><th>result</th></tr>\n");
    for r in &rows {
        let tol = escape(&tolerance_text(r.tolerance));
        let _ = writeln!(
            h,
            "<tr><td style=\"text-align:left\">{} {}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{tol}</td><td{}>{}</td></tr>",
            escape(r.figure),
            if r.unit.is_empty() {
                String::new()
            } else {
                format!("({})", escape(r.unit))
            },
            escape(r.published),
            escape(r.source),
            r.mean,
            if r.pass { "" } else { " class=\"fail\"" },
            if r.pass { "pass" } else { "fail" }
        );
    }
    h.push_str("</table>\n<h2>Congestion events</h2>\n");
    // The events as written, cell for cell (the typed rows would have to
    // be formatted again to show the same text).
    let path = dir.join(EVENTS_FILE);
    let events = std::fs::read_to_string(&path).map_err(|e| SimError::io(&path, e))?;
    let mut lines = events.lines();
    let header = lines.next().unwrap_or_default();
    let body: Vec<&str> = lines.collect();
    if body.is_empty() {
        h.push_str("<p>No bumps or checks.</p>\n");
    } else {
        h.push_str("<table><tr>");
        for c in header.split(',') {
            let _ = write!(h, "<th>{}</th>", escape(c));
        }
        h.push_str("</tr>\n");
        for l in body {
            h.push_str("<tr>");
            for c in l.split(',') {
                let _ = write!(h, "<td>{}</td>", escape(c));
            }
            h.push_str("</tr>\n");
        }
        h.push_str("</table>\n");
    }
    h.push_str("<h2>Plots</h2>\n");
    for name in PLOT_FILES {
        let path = dir.join("plots").join(name);
        let bytes = std::fs::read(&path).map_err(|e| SimError::io(&path, e))?;
        let _ = writeln!(
            h,
            "<img alt=\"{name}\" src=\"data:image/png;base64,{}\">",
            base64::engine::general_purpose::STANDARD.encode(bytes)
        );
    }
    // Lets a headless browser check the page: how many images decoded and
    // how many script errors happened, as attributes of <body>.
    h.push_str(
        "<script>window.__errors=0;window.addEventListener('error',function(){window.__errors++;});\
         window.addEventListener('load',function(){var ok=0;var imgs=document.images;\
         for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0){ok++;}}\
         document.body.setAttribute('data-images-loaded',ok);document.body.setAttribute('data-images',imgs.length);\
         document.body.setAttribute('data-errors',window.__errors);});</script>\n",
    );
    h.push_str("</body></html>\n");
    let out = OutputDir::prepare(dir, true)?;
    out.write_with("report.html", |w| w.write_all(h.as_bytes()))
}
