//! The sweep's summary files: `sweep.csv` (one row per point and metric),
//! `sweep.json`, `sweep.md`, `sweep.png` (the response curves) and
//! `sweep.html` (the table and the curves on one self-contained page).
//! Every interval is a 95 % interval of its own point (or of its own
//! difference), not a simultaneous band over the points: the files say so.

use super::{Sweep, SweepRow};
use crate::batch::MetricKind;
use crate::error::SimError;
use crate::output::OutputDir;
use crate::plots::{Curve, CurvePoint, Panel, write_sweep_plot};
use crate::track::{changes_line, derived_geometry, geometry_changes};
use base64::Engine as _;
use std::fmt::Write as _;

/// What every file says of its intervals.
pub const INTERVALS_NOTE: &str = "Intervals are 95 % intervals of each point (and of each point's paired \
difference from point 0) on its own, not simultaneous over the points.";

/// Writes every summary file of `sweep` with its `table` into `out`.
pub fn write_all(sweep: &Sweep, table: &[SweepRow], out: &OutputDir) -> Result<(), SimError> {
    out.write_with("sweep.csv", |w| w.write_all(csv(sweep, table).as_bytes()))?;
    out.write_with("sweep.json", |w| {
        serde_json::to_writer_pretty(&mut *w, &json(sweep, table))?;
        writeln!(w)
    })?;
    out.write_with("sweep.md", |w| w.write_all(markdown(sweep, table).as_bytes()))?;
    let title = format!(
        "{}: {} races per point, each point minus point 0 on common seeds",
        sweep.scenarios[0].name, sweep.seeds.races
    );
    write_sweep_plot(
        out,
        (&title, &settings_line(sweep)),
        &sweep.x_desc(),
        &panels(sweep, table),
    )?;
    let path = out.path().join("sweep.png");
    let png = std::fs::read(&path).map_err(|e| SimError::io(&path, e))?;
    out.write_with("sweep.html", |w| w.write_all(html(sweep, table, &png).as_bytes()))
}

/// `x` to 6 decimals, empty where there is none.
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.6}")
    } else {
        String::new()
    }
}

/// The fields of every axis, in order.
fn field_paths(sweep: &Sweep) -> Vec<&str> {
    sweep
        .axes
        .iter()
        .flat_map(|a| a.fields.iter().map(|f| f.path.as_str()))
        .collect()
}

fn csv(sweep: &Sweep, table: &[SweepRow]) -> String {
    let mut s = format!(
        "point,{},metric,kind,races,mean,mean_lo,mean_hi,difference,difference_lo,difference_hi\n",
        field_paths(sweep).join(",")
    );
    for r in table {
        let values: Vec<&str> = sweep.points[r.point].values.iter().map(|(_, v)| v.as_str()).collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.point,
            values.join(","),
            r.metric,
            kind_name(r.kind),
            r.races,
            num(r.mean.value),
            num(r.mean.lo),
            num(r.mean.hi),
            num(r.difference.value),
            num(r.difference.lo),
            num(r.difference.hi)
        );
    }
    s
}

fn kind_name(kind: MetricKind) -> &'static str {
    match kind {
        MetricKind::WinShare => "win_share",
        MetricKind::Time => "time",
        MetricKind::Events => "events",
        MetricKind::Jerk => "jerk",
        MetricKind::Share => "share",
        MetricKind::Ratio => "ratio",
    }
}

/// A field's values in `sweep.json`: a whole number as the exact integer
/// it was given as (a seed above 2^53 too), a real as its f64.
fn json_values(f: &super::values::FieldValues) -> Vec<serde_json::Value> {
    f.values
        .iter()
        .zip(&f.texts)
        .map(|(&v, text)| {
            let exact = f.whole.then(|| {
                (text.parse::<u64>().map(serde_json::Value::from))
                    .or_else(|_| text.parse::<i64>().map(serde_json::Value::from))
                    .ok()
            });
            exact.flatten().unwrap_or_else(|| serde_json::Value::from(v))
        })
        .collect()
}

