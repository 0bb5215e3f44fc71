//! The `.gait` language: pest grammar (`gait.pest`), spanned syntax tree
//! ([`ast`]), parser with error recovery ([`parse()`]) and printer
//! ([`print()`], [`format()`]).
//!
//! ```
//! let parsed = humanoid_grammar::parse("gait { step 10 cm }\n");
//! assert!(parsed.errors.is_empty());
//! let text = humanoid_grammar::print(&parsed.file);
//! assert_eq!(text, "gait {\n    step 10 cm\n}\n");
//! ```

#![warn(missing_docs)]

pub mod ast;
pub mod parse;
pub mod print;

pub use ast::*;
pub use parse::{Parsed, SyntaxError, parse};
pub use print::{format, print};
