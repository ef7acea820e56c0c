//! A small SVG writer for the figures drawn directly (the part, the plan tree): elements with
//! escaped attributes and text, numbers to two decimals.

use std::fmt::Write;

/// Font family of every text (no font file is read: the viewer picks a sans-serif face).
pub(crate) const FONT: &str = "sans-serif";

/// `&`, `<`, `>`, `"` and `'` escaped for XML text and attribute values.
pub(crate) fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// A pixel coordinate as written (two decimals).
pub(crate) fn px(v: f64) -> String {
    format!("{v:.2}")
}

/// An SVG document being written.
pub(crate) struct Svg {
    buf: String,
}

impl Svg {
    /// A `width` × `height` px document with a white background and extra root attributes.
    pub(crate) fn new(width: f64, height: f64, root_attrs: &[(&str, String)]) -> Self {
        let mut buf = String::new();
        let _ = write!(
            buf,
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\"",
            w = px(width),
            h = px(height)
        );
        for (k, v) in root_attrs {
            let _ = write!(buf, " {k}=\"{}\"", escape(v));
        }
        buf.push_str(">\n");
        let mut svg = Self { buf };
        svg.elem(
            "rect",
            &[
                ("x", "0".into()),
                ("y", "0".into()),
                ("width", px(width)),
                ("height", px(height)),
                ("fill", "#ffffff".into()),
            ],
        );
        svg
    }

    fn attrs(&mut self, attrs: &[(&str, String)]) {
        for (k, v) in attrs {
            let _ = write!(self.buf, " {k}=\"{}\"", escape(v));
        }
    }

    /// An empty element `<name …/>`.
    pub(crate) fn elem(&mut self, name: &str, attrs: &[(&str, String)]) {
        let _ = write!(self.buf, "<{name}");
        self.attrs(attrs);
        self.buf.push_str("/>\n");
    }

    /// An element holding text, `<name …>text</name>`.
    pub(crate) fn text_elem(&mut self, name: &str, attrs: &[(&str, String)], text: &str) {
        let _ = write!(self.buf, "<{name}");
        self.attrs(attrs);
        let _ = writeln!(self.buf, ">{}</{name}>", escape(text));
    }

    /// A text at (x, y) px: `size` px, anchored `anchor` (`start`, `middle`, `end`).
    pub(crate) fn text(&mut self, x: f64, y: f64, size: f64, anchor: &str, text: &str) {
        self.text_styled(x, y, size, anchor, "#000000", text);
    }

    /// A text in a colour.
    pub(crate) fn text_styled(
        &mut self,
        x: f64,
        y: f64,
        size: f64,
        anchor: &str,
        fill: &str,
        text: &str,
    ) {
        self.text_elem(
            "text",
            &[
                ("x", px(x)),
                ("y", px(y)),
                ("font-family", FONT.into()),
                ("font-size", px(size)),
                ("text-anchor", anchor.into()),
                ("fill", fill.into()),
            ],
            text,
        );
    }

    /// A line from `a` to `b` (px).
    pub(crate) fn line(&mut self, a: (f64, f64), b: (f64, f64), style: &[(&str, String)]) {
        let mut attrs = vec![
            ("x1", px(a.0)),
            ("y1", px(a.1)),
            ("x2", px(b.0)),
            ("y2", px(b.1)),
        ];
        attrs.extend(style.iter().cloned());
        self.elem("line", &attrs);
    }

    /// The `points` attribute of a polygon or polyline.
    pub(crate) fn points(points: &[(f64, f64)]) -> String {
        let list: Vec<String> = points
            .iter()
            .map(|(x, y)| format!("{},{}", px(*x), px(*y)))
            .collect();
        list.join(" ")
    }

    /// Raw markup (already escaped).
    pub(crate) fn raw(&mut self, markup: &str) {
        self.buf.push_str(markup);
    }

    /// The finished document.
    pub(crate) fn finish(mut self) -> String {
        self.buf.push_str("</svg>\n");
        self.buf
    }
}

/// Text width estimate (px) for a sans-serif face at `size` px: 0.6 em per character, enough
/// for digits and the Latin letters of the labels.
pub(crate) fn text_width(text: &str, size: f64) -> f64 {
    text.chars().count() as f64 * 0.6 * size
}

/// A state set as short text: runs of consecutive ids as `a–b`, e.g. `{0–3,7}`.
pub(crate) fn state_set(ids: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut k = 0;
    while k < ids.len() {
        let start = ids[k];
        let mut end = start;
        while k + 1 < ids.len() && ids[k + 1] == end + 1 {
            k += 1;
            end = ids[k];
        }
        parts.push(match end - start {
            0 => start.to_string(),
            1 => format!("{start},{end}"),
            _ => format!("{start}–{end}"),
        });
        k += 1;
    }
    format!("{{{}}}", parts.join(","))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn escapes_markup() {
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn state_sets_join_runs() {
        assert_eq!(state_set(&[0, 1, 2, 3]), "{0–3}");
        assert_eq!(state_set(&[1, 3]), "{1,3}");
        assert_eq!(state_set(&[0, 1, 5, 6, 7, 9]), "{0,1,5–7,9}");
        assert_eq!(state_set(&[]), "{}");
    }
}
