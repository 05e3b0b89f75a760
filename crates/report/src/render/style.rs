//! Terminal styling: colour only on a terminal, and never when NO_COLOR is set.

use std::io::IsTerminal;

/// Whether to emit ANSI colour codes.
#[derive(Debug, Clone, Copy)]
pub struct Style {
    colour: bool,
}

impl Style {
    /// Colour when stdout is a terminal and `NO_COLOR` is unset or empty (no-color.org).
    pub fn detect() -> Style {
        let no_color = std::env::var_os("NO_COLOR").is_some_and(|v| !v.is_empty());
        Style {
            colour: !no_color && std::io::stdout().is_terminal(),
        }
    }

    /// No colour, for tests and files.
    pub fn plain() -> Style {
        Style { colour: false }
    }

    fn paint(&self, code: &str, text: &str) -> String {
        if self.colour {
            format!("\x1b[{code}m{text}\x1b[0m")
        } else {
            text.to_string()
        }
    }

    /// Green, for passes.
    pub fn good(&self, text: &str) -> String {
        self.paint("32", text)
    }

    /// Red, for failures.
    pub fn bad(&self, text: &str) -> String {
        self.paint("31", text)
    }

    /// Dim, for skipped checks and paths.
    pub fn dim(&self, text: &str) -> String {
        self.paint("2", text)
    }

    /// Bold, for headings.
    pub fn bold(&self, text: &str) -> String {
        self.paint("1", text)
    }
}
