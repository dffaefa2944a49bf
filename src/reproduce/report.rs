//! `report.md` and the self-contained `report.html` (figures embedded as base64 data URIs) of
//! a [`Report`]. Both are functions of the report alone (and, for the HTML, of the figure
//! files' bytes): no clock, no paths outside the report folder, so the same results give the
//! same bytes.

use super::{ClaimRow, Report, SectionReport, Verdict};
use std::fmt::Write;
use std::path::Path;

/// The report's Markdown file name.
pub const MARKDOWN_FILE: &str = "report.md";
/// The report's HTML file name.
pub const HTML_FILE: &str = "report.html";

/// The number of rows with each verdict: (reproduced, after an erratum, not reproduced).
pub fn tally<I: IntoIterator<Item = Verdict>>(v: I) -> (usize, usize, usize) {
    v.into_iter().fold((0, 0, 0), |t, v| match v {
        Verdict::Reproduced => (t.0 + 1, t.1, t.2),
        Verdict::AfterErratum(_) => (t.0, t.1 + 1, t.2),
        Verdict::NotReproduced => (t.0, t.1, t.2 + 1),
    })
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn md_row(cells: &[String]) -> String {
    let c: Vec<String> = cells.iter().map(|c| md_cell(c)).collect();
    format!("| {} |\n", c.join(" | "))
}

fn md_header(h: &[&str]) -> String {
    let mut s = md_row(&h.iter().map(|x| x.to_string()).collect::<Vec<_>>());
    s.push('|');
    for _ in h {
        s.push_str("---|");
    }
    s.push('\n');
    s
}

const CHECK_HEADERS: [&str; 7] = [
    "run",
    "quantity",
    "paper",
    "computed",
    "difference",
    "verdict",
    "note",
];

fn check_cells(c: &super::CheckRow) -> Vec<String> {
    vec![
        c.item.clone(),
        c.what.clone(),
        c.printed.clone(),
        c.computed.clone(),
        c.difference.clone(),
        c.verdict.to_string(),
        c.note.clone().unwrap_or_default(),
    ]
}

fn claim_cells(c: &ClaimRow) -> (Vec<String>, String) {
    (c.columns(), c.note.clone().unwrap_or_default())
}

const SUMMARY_HEADERS: [&str; 5] = [
    "section",
    "rows",
    "reproduced",
    "after erratum",
    "not reproduced",
];

/// The summary rows: one per section with its verdict counts, then the total (`all`).
pub fn summary_rows(r: &Report) -> Vec<Vec<String>> {
    let counts = |title: String, t: (usize, usize, usize)| {
        vec![
            title,
            (t.0 + t.1 + t.2).to_string(),
            t.0.to_string(),
            t.1.to_string(),
            t.2.to_string(),
        ]
    };
    let mut rows: Vec<Vec<String>> = r
        .sections
        .iter()
        .map(|sec| counts(sec.title.clone(), tally(sec.verdicts())))
        .collect();
    rows.push(counts(
        "all".into(),
        tally(r.sections.iter().flat_map(SectionReport::verdicts)),
    ));
    rows
}

/// The summary table: one row per section with its verdict counts.
pub fn summary_markdown(r: &Report) -> String {
    let mut s = md_header(&SUMMARY_HEADERS);
    for row in summary_rows(r) {
        s.push_str(&md_row(&row));
    }
    s
}

/// Per run with claims, when a section has claims on several runs: (run, claims reproduced
/// with or without an erratum, claims). Shows which variant (e.g. Fig 6's α2 = 0.5 of the text
/// or 0.7 of the caption) matches what the paper names.
pub fn claims_per_run(sec: &SectionReport) -> Vec<(String, usize, usize)> {
    let mut out: Vec<(String, usize, usize)> = Vec::new();
    for c in &sec.claims {
        let ok = usize::from(c.verdict != Verdict::NotReproduced);
        match out.iter_mut().find(|r| r.0 == c.item) {
            Some(r) => {
                r.1 += ok;
                r.2 += 1;
            }
            None => out.push((c.item.clone(), ok, 1)),
        }
    }
    if out.len() > 1 { out } else { Vec::new() }
}

fn claims_per_run_line(sec: &SectionReport) -> Option<String> {
    let v = claims_per_run(sec);
    (!v.is_empty()).then(|| {
        let parts: Vec<String> = v
            .iter()
            .map(|(run, ok, n)| format!("{run} {ok} of {n}"))
            .collect();
        format!("Named claims reproduced, per run: {}.", parts.join(", "))
    })
}

fn runs_line(sec: &SectionReport) -> String {
    sec.items
        .iter()
        .map(|(name, cmd, config, set)| {
            let set: String = set.iter().map(|s| format!(" --set {s}")).collect();
            format!("`{name}/`: `yawdyn {cmd} {config}{set}`")
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// `report.md`: figures linked by their path relative to the report folder.
pub fn markdown(r: &Report) -> String {
    let mut s = format!("# {}\n\n", r.title);
    s.push_str(
        "Each row puts the paper's printed value or claim beside the value the shipped config \
         computes. Verdicts: *reproduced* (to the printed digits), *reproduced after erratum N* \
         (under the erratum's reading, quoted in the section), *not reproduced* (the computed \
         value and the difference are the evidence). The run record of every folder is its \
         `run.toml`.\n\n",
    );
    s.push_str(&summary_markdown(r));
    for sec in &r.sections {
        let _ = write!(s, "\n## {}\n\n", sec.title);
        let _ = writeln!(s, "**The paper:** {}\n", sec.paper);
        let _ = writeln!(s, "Runs: {}.\n", runs_line(sec));
        if !sec.checks.is_empty() {
            s.push_str(&md_header(&CHECK_HEADERS));
            for c in &sec.checks {
                s.push_str(&md_row(&check_cells(c)));
            }
            s.push('\n');
        }
        if !sec.claims.is_empty() {
            let mut h: Vec<&str> = ClaimRow::HEADERS.to_vec();
            h.push("note");
            s.push_str(&md_header(&h));
            for c in &sec.claims {
                let (mut cells, note) = claim_cells(c);
                cells.push(note);
                s.push_str(&md_row(&cells));
            }
            s.push('\n');
            if let Some(l) = claims_per_run_line(sec) {
                let _ = writeln!(s, "{l}\n");
            }
        }
        for (n, text) in &sec.errata {
            let _ = writeln!(s, "> **Erratum {n}.** {}\n", md_cell(text));
        }
        if let Some(n) = &sec.note {
            let _ = writeln!(s, "{n}\n");
        }
        for f in &sec.figures {
            let _ = writeln!(s, "![{f}]({f})\n");
        }
    }
    s
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 (RFC 4648, with padding).
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for i in 0..4 {
            if i <= chunk.len() {
                out.push(A[((n >> (18 - 6 * i)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

fn verdict_class(v: &str) -> &'static str {
    if v.starts_with("not") {
        "no"
    } else if v.contains("erratum") {
        "err"
    } else {
        "ok"
    }
}

fn html_table(headers: &[&str], rows: &[Vec<String>], verdict_col: usize) -> String {
    let mut s = String::from("<table>\n<tr>");
    for h in headers {
        let _ = write!(s, "<th>{}</th>", esc(h));
    }
    s.push_str("</tr>\n");
    for r in rows {
        s.push_str("<tr>");
        for (i, c) in r.iter().enumerate() {
            if i == verdict_col {
                let _ = write!(s, "<td class=\"{}\">{}</td>", verdict_class(c), esc(c));
            } else {
                let _ = write!(s, "<td>{}</td>", esc(c));
            }
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n");
    s
}

/// `report.html`: the same content, every figure embedded as a data URI (read from `dir`).
pub fn html(r: &Report, dir: &Path) -> std::io::Result<String> {
    let mut s =
        String::from("<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n");
    let _ = writeln!(s, "<title>{}</title>", esc(&r.title));
    s.push_str(
        "<style>\nbody{font-family:sans-serif;max-width:72em;margin:2em auto;padding:0 1em;\
         line-height:1.4}\ntable{border-collapse:collapse;margin:1em 0}\ntd,th{border:1px solid \
         #bbb;padding:.25em .5em;text-align:left;vertical-align:top}\nth{background:#eee}\n\
         td.ok{background:#dff0d8}\ntd.err{background:#fcf8e3}\ntd.no{background:#f2dede}\n\
         blockquote{border-left:4px solid #ccc;margin:1em 0;padding:.2em 1em;color:#333}\n\
         img{max-width:100%;border:1px solid #ddd;margin:.5em 0}\n</style>\n</head>\n<body>\n",
    );
    let _ = writeln!(s, "<h1>{}</h1>", esc(&r.title));
    s.push_str(&html_table(&SUMMARY_HEADERS, &summary_rows(r), usize::MAX));

    for sec in &r.sections {
        let _ = writeln!(s, "<h2 id=\"{}\">{}</h2>", esc(&sec.name), esc(&sec.title));
        let _ = writeln!(s, "<p><b>The paper:</b> {}</p>", esc(&sec.paper));
        let _ = writeln!(s, "<p>Runs: {}.</p>", esc(&runs_line(sec).replace('`', "")));
        if !sec.checks.is_empty() {
            let rows: Vec<Vec<String>> = sec.checks.iter().map(check_cells).collect();
            s.push_str(&html_table(&CHECK_HEADERS, &rows, 5));
        }
        if !sec.claims.is_empty() {
            let mut h: Vec<&str> = ClaimRow::HEADERS.to_vec();
            h.push("note");
            let rows: Vec<Vec<String>> = sec
                .claims
                .iter()
                .map(|c| {
                    let (mut cells, note) = claim_cells(c);
                    cells.push(note);
                    cells
                })
                .collect();
            s.push_str(&html_table(&h, &rows, ClaimRow::HEADERS.len() - 1));
            if let Some(l) = claims_per_run_line(sec) {
                let _ = writeln!(s, "<p>{}</p>", esc(&l));
            }
        }
        for (n, text) in &sec.errata {
            let _ = writeln!(
                s,
                "<blockquote><b>Erratum {n}.</b> {}</blockquote>",
                esc(text)
            );
        }
        if let Some(n) = &sec.note {
            let _ = writeln!(s, "<p>{}</p>", esc(n));
        }
        for f in &sec.figures {
            let bytes = std::fs::read(dir.join(f))?;
            let mime = if f.ends_with(".svg") {
                "image/svg+xml"
            } else {
                "image/png"
            };
            let _ = writeln!(
                s,
                "<figure><img alt=\"{}\" src=\"data:{mime};base64,{}\"><figcaption>{}</figcaption></figure>",
                esc(f),
                base64(&bytes),
                esc(f)
            );
        }
    }
    s.push_str("</body>\n</html>\n");
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_rfc4648_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foob"), "Zm9vYg==");
        assert_eq!(base64(b"fooba"), "Zm9vYmE=");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn tally_counts() {
        let v = [
            Verdict::Reproduced,
            Verdict::AfterErratum(3),
            Verdict::NotReproduced,
            Verdict::Reproduced,
        ];
        assert_eq!(tally(v), (2, 1, 1));
    }

    #[test]
    fn html_escapes() {
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
        assert_eq!(md_cell("a|b"), "a\\|b");
    }
}
