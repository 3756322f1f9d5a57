//! Command-line helpers shared by gensky and gendaylit: RADIANCE reads option
//! values with `atof`/`atoi` and silently takes 0 for garbage; we reject it
//! with a message naming the option instead.

/// Cursor over the argument list.
pub(crate) struct Args<'a> {
    pub prog: &'static str,
    args: &'a [String],
    pub pos: usize,
}

impl<'a> Args<'a> {
    pub fn new(prog: &'static str, args: &'a [String]) -> Self {
        Args { prog, args, pos: 0 }
    }

    /// The next argument, if any, advancing past it.
    pub fn next(&mut self) -> Option<&'a str> {
        let a = self.args.get(self.pos)?;
        self.pos += 1;
        Some(a.as_str())
    }

    /// The value following option `opt`, parsed as a finite real number.
    pub fn real(&mut self, opt: &str, what: &str) -> Result<f64, String> {
        let prog = self.prog;
        let v = self.next().ok_or_else(|| format!("{prog}: {opt} expects {what}, but the command line ends"))?;
        parse_real(v).ok_or_else(|| format!("{prog}: {opt} expects {what}, got '{v}'"))
    }

    /// The value following option `opt`, parsed as an integer.
    pub fn int(&mut self, opt: &str, what: &str) -> Result<i32, String> {
        let prog = self.prog;
        let v = self.next().ok_or_else(|| format!("{prog}: {opt} expects {what}, but the command line ends"))?;
        parse_int(v).ok_or_else(|| format!("{prog}: {opt} expects {what}, got '{v}'"))
    }
}

/// A finite real number (what `atof` would read from a well-formed word).
pub(crate) fn parse_real(s: &str) -> Option<f64> {
    s.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// An integer, with an optional sign.
pub(crate) fn parse_int(s: &str) -> Option<i32> {
    s.trim().parse::<i32>().ok()
}

/// The echoed command line: RADIANCE's `printargs` quotes words with blanks.
pub(crate) fn command_line(prog: &str, args: &[String]) -> String {
    let mut s = String::from(prog);
    for a in args {
        s.push(' ');
        if a.is_empty() || a.contains([' ', '\t', '\n']) {
            let q = if a.contains('"') { '\'' } else { '"' };
            s.push(q);
            s.push_str(a);
            s.push(q);
        } else {
            s.push_str(a);
        }
    }
    s
}
