//! The one comparison of two TOML documents, behind a refused reuse of a run folder (`agents`'
//! `Config::first_difference`) and a record's configuration check ([`crate::RunRecord::disagreement`]).

/// The first key (in sorted order, dotted, under `prefix`) whose value differs between two TOML values, with both
/// values shown as TOML (`<absent>` for a missing key): `(key, a's value, b's value)`, or `None` when they are equal.
pub fn toml_first_difference(
    a: &toml::Value,
    b: &toml::Value,
    prefix: &str,
) -> Option<(String, String, String)> {
    match (a, b) {
        (toml::Value::Table(ta), toml::Value::Table(tb)) => {
            let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match (ta.get(k), tb.get(k)) {
                    (Some(x), Some(y)) => {
                        if let Some(d) = toml_first_difference(x, y, &key) {
                            return Some(d);
                        }
                    }
                    (x, y) => {
                        let show = |v: Option<&toml::Value>| {
                            v.map_or("<absent>".to_owned(), |v| v.to_string())
                        };
                        return Some((key, show(x), show(y)));
                    }
                }
            }
            None
        }
        _ if a == b => None,
        _ => Some((prefix.to_owned(), a.to_string(), b.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Keys are visited in sorted order, nested tables by dotted key, and a key in one document only is shown as
    /// `<absent>` on the other side (values written here by hand).
    #[test]
    fn the_first_differing_key_is_named_with_both_values() {
        let parse = |t: &str| toml::Value::Table(t.parse::<toml::Table>().unwrap());
        let a = parse("z = 1\n[eval]\nepisodes = 100\nmode = \"det\"\n");
        let b = parse("z = 2\n[eval]\nepisodes = 20\n");
        assert_eq!(
            toml_first_difference(&a, &b, ""),
            Some(("eval.episodes".into(), "100".into(), "20".into()))
        );
        let c = parse("z = 1\n[eval]\nepisodes = 100\n");
        assert_eq!(
            toml_first_difference(&a, &c, ""),
            Some(("eval.mode".into(), "\"det\"".into(), "<absent>".into()))
        );
        assert_eq!(toml_first_difference(&a, &a, ""), None);
    }
}
