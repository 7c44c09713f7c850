//! `documentation/index.html` and a Markdown table, generated from the same variable table.

use crate::{format_real, Access, Causality, Describe, Var, Variability};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub(crate) struct Row {
    pub vr: usize,
    pub name: &'static str,
    pub causality: &'static str,
    pub type_name: &'static str,
    pub unit: &'static str,
    pub start: String,
    pub range: String,
    pub description: &'static str,
}

pub(crate) fn rows<M: Describe>() -> Vec<Row> {
    let model = M::default();
    M::VARIABLES
        .iter()
        .enumerate()
        .map(|(vr, v): (usize, &Var<M>)| {
            let (type_name, start) = match &v.access {
                Access::Real(get, _) => ("Real", format_real(get(&model))),
                Access::Integer(get, _) => ("Integer", get(&model).to_string()),
                Access::Boolean(get, _) => ("Boolean", get(&model).to_string()),
                Access::String(get, _) => ("String", format!("\"{}\"", get(&model))),
            };
            let causality = match (v.causality, v.variability) {
                (Causality::Parameter, Variability::Tunable) => "parameter (tunable)",
                (Causality::Parameter, _) => "parameter",
                (Causality::CalculatedParameter, _) => "calculated parameter",
                (Causality::Input, _) => "input",
                (Causality::Output, _) => "output",
                (Causality::Local, _) => "local",
            };
            let range = match (v.min, v.max) {
                (None, None) => String::new(),
                (lo, hi) => format!(
                    "[{}, {}]",
                    lo.map(format_real).unwrap_or_else(|| "-inf".into()),
                    hi.map(format_real).unwrap_or_else(|| "inf".into())
                ),
            };
            Row {
                vr,
                name: v.name,
                causality,
                type_name,
                unit: v.unit,
                start: if v.has_start() { start } else { String::new() },
                range,
                description: v.description,
            }
        })
        .collect()
}

/// A self-contained HTML page listing the FMU's variables.
pub fn documentation_html<M: Describe>() -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str(&format!("<title>{}</title>\n", escape(M::MODEL_IDENTIFIER)));
    out.push_str(
        "<style>body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}\
         td,th{border:1px solid #bbb;padding:.25em .5em;text-align:left}th{background:#eee}</style>\n",
    );
    out.push_str("</head>\n<body>\n");
    out.push_str(&format!(
        "<h1>{}</h1>\n<p>{}</p>\n<p>FMI 2.0 Co-Simulation. GUID <code>{}</code>. \
         Signs: displacements and velocities positive up from static equilibrium; \
         suspension forces act on the body, positive up.</p>\n",
        escape(M::MODEL_IDENTIFIER),
        escape(M::DESCRIPTION),
        escape(&crate::guid::<M>())
    ));
    out.push_str("<table>\n<tr><th>VR</th><th>Name</th><th>Causality</th><th>Type</th><th>Unit</th><th>Start</th><th>Range</th><th>Description</th></tr>\n");
    for r in rows::<M>() {
        out.push_str(&format!(
            "<tr><td>{}</td><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            r.vr,
            escape(r.name),
            r.causality,
            r.type_name,
            escape(r.unit),
            escape(&r.start),
            escape(&r.range),
            escape(r.description)
        ));
    }
    out.push_str("</table>\n");
    let notes: Vec<&str> = M::NOTES
        .split("\n\n")
        .map(str::trim)
        .filter(|p| !p.is_empty())
        .collect();
    if !notes.is_empty() {
        out.push_str("<h2>Defaults and sources</h2>\n");
        for p in notes {
            out.push_str(&format!("<p>{}</p>\n", escape(p)));
        }
    }
    let cited = crate::references::cited_in(&format!("{} {}", M::DESCRIPTION, M::NOTES));
    if !cited.is_empty() {
        out.push_str("<h2>References</h2>\n<ul>\n");
        for r in cited {
            out.push_str(&format!(
                "<li>[{}] {}</li>\n",
                escape(r.key),
                escape(r.text)
            ));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("</body>\n</html>\n");
    out
}

/// The same table in Markdown, for the README.
pub fn variables_markdown<M: Describe>() -> String {
    let mut out = String::from("| VR | Name | Causality | Type | Unit | Start | Range | Description |\n|---|---|---|---|---|---|---|---|\n");
    for r in rows::<M>() {
        out.push_str(&format!(
            "| {} | `{}` | {} | {} | {} | {} | {} | {} |\n",
            r.vr,
            r.name,
            r.causality,
            r.type_name,
            r.unit,
            r.start,
            r.range,
            r.description.replace('|', "\\|")
        ));
    }
    out
}
