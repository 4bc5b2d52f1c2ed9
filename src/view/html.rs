//! Pages as one self-contained HTML file: styles, scripts and data inline, nothing fetched.

use serde::Serialize;

/// three.js, the parts the viewer uses (built by `viewer/build.sh`, committed).
pub const THREE_BUNDLE: &str = include_str!("../../viewer/dist/three.min.js");
/// The recorded SHA-256 of [`THREE_BUNDLE`] (hex).
pub const THREE_BUNDLE_SHA256: &str = include_str!("../../viewer/dist/three.min.js.sha256");
const VIEWER_JS: &str = include_str!("../../viewer/viewer.js");
const STYLE: &str = include_str!("../../viewer/viewer.css");

/// Text escaped for HTML content and attribute values.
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

/// `value` as JSON that can stand inside a `<script>` element: every `<` is written
/// `\u003c`, so no `</script>` or `<!--` can end or change the element.
pub fn script_json(value: &impl Serialize) -> serde_json::Result<String> {
    Ok(serde_json::to_string(value)?.replace('<', "\\u003c"))
}

/// The head of a page: charset, title, the shared style, and a policy that lets the page
/// load nothing from anywhere (its scripts and styles are inline).
fn head(title: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; \
         script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data:\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n",
        escape(title)
    )
}

/// The viewer page for `data` (already [`script_json`]).
pub fn viewer_page(title: &str, data_json: &str) -> String {
    let mut page = head(title);
    page.push_str(
        "<body>\n<div class=\"viewer\">\n<canvas id=\"view\"></canvas>\n\
         <aside class=\"side\">\n<h1 id=\"title\"></h1>\n<p id=\"notes\"></p>\n<p id=\"status\"></p>\n\
         <section id=\"grounding\" hidden><h2>Grounding</h2></section>\n\
         <h2>Current action</h2>\n<p id=\"action-values\"></p>\n\
         <h2>Plan</h2>\n<ol id=\"actions\"></ol>\n</aside>\n\
         <div class=\"bar\">\n<button id=\"play\" type=\"button\">Play</button>\n\
         <input id=\"slider\" type=\"range\" min=\"0\" max=\"1\" step=\"0.0005\" value=\"0\" aria-label=\"time\">\n\
         <span id=\"clock\"></span>\n\
         <label>speed <select id=\"speed\"><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option>\
         <option value=\"1\" selected>1×</option><option value=\"2\">2×</option><option value=\"4\">4×</option></select></label>\n\
         <span id=\"action\"></span>\n</div>\n</div>\n",
    );
    page.push_str("<script type=\"application/json\" id=\"migu-data\">");
    page.push_str(data_json);
    page.push_str("</script>\n<script>\n");
    page.push_str(THREE_BUNDLE);
    page.push_str("\n</script>\n<script>\n");
    page.push_str(VIEWER_JS);
    page.push_str("</script>\n</body>\n</html>\n");
    page
}

/// A report page: a heading, a line of provenance, and the body's HTML (tables, SVG).
pub fn report_page(title: &str, meta: &str, body: &str) -> String {
    format!(
        "{}<body>\n<main class=\"report\">\n<h1>{}</h1>\n<p class=\"meta\">{}</p>\n{body}</main>\n</body>\n</html>\n",
        head(title),
        escape(title),
        escape(meta)
    )
}