fn json(sweep: &Sweep, table: &[SweepRow]) -> serde_json::Value {
    let folders = sweep.point_folders();
    let axes: Vec<serde_json::Value> = sweep
        .axes
        .iter()
        .map(|a| {
            serde_json::Value::Array(
                a.fields
                    .iter()
                    .map(|f| serde_json::json!({ "field": f.path, "unit": f.unit, "values": json_values(f) }))
                    .collect(),
            )
        })
        .collect();
    let points: Vec<serde_json::Value> = sweep
        .points
        .iter()
        .zip(&folders)
        .map(|(p, f)| {
            let values: serde_json::Map<String, serde_json::Value> =
                p.values.iter().map(|(k, v)| (k.clone(), v.clone().into())).collect();
            let rows: Vec<&SweepRow> = table.iter().filter(|r| r.point == p.index).collect();
            let geometry = geometry_changes(&sweep.scenarios[0], &sweep.scenarios[p.index]);
            serde_json::json!({
                "index": p.index, "folder": f, "values": values, "geometry": geometry, "metrics": rows
            })
        })
        .collect();
    serde_json::json!({
        "scenario": sweep.scenarios[0].name,
        "races": sweep.seeds.races,
        "first_seed": sweep.seeds.first,
        "set": sweep.set,
        "intervals": INTERVALS_NOTE,
        "axes": axes,
        "points": points,
    })
}

/// `e` as `v [lo, hi]` to `d` decimals.
fn with_interval(e: &crate::batch::Estimate, d: usize, signed: bool) -> String {
    let f = |x: f64| {
        if !x.is_finite() {
            "-".to_string()
        } else if signed {
            format!("{x:+.d$}")
        } else {
            format!("{x:.d$}")
        }
    };
    format!("{} [{}, {}]", f(e.value), f(e.lo), f(e.hi))
}

/// The metrics' names in table order.
fn metrics(table: &[SweepRow]) -> Vec<(&str, MetricKind)> {
    table
        .iter()
        .filter(|r| r.point == 0)
        .map(|r| (r.metric.as_str(), r.kind))
        .collect()
}

fn markdown(sweep: &Sweep, table: &[SweepRow]) -> String {
    let paths = field_paths(sweep);
    let mut s = format!(
        "# Sweep: {}\n\n{} points, {} races each on seeds {}..{} (common random numbers){}.\n\n{INTERVALS_NOTE}\n",
        sweep.scenarios[0].name,
        sweep.points.len(),
        sweep.seeds.races,
        sweep.seeds.first,
        sweep.seeds.first + sweep.seeds.races - 1,
        if sweep.set.is_empty() {
            String::new()
        } else {
            format!("; every point with --set {}", sweep.set.join(" "))
        }
    );
    s.push_str(&geometry_md(sweep));
    for (metric, _) in metrics(table) {
        let _ = write!(
            s,
            "\n## {metric}\n\n| point | {} | mean [95 % CI] | minus point 0 [95 % CI] |\n|---|{}---|---|\n",
            paths.join(" | "),
            "---|".repeat(paths.len())
        );
        for r in table.iter().filter(|r| r.metric == metric) {
            let values: Vec<&str> = sweep.points[r.point].values.iter().map(|(_, v)| v.as_str()).collect();
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} |",
                r.point,
                values.join(" | "),
                with_interval(&r.mean, 4, false),
                with_interval(&r.difference, 4, true)
            );
        }
    }
    s
}

/// `sweep.md`'s section of what each point's fields set together beside
/// point 0's (issue #39, point 4): every derived quantity of point 0, then
/// each point's moves.
fn geometry_md(sweep: &Sweep) -> String {
    let mut s = String::from(
        "\n## Derived geometry\n\nWhat the fields set together (a design change named in one field may move these \
         with it). Point 0:\n\n",
    );
    for d in derived_geometry(&sweep.scenarios[0]) {
        let _ = writeln!(s, "- {}: {:.3}", d.quantity, d.value);
    }
    s.push_str("\n| point | moved from point 0 |\n|---|---|\n");
    for p in &sweep.points[1..] {
        let changes = geometry_changes(&sweep.scenarios[0], &sweep.scenarios[p.index]);
        let _ = writeln!(s, "| {} | {} |", p.index, changes_line(&changes));
    }
    s
}

