//! Text that goes into HTML, SVG and CSV: escaped for the markup it lands
//! in, and percent-encoded where it becomes part of a link, so that a file
//! or folder name (a sequence called `x<img src=x onerror=...>`, or one
//! with `#`, `?` or `%`) is shown as written and links to itself.

/// Escapes text for HTML or XML content and attribute values.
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

/// Percent-encodes one path segment of a relative link (RFC 3986: every
/// byte but the unreserved ones), so that `/`, `#`, `?` and `%` in a name
/// stay part of the name.
pub fn url_segment(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// A relative link from path segments, each percent-encoded.
pub fn url_path(segments: &[&str]) -> String {
    segments
        .iter()
        .map(|s| url_segment(s))
        .collect::<Vec<_>>()
        .join("/")
}

/// One CSV field (RFC 4180): quoted when it holds a comma, quote or line
/// break, inner quotes doubled.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markup_and_links_are_safe() {
        assert_eq!(
            escape("x<img src=x onerror=alert(1)>&\"'"),
            "x&lt;img src=x onerror=alert(1)&gt;&amp;&quot;&#39;"
        );
        assert_eq!(url_segment("a#b?c%d e/f.png"), "a%23b%3Fc%25d%20e%2Ff.png");
        assert_eq!(url_segment("é"), "%C3%A9");
        assert_eq!(
            url_path(&["overlays", "s#1-000001.png"]),
            "overlays/s%231-000001.png"
        );
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a,\"b\""), "\"a,\"\"b\"\"\"");
    }
}
