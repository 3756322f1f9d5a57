//! The calcomp language's text: tokens and the grammar of RADIANCE's calexpr.c and caldefn.c.
//!
//! ```text
//! file   := { [ NAME ['(' NAME {',' NAME} ')'] ('=' | ':') E1 ] ';' }
//! E1     := E2 { ('+' | '-') E2 }
//! E2     := E3 { ('*' | '/') E3 }
//! E3     := E4 [ '^' E3 ]                  (right-associative)
//! E4     := ['-' | '+'] E5                 (so -x^2 is (-x)^2, as in calcomp)
//! E5     := '(' E1 ')' | NUMBER | NAME [ '(' E1 {',' E1} ')' ]
//! ```
//! Comments are `{ … }` and nest. Names start with a letter and go on with letters, digits, `_`,
//! `.` and the context mark `` ` ``. Nesting is bounded (parentheses, calls and exponents by
//! [`MAX_NESTING`], the tree's depth by [`MAX_DEPTH`]) so that hostile text is refused instead of
//! overflowing the stack.

use crate::error::{Error, Result};

/// Most nested parentheses, calls and exponents in one expression.
pub const MAX_NESTING: usize = 128;
/// Deepest expression tree (a chain `a+b+c+…` is as deep as it is long).
pub const MAX_DEPTH: u32 = 256;

/// Binary operators.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

/// An expression as written (names not yet resolved).
#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Num(f64),
    /// A variable or a function's parameter, and the line it is on.
    Name(String, u32),
    /// A call `name(args…)` and its line.
    Call(String, Vec<Expr>, u32),
    Neg(Box<Expr>),
    Binary(BinOp, Box<Expr>, Box<Expr>),
}

/// One statement `name = expr;`, `name : expr;` or `f(a, b) = expr;`.
#[derive(Clone, Debug, PartialEq)]
pub struct Definition {
    pub name: String,
    /// None for a variable, the parameter names for a function.
    pub params: Option<Vec<String>>,
    /// Defined with `:` (a constant).
    pub constant: bool,
    pub body: Expr,
    pub line: u32,
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Sym(char),
    End,
}

/// Splits calcomp text into tokens, skipping white space and `{ }` comments.
struct Lexer<'a> {
    text: &'a [u8],
    pos: usize,
    line: u32,
    source: &'a str,
}

