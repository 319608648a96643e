//! Where a field is in a TOML file: line and column of the value at a dotted path
//! (`primary.stiffness.z`, `track.sections[2].radius`), for errors found after parsing
//! (validation, vehicle layers, physics checks) that serde's own spans do not cover.
//!
//! The text is parsed a second time with `toml_edit`, which keeps spans; this happens
//! only on the error path.

use toml_edit::{ImDocument, Item, Table, Value};

#[derive(Clone, Copy)]
enum Node<'a> {
    Item(&'a Item),
    Table(&'a Table),
    Value(&'a Value),
}

/// 1-based (line, column) of byte `offset` in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.len() - before.rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    (line, col)
}

/// (line, column) of the start of a parser's error span, both `None` without one.
pub fn span_start(
    text: &str,
    span: Option<std::ops::Range<usize>>,
) -> (Option<usize>, Option<usize>) {
    span.map(|s| line_col(text, s.start))
        .map_or((None, None), |(l, c)| (Some(l), Some(c)))
}

/// Splits `a.b[2].c` into keys and indices.
fn segments(path: &str) -> Vec<Result<&str, usize>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, mut rest) = part.split_at(part.find('[').unwrap_or(part.len()));
        if !key.is_empty() {
            out.push(Ok(key));
        }
        while let Some(end) = rest.find(']') {
            if let Ok(i) = rest[1..end].parse() {
                out.push(Err(i));
            }
            rest = &rest[end + 1..];
        }
    }
    out
}

/// (line, column) of the value at `path`, or of its nearest ancestor that the file has
/// (a missing field points at its table), `None` if the file has no part of it.
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let doc = ImDocument::parse(text).ok()?;
    let mut node = Node::Item(doc.as_item());
    let mut best: Option<usize> = None;
    for seg in segments(path) {
        let next = match (node, seg) {
            (Node::Item(Item::Table(t)), Ok(k)) | (Node::Table(t), Ok(k)) => {
                if let Some(key) = t.key(k) {
                    best = key.span().map(|s| s.start).or(best);
                }
                t.get(k).map(Node::Item)
            }
            (Node::Item(Item::Value(v)), s) | (Node::Value(v), s) => match (v, s) {
                (Value::InlineTable(t), Ok(k)) => {
                    if let Some(key) = t.key(k) {
                        best = key.span().map(|s| s.start).or(best);
                    }
                    t.get(k).map(Node::Value)
                }
                (Value::Array(a), Err(i)) => a.get(i).map(Node::Value),
                _ => None,
            },
            (Node::Item(Item::ArrayOfTables(a)), Err(i)) => a.get(i).map(Node::Table),
            _ => None,
        };
        match next {
            Some(n) => {
                let span = match &n {
                    Node::Item(i) => i.span(),
                    Node::Table(t) => t.span(),
                    Node::Value(v) => v.span(),
                };
                if let Some(s) = span {
                    best = Some(s.start);
                }
                node = n;
            }
            None => break,
        }
    }
    best.map(|o| line_col(text, o))
}

/// The value at `path` as written in TOML (`"-5 m"`, `4`), `None` when the file does not
/// have it or it is a table or an array.
pub fn value_text(text: &str, path: &str) -> Option<String> {
    let mut v: toml::Value = toml::from_str(text).ok()?;
    for seg in segments(path) {
        v = match seg {
            Ok(k) => v.get(k)?.clone(),
            Err(i) => v.get(i)?.clone(),
        };
    }
    match v {
        toml::Value::Table(_) | toml::Value::Array(_) => None,
        other => Some(other.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_values_in_tables_inline_tables_dotted_keys_and_arrays() {
        let text = "name = \"x\"\n[primary]\nstiffness = { x = \"1 MN/m\", z = 5 }\n\
                    height = \"0.46 m\"\n[carbody]\ninertia.roll = 3\n\
                    [[track.sections]]\nkind = \"tangent\"\n[[track.sections]]\nradius = 1\n";
        assert_eq!(locate(text, "primary.height"), Some((4, 10)));
        assert_eq!(locate(text, "primary.stiffness.z"), Some((3, 33)));
        assert_eq!(locate(text, "carbody.inertia.roll"), Some((6, 16)));
        assert_eq!(locate(text, "track.sections[1].radius"), Some((10, 10)));
        // A missing leaf points at the deepest part that exists.
        assert_eq!(locate(text, "primary.damping.x").map(|p| p.0), Some(2));
        assert_eq!(locate(text, "bogie.mass"), None);
    }
}
