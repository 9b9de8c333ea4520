//! An error's chain of causes as one line, each cause said once.
//!
//! Many errors of the workspace name their place and show their cause in their own message
//! (`path: No such file or directory`) and also give the cause as their `source()`, so that
//! `anyhow`'s alternate form (`{:#}`), which joins the chain, would say the cause twice.

/// The messages of `e` and its causes joined by `": "`, leaving out a cause whose message
/// the line already holds.
pub fn said_once(e: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, thiserror::Error)]
    #[error("{path}: {source}")]
    struct Open {
        path: String,
        #[source]
        source: std::io::Error,
    }

    #[test]
    fn a_cause_shown_by_its_error_is_not_said_again() {
        let io = std::io::Error::new(std::io::ErrorKind::NotFound, "no such file");
        let e = anyhow::Error::new(Open {
            path: "/x.ast".into(),
            source: io,
        });
        assert_eq!(format!("{e:#}"), "/x.ast: no such file: no such file");
        assert_eq!(said_once(&e), "/x.ast: no such file");
    }

    #[test]
    fn context_and_causes_that_add_something_are_kept() {
        let e = anyhow::anyhow!("bad header").context("reading bag b.mcap");
        assert_eq!(said_once(&e), "reading bag b.mcap: bad header");
    }
}
