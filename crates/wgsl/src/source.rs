//! A small WGSL tokenizer and source lookups (where is `fn vs_main`, a struct field, an argument).
//!
//! naga keeps no spans for entry points, struct members or arguments, and a parse error leaves no
//! module at all; to point at the line the student wrote, we look at the text ourselves. The
//! tokenizer only has to be good enough to skip comments and find names: it never rejects input.

use std::ops::Range;

/// What a token is, as far as source lookups care.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Ident,
    Number,
    Punct,
}

/// One token: its kind, text and byte range in the source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Token<'a> {
    pub kind: Kind,
    pub text: &'a str,
    pub start: usize,
    pub end: usize,
}

impl Token<'_> {
    pub fn range(&self) -> Range<usize> {
        self.start..self.end
    }
    pub fn is(&self, text: &str) -> bool {
        self.text == text
    }
}

/// Splits WGSL into tokens, dropping whitespace and (nested) comments.
pub(crate) fn tokens(src: &str) -> Vec<Token<'_>> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < src.len() {
        let c = src[i..].chars().next().unwrap_or(' ');
        let start = i;
        if c.is_whitespace() {
            i += c.len_utf8();
        } else if src[i..].starts_with("//") {
            i = src[i..].find('\n').map_or(src.len(), |n| i + n);
        } else if src[i..].starts_with("/*") {
            // WGSL block comments nest.
            let mut depth = 0usize;
            while i < src.len() {
                if src[i..].starts_with("/*") {
                    depth += 1;
                    i += 2;
                } else if src[i..].starts_with("*/") {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += src[i..].chars().next().map_or(1, char::len_utf8);
                }
            }
        } else if c.is_alphabetic() || c == '_' {
            i = end_of(src, i, |ch| ch.is_alphanumeric() || ch == '_');
            out.push(token(src, Kind::Ident, start, i));
        } else if c.is_ascii_digit()
            || (c == '.' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit))
        {
            i += 1;
            while i < src.len() {
                let b = bytes[i];
                let exp_sign = (b == b'+' || b == b'-')
                    && matches!(bytes[i - 1], b'e' | b'E' | b'p' | b'P')
                    && !src[start..].starts_with("0x");
                if b.is_ascii_alphanumeric() || b == b'.' || b == b'_' || exp_sign {
                    i += 1;
                } else {
                    break;
                }
            }
            out.push(token(src, Kind::Number, start, i));
        } else {
            i += if src[i..].starts_with("->") {
                2
            } else {
                c.len_utf8()
            };
            out.push(token(src, Kind::Punct, start, i));
        }
    }
    out
}

fn end_of(src: &str, from: usize, keep: impl Fn(char) -> bool) -> usize {
    src[from..]
        .char_indices()
        .find(|&(_, ch)| !keep(ch))
        .map_or(src.len(), |(n, _)| from + n)
}

fn token(src: &str, kind: Kind, start: usize, end: usize) -> Token<'_> {
    Token {
        kind,
        text: &src[start..end],
        start,
        end,
    }
}

/// 1-based line and column of a byte offset; the column counts characters, as editors do.
pub(crate) fn line_col(src: &str, offset: usize) -> (u32, u32) {
    let offset = floor_char_boundary(src, offset.min(src.len()));
    let before = &src[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |n| n + 1);
    let column = src[line_start..offset].chars().count() + 1;
    (line as u32, column as u32)
}

/// The largest char boundary at or below `offset` (str::floor_char_boundary is unstable).
pub(crate) fn floor_char_boundary(src: &str, mut offset: usize) -> usize {
    offset = offset.min(src.len());
    while !src.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}

/// The index of the token that closes the bracket opened at `open` (same nesting level).
pub(crate) fn matching(toks: &[Token], open: usize) -> Option<usize> {
    let (o, c) = match toks.get(open)?.text {
        "(" => ("(", ")"),
        "{" => ("{", "}"),
        "[" => ("[", "]"),
        _ => return None,
    };
    let mut depth = 0usize;
    for (i, t) in toks.iter().enumerate().skip(open) {
        if t.is(o) {
            depth += 1;
        } else if t.is(c) {
            depth -= 1;
            if depth == 0 {
                return Some(i);
            }
        }
    }
    None
}

