#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

use std::fmt;

/// The viewer script (three.js, urdf-loader and the page's own code, one
/// bundle), empty when the crate was built without it.
const VIEWER: &str = include_str!(concat!(env!("OUT_DIR"), "/viewer.js"));
/// The script's SHA-256 (base64), which the page's policy lets run.
const VIEWER_SHA256: &str = include_str!(concat!(env!("OUT_DIR"), "/viewer.sha256"));
/// The bundled libraries' licences.
const LICENSES: &str = include_str!(concat!(env!("OUT_DIR"), "/licenses.txt"));
/// Why the viewer was not built (empty when it was).
const WHY_NOT: &str = include_str!(concat!(env!("OUT_DIR"), "/why.txt"));

/// Why a page could not be made.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReplayError(pub String);

impl fmt::Display for ReplayError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ReplayError {}

/// Whether this build has the viewer (npm was found when it was built).
pub fn has_viewer() -> bool {
    !VIEWER.is_empty()
}

/// The replay page of `data` (docs/replay.md gives its keys: `title`,
/// `robot`, `obstacles`, `runs`), one self-contained HTML document: it
/// loads nothing, and its policy lets only its own script run, so a name
/// from a scenario or a URDF is shown as text and never run.
///
/// # Errors
/// [`ReplayError`] when the crate was built without the viewer, naming why.
pub fn page(title: &str, data: &serde_json::Value) -> Result<String, ReplayError> {
    if !has_viewer() {
        return Err(ReplayError(format!(
            "this zd was built without the replay viewer ({}); build it where npm can fetch three.js",
            WHY_NOT.trim()
        )));
    }
    let policy = format!(
        "default-src 'none'; script-src 'sha256-{VIEWER_SHA256}'; style-src 'unsafe-inline'; \
         img-src data: blob:; connect-src data: blob:; base-uri 'none'; form-action 'none'"
    );
    Ok(format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n\
         <meta http-equiv=\"Content-Security-Policy\" content=\"{policy}\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style></head>\n\
         <body><div id=\"view\"></div><div id=\"panel\"></div>\n\
         <script type=\"application/json\" id=\"zd-data\">{}</script>\n\
         <script>{VIEWER}</script>\n<!-- The bundled libraries:\n{}\n-->\n</body></html>\n",
        escape_html(title),
        json_in_script(data),
        LICENSES.replace("--", "- -"),
    ))
}

/// The page's layout: the 3-D view on the left, the controls, the error
/// plot and the inputs' bars on the right.
const STYLE: &str = "html,body{margin:0;height:100%;font:13px system-ui,sans-serif;color:#222}\
body{display:flex}#view{flex:1;min-width:0;height:100%}#panel{width:min(480px,45vw);padding:10px;\
overflow:auto;box-sizing:border-box;border-left:1px solid #ddd}h1{font-size:15px;margin:0 0 8px;\
word-break:break-all}select,button{margin:2px 4px 6px 0}input[type=range]{width:100%}\
.clock{font-family:monospace;margin:4px 0}.bar{display:flex;align-items:center;gap:6px;\
font-family:monospace;font-size:11px}.bar .name{width:130px;overflow:hidden;text-overflow:ellipsis;\
white-space:nowrap}.bar .track{position:relative;flex:1;height:8px;background:#eee}\
.bar .fill{position:absolute;top:-2px;width:4px;height:12px}.bar .value{width:60px;text-align:right}\
.legend{margin:4px 0 10px;font-size:11px}.legend .item{display:inline-block;padding-left:4px;margin:0 8px 3px 0}.note{color:#a33;margin:4px 0}";

/// JSON that a `<script type="application/json">` holds as it is: `<`,
/// `>` and `&` as `\u` escapes (legal in JSON strings, the only place they
/// occur), so no text in it can end the element.
fn json_in_script(data: &serde_json::Value) -> String {
    data.to_string()
        .replace('<', "\\u003c")
        .replace('>', "\\u003e")
        .replace('&', "\\u0026")
        .replace('\u{2028}', "\\u2028")
        .replace('\u{2029}', "\\u2029")
}

/// Text for an HTML element's content.
fn escape_html(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
        .replace('\'', "&#39;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_cannot_end_the_data_or_the_title() {
        let hostile = "</script><script>alert(1)</script>";
        let data = serde_json::json!({ "title": hostile, "runs": [] });
        let text = json_in_script(&data);
        assert!(!text.contains('<') && !text.contains('>'), "{text}");
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back["title"], hostile);
        assert_eq!(escape_html(hostile).matches('<').count(), 0);
        match page(hostile, &data) {
            Ok(html) => {
                // One script element opens besides the data: the viewer's.
                assert_eq!(html.matches("<script").count(), 2, "{}", &html[..400]);
                assert!(html.contains(&format!("'sha256-{VIEWER_SHA256}'")));
            }
            Err(e) => assert!(e.0.contains("without the replay viewer"), "{e}"),
        }
    }
}