fn is_name_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_' || c == b'.' || c == b'`'
}

impl<'a> Lexer<'a> {
    fn err(&self, what: impl std::fmt::Display) -> Error {
        Error::parse(format!("{}:{}: {what}", self.source, self.line))
    }

    fn skip_space_and_comments(&mut self) -> Result<()> {
        loop {
            match self.text.get(self.pos) {
                Some(b'\n') => {
                    self.line += 1;
                    self.pos += 1;
                }
                Some(c) if c.is_ascii_whitespace() => self.pos += 1,
                Some(b'{') => {
                    let start = self.line;
                    let mut depth = 0usize;
                    loop {
                        match self.text.get(self.pos) {
                            None => {
                                return Err(Error::parse(format!(
                                    "{}:{start}: comment '{{' is not closed by '}}'",
                                    self.source
                                )));
                            }
                            Some(b'{') => depth += 1,
                            Some(b'}') => depth -= 1,
                            Some(b'\n') => self.line += 1,
                            _ => {}
                        }
                        self.pos += 1;
                        if depth == 0 {
                            break;
                        }
                    }
                }
                _ => return Ok(()),
            }
        }
    }

    /// The next token and the line it starts on.
    fn next(&mut self) -> Result<(Tok, u32)> {
        self.skip_space_and_comments()?;
        let line = self.line;
        let Some(&c) = self.text.get(self.pos) else { return Ok((Tok::End, line)) };
        if c.is_ascii_alphabetic() {
            let start = self.pos;
            while self.text.get(self.pos).is_some_and(|&c| is_name_char(c)) {
                self.pos += 1;
            }
            let name = String::from_utf8_lossy(&self.text[start..self.pos]).into_owned();
            return Ok((Tok::Name(name), line));
        }
        if c.is_ascii_digit() || c == b'.' {
            return self.number().map(|v| (Tok::Num(v), line));
        }
        self.pos += 1;
        match c {
            b'+' | b'-' | b'*' | b'/' | b'^' | b'(' | b')' | b',' | b';' | b'=' | b':' => {
                Ok((Tok::Sym(c as char), line))
            }
            _ => {
                let shown = std::str::from_utf8(&self.text[self.pos - 1..])
                    .ok()
                    .and_then(|s| s.chars().next())
                    .map_or(format!("byte 0x{c:02x}"), |ch| format!("'{ch}'"));
                Err(self.err(format!("unexpected character {shown}")))
            }
        }
    }

    /// getnum: digits [. digits] [e [+-] digits].
    fn number(&mut self) -> Result<f64> {
        let start = self.pos;
        let digits = |l: &mut Self| {
            let s = l.pos;
            while l.text.get(l.pos).is_some_and(u8::is_ascii_digit) {
                l.pos += 1;
            }
            l.pos - s
        };
        let whole = digits(self);
        if self.text.get(self.pos) == Some(&b'.') {
            self.pos += 1;
            if digits(self) == 0 && whole == 0 {
                return Err(self.err("badly formed number '.'"));
            }
        }
        if matches!(self.text.get(self.pos), Some(b'e' | b'E')) {
            self.pos += 1;
            if matches!(self.text.get(self.pos), Some(b'+' | b'-')) {
                self.pos += 1;
            }
            if digits(self) == 0 {
                return Err(self.err("number with a missing exponent"));
            }
        }
        let s = std::str::from_utf8(&self.text[start..self.pos]).unwrap_or("");
        let v: f64 = s.parse().map_err(|_| self.err(format!("badly formed number '{s}'")))?;
        if !v.is_finite() {
            return Err(self.err(format!("number '{s}' is out of range")));
        }
        Ok(v)
    }
}

/// Recursive-descent parser over the lexer with one token of look-ahead.
struct Parser<'a> {
    lex: Lexer<'a>,
    tok: Tok,
    line: u32,
    nesting: usize,
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number {v}"),
        Tok::Name(n) => format!("name '{n}'"),
        Tok::Sym(c) => format!("'{c}'"),
        Tok::End => "end of text".into(),
    }
}

impl<'a> Parser<'a> {
    fn new(text: &'a str, source: &'a str) -> Result<Self> {
        let mut lex = Lexer { text: text.as_bytes(), pos: 0, line: 1, source };
        let (tok, line) = lex.next()?;
        Ok(Parser { lex, tok, line, nesting: 0 })
    }

    fn advance(&mut self) -> Result<()> {
        let (tok, line) = self.lex.next()?;
        self.tok = tok;
        self.line = line;
        Ok(())
    }

    fn err(&self, what: impl std::fmt::Display) -> Error {
        Error::parse(format!("{}:{}: {what}", self.lex.source, self.line))
    }

    fn expect(&mut self, c: char) -> Result<()> {
        if self.tok != Tok::Sym(c) {
            return Err(self.err(format!("'{c}' expected, found {}", describe(&self.tok))));
        }
        self.advance()
    }

    fn nest(&mut self) -> Result<()> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(self.err(format!("expression nested more than {MAX_NESTING} levels deep")));
        }
        Ok(())
    }

    fn checked(&self, e: Expr, depth: u32) -> Result<(Expr, u32)> {
        if depth > MAX_DEPTH {
            return Err(self.err(format!("expression more than {MAX_DEPTH} operations deep")));
        }
        Ok((e, depth))
    }

    fn e1(&mut self) -> Result<(Expr, u32)> {
        let (mut e, mut d) = self.e2()?;
        while let Tok::Sym(c @ ('+' | '-')) = self.tok {
            self.advance()?;
            let (r, dr) = self.e2()?;
            let op = if c == '+' { BinOp::Add } else { BinOp::Sub };
            (e, d) = self.checked(Expr::Binary(op, Box::new(e), Box::new(r)), d.max(dr) + 1)?;
        }
        Ok((e, d))
    }

    fn e2(&mut self) -> Result<(Expr, u32)> {
        let (mut e, mut d) = self.e3()?;
        while let Tok::Sym(c @ ('*' | '/')) = self.tok {
            self.advance()?;
            let (r, dr) = self.e3()?;
            let op = if c == '*' { BinOp::Mul } else { BinOp::Div };
            (e, d) = self.checked(Expr::Binary(op, Box::new(e), Box::new(r)), d.max(dr) + 1)?;
        }
        Ok((e, d))
    }

    fn e3(&mut self) -> Result<(Expr, u32)> {
        let (e, d) = self.e4()?;
        if self.tok != Tok::Sym('^') {
            return Ok((e, d));
        }
        self.advance()?;
        self.nest()?;
        let (r, dr) = self.e3()?;
        self.nesting -= 1;
        self.checked(Expr::Binary(BinOp::Pow, Box::new(e), Box::new(r)), d.max(dr) + 1)
    }

    fn e4(&mut self) -> Result<(Expr, u32)> {
        match self.tok {
            Tok::Sym('-') => {
                self.advance()?;
                let (e, d) = self.e5()?;
                match e {
                    Expr::Num(v) => Ok((Expr::Num(-v), d)),
                    Expr::Neg(inner) => Ok((*inner, d.saturating_sub(1))),
                    e => self.checked(Expr::Neg(Box::new(e)), d + 1),
                }
            }
            Tok::Sym('+') => {
                self.advance()?;
                self.e5()
            }
            _ => self.e5(),
        }
    }

    fn e5(&mut self) -> Result<(Expr, u32)> {
        match std::mem::replace(&mut self.tok, Tok::End) {
            Tok::Sym('(') => {
                self.advance()?;
                self.nest()?;
                let e = self.e1()?;
                self.nesting -= 1;
                self.expect(')')?;
                Ok(e)
            }
            Tok::Num(v) => {
                self.advance()?;
                Ok((Expr::Num(v), 1))
            }
            Tok::Name(name) => {
                let line = self.line;
                self.advance()?;
                if self.tok != Tok::Sym('(') {
                    return Ok((Expr::Name(name, line), 1));
                }
                self.nest()?;
                let mut args = Vec::new();
                let mut depth = 0;
                loop {
                    self.advance()?;
                    let (a, d) = self.e1()?;
                    depth = depth.max(d);
                    args.push(a);
                    if self.tok != Tok::Sym(',') {
                        break;
                    }
                }
                self.nesting -= 1;
                self.expect(')')?;
                self.checked(Expr::Call(name, args, line), depth + 1)
            }
            other => {
                let e = self.err(format!("unexpected {} in an expression", describe(&other)));
                self.tok = other;
                Err(e)
            }
        }
    }

    /// egetdefn: `NAME [ '(' params ')' ] ('=' | ':') E1`.
    fn definition(&mut self) -> Result<Definition> {
        let line = self.line;
        let Tok::Name(name) = std::mem::replace(&mut self.tok, Tok::End) else {
            return Err(self.err("a definition must start with a name"));
        };
        self.advance()?;
        let mut params = None;
        if self.tok == Tok::Sym('(') {
            let mut list: Vec<String> = Vec::new();
            loop {
                self.advance()?;
                match std::mem::replace(&mut self.tok, Tok::End) {
                    Tok::Name(p) if !p.contains('`') => {
                        if list.contains(&p) {
                            return Err(self.err(format!("parameter '{p}' of '{name}' is named twice")));
                        }
                        list.push(p);
                    }
                    other => {
                        return Err(self.err(format!(
                            "illegal parameter name {} in the definition of '{name}'",
                            describe(&other)
                        )));
                    }
                }
                self.advance()?;
                if self.tok != Tok::Sym(',') {
                    break;
                }
            }
            self.expect(')')?;
            params = Some(list);
        }
        let constant = match self.tok {
            Tok::Sym('=') => false,
            Tok::Sym(':') => true,
            _ => return Err(self.err(format!("'=' or ':' expected after '{name}', found {}", describe(&self.tok)))),
        };
        self.advance()?;
        let (body, _) = self.e1()?;
        Ok(Definition { name, params, constant, body, line })
    }
}

/// Parse a whole `.cal` text into its definitions, in order; `source` names it in messages.
pub fn parse_definitions(text: &str, source: &str) -> Result<Vec<Definition>> {
    let mut p = Parser::new(text, source)?;
    let mut defs = Vec::new();
    loop {
        match p.tok {
            Tok::End => return Ok(defs),
            Tok::Sym(';') => p.advance()?,
            _ => {
                defs.push(p.definition()?);
                match p.tok {
                    Tok::End => return Ok(defs),
                    Tok::Sym(';') => p.advance()?,
                    _ => return Err(p.err(format!("';' expected, found {}", describe(&p.tok)))),
                }
            }
        }
    }
}

/// Parse one expression (a `brightfunc` argument, say) that must use the whole text.
pub fn parse_expression(text: &str, source: &str) -> Result<Expr> {
    let mut p = Parser::new(text, source)?;
    let (e, _) = p.e1()?;
    if p.tok != Tok::End {
        return Err(p.err(format!("unexpected {} after the expression", describe(&p.tok))));
    }
    Ok(e)
}