/// The derived quantities that move anywhere in the sweep (short names),
/// or `"none"`.
fn moved_anywhere(sweep: &Sweep) -> String {
    let mut moved: Vec<&str> = Vec::new();
    for sc in &sweep.scenarios[1..] {
        for c in geometry_changes(&sweep.scenarios[0], sc) {
            if c.changed && !moved.contains(&c.short.0) {
                moved.push(c.short.0);
            }
        }
    }
    if moved.is_empty() {
        "none".into()
    } else {
        moved.join(", ")
    }
}

/// Every setting the sweep gave its points, in one line: `--set` for all,
/// then each axis's `--vary` and `--with` fields with their values.
fn settings_line(sweep: &Sweep) -> String {
    let mut parts: Vec<String> = sweep.set.iter().map(|x| format!("--set {x}")).collect();
    for axis in &sweep.axes {
        for f in &axis.fields {
            parts.push(format!("{} {}={}", f.flag, f.path, f.texts.join(",")));
        }
    }
    parts.push(format!("| derived geometry moved: {}", moved_anywhere(sweep)));
    let line = parts.join("  ");
    if line.chars().count() > 190 {
        format!("{}…", line.chars().take(189).collect::<String>())
    } else {
        line
    }
}

/// Where a metric's panel comes in `sweep.png`: the ones users study first
/// (first-bend incidents, falls, checks and crowds, the share interfered
/// with, jerk, box fairness), then the first bend's breakdown, then the
/// rest in table order, the win shares last.
fn panel_rank(metric: &str) -> usize {
    const FIRST: [&str; 7] = [
        "first_bend_incidents",
        "falls per race",
        "checks_and_crowds",
        "share of runners interfered with",
        "mean peak jerk",
        "mean peak entry jerk",
        "box fairness",
    ];
    if let Some(i) = FIRST.iter().position(|f| metric.starts_with(f)) {
        i
    } else if metric.starts_with("first-bend ") {
        10
    } else if metric.starts_with("win share") {
        30
    } else {
        20
    }
}

/// One panel per metric in [`panel_rank`] order, x the first axis's varied
/// field, one curve per combination of the other axes (labelled with every
/// field each of them moves); each point's paired difference from point 0
/// and its own mean.
fn panels(sweep: &Sweep, table: &[SweepRow]) -> Vec<Panel> {
    let x_field = &sweep.axes[0].fields[0];
    let mut metrics = metrics(table);
    metrics.sort_by_key(|(m, _)| panel_rank(m));
    metrics
        .into_iter()
        .map(|(metric, kind)| {
            let mut curves: Vec<Curve> = Vec::new();
            for r in table.iter().filter(|r| r.metric == metric) {
                let p = &sweep.points[r.point];
                let label: Vec<String> = sweep.axes[1..]
                    .iter()
                    .zip(&p.steps[1..])
                    .flat_map(|(a, &s)| a.fields.iter().map(move |f| format!("{}={}", f.path, f.text(s))))
                    .collect();
                let label = label.join(", ");
                let point = CurvePoint {
                    x: x_field.values[p.steps[0]],
                    difference: (r.difference.value, r.difference.lo, r.difference.hi),
                    mean: r.mean.value,
                };
                match curves.iter_mut().find(|c| c.0 == label) {
                    Some(c) => c.1.push(point),
                    None => curves.push((label, vec![point])),
                }
            }
            (metric.to_string(), kind.unit(), curves)
        })
        .collect()
}

