//! Hover text for keywords, read from `docs/language.md` (built into the
//! binary), so that the editor says what the language reference says:
//!
//! - a block kind: the first sentence of its section's prose (`## robot`);
//! - a setting or nested block: the comment on its line in the section's
//!   example (`urdf "robots/tud17.urdf"  // required, relative to this
//!   file`);
//! - a constraint kind or cost term: its entry in the section's list
//!   (``- `leg_reach <= LENGTH`: hip-to-foot distance …``), first sentence.

const LANGUAGE: &str = include_str!("../../../docs/language.md");

/// The `## …` section whose heading names `kind` (`## discretization and
/// solver` names both), without its heading line.
fn section(kind: &str) -> Option<&'static str> {
    let mut rest = LANGUAGE;
    while let Some(i) = rest.find("\n## ") {
        let body = &rest[i + 4..];
        let head_end = body.find('\n').unwrap_or(body.len());
        let head = &body[..head_end];
        let end = body[head_end..]
            .find("\n## ")
            .map_or(body.len(), |j| head_end + j);
        if head.split_whitespace().any(|w| w == kind) {
            return Some(&body[head_end..end]);
        }
        rest = &body[head_end..];
    }
    None
}

/// The first sentence of `text` (to the first `. ` before a capital, so
/// that `eq. (4)` and `Sect. 3.1` go on, or the end), with its line breaks
/// joined.
fn first_sentence(text: &str) -> String {
    let joined = text.split_whitespace().collect::<Vec<_>>().join(" ");
    let end = joined.match_indices(". ").map(|(i, _)| i).find(|&i| {
        joined[i + 2..]
            .chars()
            .next()
            .is_some_and(char::is_uppercase)
    });
    match end {
        Some(i) => joined[..=i].to_string(),
        None => joined,
    }
}

/// The first sentence of the prose of block kind `kind`'s section.
pub fn block_sentence(kind: &str) -> Option<String> {
    let mut fenced = false;
    let mut para = String::new();
    for line in section(kind)?.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
            continue;
        }
        if fenced || line.starts_with("- ") {
            continue;
        }
        if line.trim().is_empty() {
            if !para.is_empty() {
                break;
            }
            continue;
        }
        para.push_str(line);
        para.push('\n');
    }
    (!para.is_empty()).then(|| first_sentence(&para))
}

/// The comment on the line of `word` in the examples of `block`'s section
/// (any section when `block` is `None` or says nothing).
pub fn setting_comment(block: Option<&str>, word: &str) -> Option<String> {
    let find = |text: &str| {
        let mut fenced = false;
        for line in text.lines() {
            if line.starts_with("```") {
                fenced = !fenced;
                continue;
            }
            let code = line.split("//").next().unwrap_or("");
            if fenced
                && code.split_whitespace().next() == Some(word)
                && let Some((_, comment)) = line.split_once("//")
            {
                return Some(comment.trim().to_string());
            }
        }
        None
    };
    block
        .and_then(section)
        .and_then(find)
        .or_else(|| find(LANGUAGE))
}

/// The list entry of constraint kind or cost term `word`: its syntax as
/// written there and its first sentence.
pub fn entry(word: &str) -> Option<(String, String)> {
    for line in LANGUAGE.lines() {
        let Some(rest) = line.strip_prefix("- `") else {
            continue;
        };
        let Some((syntax, text)) = rest.split_once("`: ") else {
            continue;
        };
        let head = syntax.split([' ', '`']).next().unwrap_or("");
        if head == word {
            return Some((syntax.to_string(), first_sentence(text)));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::keywords::{TOP, constraint_kinds};
    use crate::cost::CostKind;

    #[test]
    fn every_block_kind_constraint_kind_and_cost_term_has_its_sentence() {
        for kind in TOP {
            let s = block_sentence(kind).unwrap_or_default();
            assert!(s.len() > 20 && s.ends_with('.'), "{kind}: {s:?}");
        }
        for k in constraint_kinds().into_iter().chain(CostKind::names()) {
            let (syntax, text) = entry(k).unwrap_or_else(|| panic!("{k} has no entry"));
            assert!(syntax.starts_with(k) && !text.is_empty(), "{k}");
        }
        assert_eq!(
            setting_comment(Some("robot"), "urdf").as_deref(),
            Some("required, relative to this file")
        );
        assert_eq!(
            setting_comment(Some("foot"), "link").as_deref(),
            Some("the link the contact is attached to (required)")
        );
        assert_eq!(
            entry("leg_reach").map(|e| e.1),
            Some("hip-to-foot distance of each foot in contact; needs `hip` on the feet.".into())
        );
    }
}