/// The index of the `(` that the `)` at `close` closes.
fn opening(toks: &[Token], close: usize) -> Option<usize> {
    let mut depth = 0usize;
    for i in (0..=close).rev() {
        if toks[i].is(")") {
            depth += 1;
        } else if toks[i].is("(") {
            depth -= 1;
            if depth == 0 {
                return Some(i);
            }
        }
    }
    None
}

/// Token indices of a function's parts: its name, `(` and `)` of the parameters, `->` when it
/// returns something, and the body's `{` and `}` when present.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FnParts {
    pub name: usize,
    pub open: usize,
    pub close: usize,
    pub arrow: Option<usize>,
    pub body: Option<(usize, usize)>,
}

/// Finds `fn NAME(` in the source.
pub(crate) fn find_fn(toks: &[Token], name: &str) -> Option<FnParts> {
    let at = (1..toks.len()).find(|&i| toks[i - 1].is("fn") && toks[i].is(name))?;
    let open = at + 1;
    if !toks.get(open)?.is("(") {
        return None;
    }
    let close = matching(toks, open)?;
    let brace = (close + 1..toks.len()).find(|&i| toks[i].is("{") || toks[i].is(";"));
    let arrow = toks
        .get(close + 1)
        .filter(|t| t.is("->"))
        .map(|_| close + 1);
    let body = brace
        .filter(|&b| toks[b].is("{"))
        .and_then(|b| Some((b, matching(toks, b)?)));
    Some(FnParts {
        name: at,
        open,
        close,
        arrow,
        body,
    })
}

/// All functions in the source: (name, token index of the name).
pub(crate) fn all_fns<'a>(toks: &[Token<'a>]) -> Vec<(&'a str, usize)> {
    (1..toks.len())
        .filter(|&i| toks[i - 1].is("fn") && toks[i].kind == Kind::Ident)
        .map(|i| (toks[i].text, i))
        .collect()
}

/// The attributes written right before token `at` (e.g. `@vertex` before `fn`): their names.
pub(crate) fn attributes_before<'a>(toks: &[Token<'a>], mut at: usize) -> Vec<&'a str> {
    let mut names = Vec::new();
    while at >= 2 {
        // Step back over an argument list `( ... )` if there is one.
        let mut name = at - 1;
        if toks[name].is(")") {
            let Some(open) = opening(toks, name) else {
                break;
            };
            if open == 0 {
                break;
            }
            name = open - 1;
        }
        if name >= 1 && toks[name].kind == Kind::Ident && toks[name - 1].is("@") {
            names.push(toks[name].text);
            at = name - 1;
        } else {
            break;
        }
    }
    names
}

/// The range of parameter `arg` inside the header of `fn`, from its attributes to its type.
pub(crate) fn fn_param(toks: &[Token], parts: FnParts, arg: &str) -> Option<Range<usize>> {
    let mut depth = 0;
    for i in parts.open + 1..parts.close {
        match toks[i].text {
            "(" | "<" => depth += 1,
            ")" | ">" => depth -= 1,
            _ if depth == 0 && toks[i].is(arg) && toks.get(i + 1).is_some_and(|t| t.is(":")) => {
                return Some(toks[i].range());
            }
            _ => {}
        }
    }
    None
}

/// The source range of a function's return type (`-> ... ` up to the body), if it has one.
pub(crate) fn fn_return(toks: &[Token], parts: FnParts) -> Option<Range<usize>> {
    let arrow = parts.arrow?;
    let last = parts.body.map_or(toks.len(), |(open, _)| open) - 1;
    (last > arrow).then(|| toks[arrow].start..toks[last].end)
}

/// The byte range of struct member `member` inside the struct declared over `span`.
pub(crate) fn struct_member(src: &str, span: Range<usize>, member: &str) -> Option<Range<usize>> {
    let start = floor_char_boundary(src, span.start);
    let end = floor_char_boundary(src, span.end.max(start));
    let toks = tokens(&src[start..end]);
    let open = toks.iter().position(|t| t.is("{"))?;
    let mut depth = 0;
    for i in open + 1..toks.len() {
        match toks[i].text {
            "(" | "<" => depth += 1,
            ")" | ">" => depth -= 1,
            _ if depth == 0 && toks[i].is(member) && toks.get(i + 1).is_some_and(|t| t.is(":")) => {
                return Some(start + toks[i].start..start + toks[i].end);
            }
            _ => {}
        }
    }
    None
}

/// Where `struct NAME` is declared: the range of the name.
pub(crate) fn find_struct(toks: &[Token], name: &str) -> Option<Range<usize>> {
    (1..toks.len())
        .find(|&i| toks[i - 1].is("struct") && toks[i].is(name))
        .map(|i| toks[i].range())
}