/// `s` safe in HTML.
fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page's one script: its images and script errors as attributes of
/// `<body>`, for a headless browser.
const PAGE_SCRIPT: &str = "window.__errors=0;window.addEventListener('error',function(){window.__errors++;});\
     window.addEventListener('load',function(){var ok=0;var imgs=document.images;\
     for(var i=0;i<imgs.length;i++){if(imgs[i].complete&&imgs[i].naturalWidth>0){ok++;}}\
     var c=document.getElementById('curves');document.body.setAttribute('data-curves-width',c?c.naturalWidth:0);\
     document.body.setAttribute('data-images-loaded',ok);document.body.setAttribute('data-images',imgs.length);\
     document.body.setAttribute('data-errors',window.__errors);});";

fn html(sweep: &Sweep, table: &[SweepRow], png: &[u8]) -> String {
    let name = escape(&sweep.scenarios[0].name);
    let paths = field_paths(sweep);
    let mut h = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">{}<title>{name} - sweep</title>\
         <style>body{{font-family:sans-serif;margin:2em;max-width:1700px}}table{{border-collapse:collapse;margin:1em 0}}\
         td,th{{border:1px solid #999;padding:3px 8px;text-align:right}}th{{background:#eee}}img{{max-width:100%;display:block;margin:1em 0}}</style>\
         </head><body>\n<h1>Sweep: {name}</h1>\n<p>{} points, {} races each on seeds {}..{} (common random numbers).</p>\n<p>{}</p>\n\
         <h2>Response curves</h2>\n<img id=\"curves\" alt=\"sweep.png: each metric, each point minus point 0\" src=\"data:image/png;base64,{}\">\n<h2>Table</h2>\n",
        crate::csp::csp_meta(&[PAGE_SCRIPT]),
        sweep.points.len(),
        sweep.seeds.races,
        sweep.seeds.first,
        sweep.seeds.first + sweep.seeds.races - 1,
        escape(INTERVALS_NOTE),
        base64::engine::general_purpose::STANDARD.encode(png)
    );
    let _ = writeln!(
        h,
        "<table><tr><th>metric</th><th>point</th>{}<th>mean [95 % CI]</th><th>minus point 0 [95 % CI]</th></tr>",
        paths
            .iter()
            .map(|p| format!("<th>{}</th>", escape(p)))
            .collect::<String>()
    );
    for r in table {
        let values: String = sweep.points[r.point]
            .values
            .iter()
            .map(|(_, v)| format!("<td>{}</td>", escape(v)))
            .collect();
        let _ = writeln!(
            h,
            "<tr><td style=\"text-align:left\">{}</td><td>{}</td>{values}<td>{}</td><td>{}</td></tr>",
            escape(&r.metric),
            r.point,
            with_interval(&r.mean, 4, false),
            with_interval(&r.difference, 4, true)
        );
    }
    h.push_str(
        "</table>\n<h2>Derived geometry</h2>\n<p>What the fields set together (a design change named in one \
         field may move these with it).</p>\n<table><tr><th>point</th><th>moved from point 0</th></tr>\n",
    );
    for p in &sweep.points {
        let changes = geometry_changes(&sweep.scenarios[0], &sweep.scenarios[p.index]);
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td style=\"text-align:left\">{}</td></tr>",
            p.index,
            escape(&changes_line(&changes))
        );
    }
    let _ = writeln!(h, "</table>\n<script>{PAGE_SCRIPT}</script>\n</body></html>");
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_metrics_users_study_come_first_and_win_shares_last() {
        let names = [
            "win share box 1",
            "winning time (s)",
            "first-bend falls per race",
            "share of runners interfered with",
            "falls per race",
            "first_bend_incidents",
            "box fairness (worst box's win share / best's)",
            "checks_and_crowds",
            "mean peak jerk (m/s^3)",
        ];
        let mut sorted = names.to_vec();
        sorted.sort_by_key(|m| panel_rank(m));
        assert_eq!(
            sorted,
            [
                "first_bend_incidents",
                "falls per race",
                "checks_and_crowds",
                "share of runners interfered with",
                "mean peak jerk (m/s^3)",
                "box fairness (worst box's win share / best's)",
                "first-bend falls per race",
                "winning time (s)",
                "win share box 1",
            ]
        );
    }
}
