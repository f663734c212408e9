//! `index.html`: the tables and plots on one self-contained page.
//!
//! Relative links only and no scripts, fonts or styles from elsewhere, so the folder can be
//! zipped, mailed or served as it is. No build time is printed, so the page is as
//! reproducible as the tables.

use crate::table::Table;

/// A plot shown on the page.
#[derive(Debug, Clone)]
pub struct PagePlot {
    /// Caption.
    pub caption: String,
    /// PNG path relative to the page.
    pub png: String,
    /// SVG path relative to the page.
    pub svg: String,
}

/// A section of the page: a heading, optional text, tables and plots.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// Heading.
    pub title: String,
    /// Explanatory paragraph.
    pub text: String,
    /// Tables to show (with a link to their CSV).
    pub tables: Vec<Table>,
    /// Plots to show.
    pub plots: Vec<PagePlot>,
}

/// Escapes text for HTML element content and attribute values.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

const STYLE: &str = "body{font-family:sans-serif;margin:1.5em;color:#222}\
h1{font-size:1.6em}h2{margin-top:2em;border-bottom:1px solid #ccc}\
.scroll{overflow-x:auto;max-width:100%}\
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}\
th,td{border:1px solid #ccc;padding:2px 6px;white-space:nowrap}th{background:#f0f0f0}\
td.num{text-align:right;font-variant-numeric:tabular-nums}\
figure{display:inline-block;margin:0.5em 1em 1em 0;vertical-align:top}\
figure img{max-width:900px;width:100%;border:1px solid #ddd}\
.warn{color:#a40}";

fn table_html(t: &Table, out: &mut String) {
    out.push_str(&format!(
        "<p>{} rows — <a href=\"{}\">{}</a></p>\n<div class=\"scroll\"><table data-table=\"{}\">\n<thead><tr>",
        t.rows.len(),
        escape(&t.csv_name()),
        escape(&t.csv_name()),
        escape(&t.name)
    ));
    for h in &t.header {
        out.push_str(&format!("<th>{}</th>", escape(h)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in &t.rows {
        out.push_str("<tr>");
        for cell in row {
            let class = match cell {
                crate::table::Cell::Num(_) | crate::table::Cell::Int(_) => " class=\"num\"",
                _ => "",
            };
            out.push_str(&format!("<td{class}>{}</td>", escape(&cell.display_text())));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table></div>\n");
}

/// The whole page.
pub fn page(title: &str, intro: &[String], warnings: &[String], sections: &[Section]) -> String {
    let mut out = String::new();
    out.push_str("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    out.push_str(&format!(
        "<title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n",
        escape(title)
    ));
    out.push_str(&format!("<h1>{}</h1>\n", escape(title)));
    for p in intro {
        out.push_str(&format!("<p>{}</p>\n", escape(p)));
    }
    if !warnings.is_empty() {
        out.push_str("<h2>Problems</h2>\n<ul class=\"warn\">\n");
        for w in warnings {
            out.push_str(&format!("<li>{}</li>\n", escape(w)));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("<p>Contents: ");
    let links: Vec<String> = sections
        .iter()
        .enumerate()
        .map(|(i, s)| format!("<a href=\"#s{i}\">{}</a>", escape(&s.title)))
        .collect();
    out.push_str(&links.join(" · "));
    out.push_str("</p>\n");
    for (i, s) in sections.iter().enumerate() {
        out.push_str(&format!("<h2 id=\"s{i}\">{}</h2>\n", escape(&s.title)));
        if !s.text.is_empty() {
            out.push_str(&format!("<p>{}</p>\n", escape(&s.text)));
        }
        for p in &s.plots {
            out.push_str(&format!(
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{} (<a href=\"{}\">SVG</a>)</figcaption></figure>\n",
                escape(&p.png),
                escape(&p.caption),
                escape(&p.caption),
                escape(&p.svg)
            ));
        }
        for t in &s.tables {
            table_html(t, &mut out);
        }
    }
    out.push_str("</body>\n</html>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(
            escape("<a href=\"x\">&'"),
            "&lt;a href=&quot;x&quot;&gt;&amp;&#39;"
        );
    }
}