/// Finds `@NAME(ARG)` (or `@NAME` when `arg` is None) inside `range`, returning its range.
pub(crate) fn find_attribute(
    toks: &[Token],
    range: Range<usize>,
    name: &str,
    arg: Option<&str>,
) -> Option<Range<usize>> {
    let inside = |t: &Token| t.start >= range.start && t.end <= range.end;
    (1..toks.len()).find_map(|i| {
        if !(toks[i - 1].is("@") && toks[i].is(name) && inside(&toks[i])) {
            return None;
        }
        match arg {
            None => Some(toks[i - 1].start..toks[i].end),
            Some(a) => {
                let ok = toks.get(i + 1)?.is("(") && toks.get(i + 2)?.is(a);
                let close = matching(toks, i + 1)?;
                ok.then(|| toks[i - 1].start..toks[close].end)
            }
        }
    })
}

/// Where a name is declared with `let`, `var`, `const`, `override`, `fn`, `struct` or as a
/// parameter (`NAME:` right after `(` or `,`): the ranges of the name.
pub(crate) fn declarations(toks: &[Token], name: &str) -> Vec<Range<usize>> {
    let mut out = Vec::new();
    for i in 1..toks.len() {
        if !toks[i].is(name) {
            continue;
        }
        let prev = toks[i - 1].text;
        let mut decl = matches!(prev, "let" | "var" | "const" | "override" | "fn" | "struct");
        // `var<storage, read> NAME`
        decl |= prev == ">" && (0..i).rev().take(8).any(|j| toks[j].is("var"));
        decl |= matches!(prev, "(" | ",") && toks.get(i + 1).is_some_and(|t| t.is(":"));
        if decl {
            out.push(toks[i].range());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_skip_nested_comments_and_keep_arrows() {
        let src = "/* a /* b */ c */ fn f() -> u32 { return 1u; } // x\n";
        let texts: Vec<_> = tokens(src).iter().map(|t| t.text).collect();
        assert_eq!(
            texts,
            ["fn", "f", "(", ")", "->", "u32", "{", "return", "1u", ";", "}"]
        );
    }

    #[test]
    fn numbers_with_exponents_are_one_token() {
        let texts: Vec<_> = tokens("1.5e-3 + 0x1p4f").iter().map(|t| t.text).collect();
        assert_eq!(texts, ["1.5e-3", "+", "0x1p4f"]);
    }

    #[test]
    fn line_col_counts_characters() {
        let src = "ab\nçd x";
        assert_eq!(line_col(src, 0), (1, 1));
        // 'x' is at byte 7 (ç is two bytes) but column 4.
        assert_eq!(line_col(src, src.find('x').unwrap()), (2, 4));
    }

    #[test]
    fn finds_fn_parts_params_and_attributes() {
        let src = "@vertex\nfn vs_main(@location(0) p: vec3<f32>) -> @builtin(position) vec4<f32> {\n return vec4f(p, 1.0);\n}";
        let toks = tokens(src);
        let parts = find_fn(&toks, "vs_main").unwrap();
        assert_eq!(attributes_before(&toks, parts.name - 1), ["vertex"]);
        let p = fn_param(&toks, parts, "p").unwrap();
        assert_eq!(&src[p], "p");
        let ret = fn_return(&toks, parts).unwrap();
        assert_eq!(&src[ret], "-> @builtin(position) vec4<f32>");
    }

    #[test]
    fn attributes_with_arguments() {
        let toks = tokens("@compute @workgroup_size(8, 8) fn cs() {}");
        let f = find_fn(&toks, "cs").unwrap();
        assert_eq!(
            attributes_before(&toks, f.name - 1),
            ["workgroup_size", "compute"]
        );
    }

    #[test]
    fn finds_struct_members_and_declarations() {
        let src =
            "struct S {\n  @location(0) a: vec2<f32>,\n  b: f32,\n}\nfn f(x: f32) { let y = x; }";
        let m = struct_member(src, 0..src.len(), "b").unwrap();
        assert_eq!(line_col(src, m.start), (3, 3));
        let toks = tokens(src);
        assert_eq!(declarations(&toks, "x").len(), 1);
        assert_eq!(declarations(&toks, "y").len(), 1);
        assert_eq!(declarations(&toks, "S").len(), 1);
    }
}
