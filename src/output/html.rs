//! A report a person opens: one self-contained HTML page (styles, tables and SVG plots inline;
//! no script, no font, no image fetched from anywhere), built section by section.

/// A page under construction.
pub struct Page {
    body: String,
}

/// One cell of a table: text, right-aligned when it is a number.
#[derive(Clone)]
pub enum Cell {
    Text(String),
    Number(String),
    /// A level of service A-F, shown as a coloured badge.
    Los(&'static str),
}

const STYLE: &str = "body{font:15px/1.45 system-ui,-apple-system,'Segoe UI',sans-serif;margin:2em auto;\
max-width:1200px;padding:0 1em;color:#1b1f24}h1{font-size:1.6em;margin-bottom:.2em}h2{font-size:1.2em;\
margin-top:2em;border-bottom:1px solid #d0d7de;padding-bottom:.2em}p.meta{color:#57606a;margin-top:0}\
table{border-collapse:collapse;margin:.8em 0;font-variant-numeric:tabular-nums}th,td{padding:.25em .6em;\
border-bottom:1px solid #eaeef2}th{background:#f6f8fa;text-align:left;font-weight:600}td.n{text-align:right}\
tr.best td{background:#eefbf0}.los{display:inline-block;min-width:1.4em;text-align:center;border-radius:3px;\
font-weight:600;color:#fff}.los-A{background:#2da44e}.los-B{background:#6cc04a}.los-C{background:#bf8700}\
.los-D{background:#e16f24}.los-E{background:#cf222e}.los-F{background:#82071e}figure{margin:1em 0}\
figure svg{max-width:100%;height:auto;border:1px solid #eaeef2}.note{color:#57606a;font-size:.9em}.wide{overflow-x:auto}";

/// `text` with the five characters HTML gives meaning to escaped.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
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

impl Page {
    /// A page titled `title`, with a line of `meta` under the title.
    pub fn new(title: &str, meta: &str) -> Page {
        Page { body: format!("<h1>{}</h1>\n<p class=\"meta\">{}</p>\n", escape(title), escape(meta)) }
    }

    pub fn heading(&mut self, text: &str) {
        self.body += &format!("<h2>{}</h2>\n", escape(text));
    }

    pub fn paragraph(&mut self, text: &str) {
        self.body += &format!("<p class=\"note\">{}</p>\n", escape(text));
    }

    /// A table: `header`, then each row with its key (a `data-key` attribute, so a reader or a
    /// test can find it) and whether to highlight it.
    pub fn table(&mut self, header: &[&str], rows: &[(String, bool, Vec<Cell>)]) {
        self.body += "<div class=\"wide\"><table>\n<thead><tr>";
        for h in header {
            self.body += &format!("<th>{}</th>", escape(h));
        }
        self.body += "</tr></thead>\n<tbody>\n";
        for (key, best, cells) in rows {
            let class = if *best { " class=\"best\"" } else { "" };
            self.body += &format!("<tr data-key=\"{}\"{class}>", escape(key));
            for cell in cells {
                self.body += &match cell {
                    Cell::Text(t) => format!("<td>{}</td>", escape(t)),
                    Cell::Number(t) => format!("<td class=\"n\">{}</td>", escape(t)),
                    Cell::Los(l) => format!("<td><span class=\"los los-{l}\">{l}</span></td>"),
                };
            }
            self.body += "</tr>\n";
        }
        self.body += "</tbody>\n</table></div>\n";
    }

    /// An SVG drawing, inline, with a caption. Only the `<svg>` element is kept (no XML
    /// prolog), so the page stays one document.
    pub fn figure(&mut self, svg: &str, caption: &str) {
        let start = svg.find("<svg").unwrap_or(0);
        self.body += &format!(
            "<figure>{}<figcaption class=\"note\">{}</figcaption></figure>\n",
            &svg[start..],
            escape(caption)
        );
    }

    /// The whole document.
    pub fn finish(self, title: &str) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n{}</body>\n</html>\n",
            escape(title),
            self.body
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn text_is_escaped_and_rows_are_keyed() {
        let mut page = Page::new("a <b> & c", "meta");
        page.table(
            &["x"],
            &[("fuzzy-real".into(), true, vec![Cell::Text("<script>".into()), Cell::Los("C")])],
        );
        let html = page.finish("t");
        assert!(html.contains("a &lt;b&gt; &amp; c"));
        assert!(html.contains("&lt;script&gt;") && !html.contains("<script>"));
        assert!(html.contains("<tr data-key=\"fuzzy-real\" class=\"best\">"));
        assert!(html.contains("los-C"));
    }
}
