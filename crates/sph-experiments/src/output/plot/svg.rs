//! Plotters' SVG written more briefly, the same picture.

/// The SVG text with each run of two or more consecutive shape lines (`<circle>`, `<rect>`,
/// `<polyline>`, `<line>`) of one tag and one style (every attribute but the geometry) written
/// more briefly, the same picture: filled dots of one radius, unfilled polylines and lines (a
/// grid's) as one `<path>`, other runs as one `<g>` carrying the style, the shapes keeping only
/// their geometry. A particle costs about 11 bytes instead of 85, a grid line 14 instead of 90.
pub fn group_shapes(svg: &str) -> String {
    // The geometry attributes of each tag grouped.
    fn geometry(tag: &str) -> Option<&'static [&'static str]> {
        match tag {
            "circle" => Some(&["cx", "cy", "r"]),
            "rect" => Some(&["x", "y", "width", "height"]),
            "polyline" => Some(&["points"]),
            "line" => Some(&["x1", "y1", "x2", "y2"]),
            _ => None,
        }
    }
    // (tag, geometry attributes, style attributes) of a one-line shape element, if every
    // attribute is a plain name="value" and all of the tag's geometry is there.
    fn split(line: &str) -> Option<(&str, String, String)> {
        let body = line.trim().strip_prefix('<')?.strip_suffix("/>")?;
        let (tag, mut rest) = body.split_once(' ')?;
        let names = geometry(tag)?;
        let (mut geo, mut style) = (Vec::new(), Vec::new());
        loop {
            rest = rest.trim_start();
            if rest.is_empty() {
                break;
            }
            let (name, after) = rest.split_once("=\"")?;
            if name.contains(|c: char| c.is_whitespace() || c == '"') {
                return None;
            }
            let (value, tail) = after.split_once('"')?;
            let attr = &rest[..name.len() + 2 + value.len() + 1];
            if names.contains(&name) {
                geo.push(attr);
            } else {
                style.push(attr);
            }
            rest = tail;
        }
        (geo.len() == names.len()).then(|| (tag, geo.join(" "), style.join(" ")))
    }
    // The value of attribute `name` in `attrs` (name="value" pairs separated by spaces).
    fn attr<'a>(attrs: &'a str, name: &str) -> Option<&'a str> {
        let k = attrs
            .match_indices(&format!("{name}=\""))
            .find(|(k, _)| *k == 0 || attrs.as_bytes()[k - 1] == b' ')?
            .0;
        let v = &attrs[k + name.len() + 2..];
        v.split_once('"').map(|(v, _)| v)
    }
    // A run as one <path>, where it draws the same: filled dots of one radius as zero-length
    // round-capped strokes of width 2r (SVG 1.1, 11.4: a zero-length subpath with round caps is
    // a disc); unfilled polylines as the subpaths of one path.
    fn as_path(tag: &str, style: &str, run: &[(&str, String)]) -> Option<String> {
        let other = |skip: &[&str]| -> String {
            style
                .split(" ")
                .filter(|a| !skip.iter().any(|k| a.starts_with(&format!("{k}=\""))))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let mut d = String::new();
        match tag {
            "circle" => {
                let fill = attr(style, "fill")?;
                if fill == "none" || attr(style, "stroke").is_some_and(|s| s != "none") {
                    return None;
                }
                let r = attr(&run[0].1, "r")?;
                for (_, geo) in run {
                    if attr(geo, "r")? != r {
                        return None;
                    }
                    d += &format!("M{} {}h0", attr(geo, "cx")?, attr(geo, "cy")?);
                }
                let width = 2.0 * r.parse::<f64>().ok()?;
                Some(format!(
                    "<path {} fill=\"none\" stroke=\"{fill}\" stroke-width=\"{width}\" stroke-linecap=\"round\" d=\"{d}\"/>\n",
                    other(&["fill", "stroke", "stroke-width"])
                ))
            }
            "polyline" => {
                if attr(style, "fill") != Some("none") {
                    return None;
                }
                for (_, geo) in run {
                    let pts: Vec<&str> = attr(geo, "points")?.split_whitespace().collect();
                    for (k, p) in pts.iter().enumerate() {
                        let (x, y) = p.split_once(',')?;
                        d += &format!("{}{x} {y}", if k == 0 { 'M' } else { 'L' });
                    }
                }
                Some(format!("<path {style} d=\"{d}\"/>\n"))
            }
            "line" => {
                if attr(style, "fill").is_some() {
                    return None;
                }
                for (_, geo) in run {
                    d += &format!(
                        "M{} {}L{} {}",
                        attr(geo, "x1")?,
                        attr(geo, "y1")?,
                        attr(geo, "x2")?,
                        attr(geo, "y2")?
                    );
                }
                Some(format!("<path {style} fill=\"none\" d=\"{d}\"/>\n"))
            }
            _ => None,
        }
    }
    let mut out = String::with_capacity(svg.len());
    // The current run: its (tag, style), its original lines and their geometry-only forms.
    let mut key: Option<(String, String)> = None;
    let mut run: Vec<(&str, String)> = Vec::new();
    let flush =
        |out: &mut String, key: &Option<(String, String)>, run: &mut Vec<(&str, String)>| {
            match (run.len(), key) {
                (0, _) => {}
                (1, _) | (_, None) => {
                    for (line, _) in run.iter() {
                        out.push_str(line);
                        out.push('\n');
                    }
                }
                (_, Some((tag, style))) => {
                    if let Some(path) = as_path(tag, style, run) {
                        out.push_str(&path);
                    } else {
                        out.push_str(&format!("<g {style}>\n"));
                        for (_, geo) in run.iter() {
                            out.push_str(&format!("<{tag} {geo}/>\n"));
                        }
                        out.push_str("</g>\n");
                    }
                }
            }
            run.clear();
        };
    for line in svg.lines() {
        match split(line) {
            Some((tag, geo, style)) => {
                let k = (tag.to_string(), style);
                if key.as_ref() != Some(&k) {
                    flush(&mut out, &key, &mut run);
                    key = Some(k);
                }
                run.push((line, geo));
            }
            None => {
                flush(&mut out, &key, &mut run);
                key = None;
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    flush(&mut out, &key, &mut run);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// What plotters' SVG backend writes, one shape a line, is what `group_shapes` reads: a
    /// plotters release that wrote it otherwise would leave the figures ungrouped, several times
    /// their size, and fail here first.
    #[test]
    fn plotters_own_dots_and_grid_lines_are_grouped() {
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, (200, 100)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            for k in 0..30 {
                root.draw(&Circle::new((5 + 5 * k, 50), 3, RED.filled()))
                    .unwrap();
            }
            for k in 1..10 {
                let style = BLACK.mix(0.04).stroke_width(1);
                root.draw(&PathElement::new(vec![(0, 10 * k), (200, 10 * k)], style))
                    .unwrap();
            }
            root.present().unwrap();
        }
        let out = group_shapes(&text);
        assert!(
            !out.contains("<circle") && !out.contains("<polyline"),
            "{out}"
        );
        assert!(
            out.contains("stroke-linecap=\"round\" d=\"M5 50h0M10 50h0M15 50h0"),
            "{out}"
        );
        assert!(out.contains("d=\"M0 10L200 10M0 20L200 20"), "{out}");
        assert!(
            out.len() < text.len() / 2,
            "{} of {} bytes",
            out.len(),
            text.len()
        );
    }
}
