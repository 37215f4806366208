//! The direct load path: the rules of rule blocks read straight from the text into a
//! [`fuzzy::RuleBase`], without tokens or syntax-tree nodes.
//!
//! A large file is almost all rules (a generated 1 MB file: 16 000 rules, 200 lines of
//! declarations). In [`crate::load_engine`], the lexer hands every `RULE` keyword to
//! [`scan`], which guesses at a few instructions a byte where the run of rules starting there
//! ends; the lexer skips the run, so the token array, the syntax tree and the limits checks
//! only see the declarations and rule-block heads ([`attach`] checks each run stood between
//! two items of a rule block). Lowering then reads each run exactly with [`read`] and a
//! resolving sink ([`crate::lower`]) that pushes the rules into the rule base; a wrong guess
//! makes that read give up.
//!
//! This path covers the common forms only: integer labels, `v IS [NOT] t`, bare variables,
//! `NOT`, parentheses, AND/OR chains up to [`crate::lower::LEFT_FOLD_MAX`] parts,
//! subconclusions `v IS t` separated by `,` or AND, one trailing `WITH number`, `;` after
//! every rule, and the comments and white space of the lexer (but `%` lines). On anything
//! else, and on every error, it gives up ([`GiveUp`]) and the whole text is read again by the
//! syntax-tree path, which alone reports errors: both paths accept the same texts, give the
//! same engines, and every error comes from one place.

use crate::limits::Limits;
use crate::Dialect;

/// A run of rules `RULE ...; RULE ...;` that the lexer left out of the token stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Region {
    /// Offset of the first `RULE`.
    pub start: usize,
    /// Offset just after the last rule's `;`.
    pub end: usize,
    /// Number of rules in the run.
    pub rules: usize,
}

/// The direct path cannot read this text as the syntax-tree path would (unsupported form
/// or an error): the caller reads it the other way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct GiveUp;

type R<T> = Result<T, GiveUp>;

/// What the reader needs from the options.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cfg {
    /// `#` starts a line comment (not in the strict dialect).
    pub hash_comments: bool,
    /// The dialect, for reserved words.
    pub dialect: Dialect,
    /// Deepest nesting of parentheses and NOT.
    pub max_depth: usize,
    /// The limits (identifier length, subconditions and subconclusions per rule).
    pub limits: Limits,
}

impl Cfg {
    /// The configuration for `dialect` and `limits`, or `None` for the dialects this path
    /// does not read (strict: extension checks; jFuzzyLogic: AND and OR of equal priority).
    pub fn new(dialect: Dialect, limits: &Limits) -> Option<Cfg> {
        matches!(dialect, Dialect::Tolerant | Dialect::Fuzzylite).then(|| Cfg {
            hash_comments: true,
            dialect,
            max_depth: limits.depth(),
            limits: *limits,
        })
    }
}

/// A name as written in a rule, with its bytes packed into a `u64` (little-endian,
/// zero-padded) when it has at most 8 bytes, else 0: a hash key without a string hash.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Word<'s> {
    /// The spelling.
    pub text: &'s str,
    /// The packed bytes, 0 for longer names.
    pub key: u64,
}

/// Receives a rule in postfix order, names as written; an error gives up. It must check the
/// names: the reader does not check that they are not reserved words or too long, because
/// a resolving sink finds every name among the declared ones (which passed those checks,
/// and case does not matter to them) or gives up.
pub(crate) trait Sink {
    /// `var IS [NOT] term`.
    fn is(&mut self, var: Word<'_>, term: Word<'_>, negated: bool) -> R<()>;
    /// A bare variable used as a degree.
    fn var(&mut self, var: Word<'_>) -> R<()>;
    /// `NOT` of the top operand.
    fn not(&mut self);
    /// AND of the two top operands.
    fn and(&mut self);
    /// OR of the two top operands.
    fn or(&mut self);
    /// A subconclusion `var IS term`.
    fn conclusion(&mut self, var: Word<'_>, term: Word<'_>) -> R<()>;
    /// The end of a rule: its label (decimal digits, no leading zero) and weight.
    fn finish(&mut self, label: &str, weight: Option<f64>) -> R<()>;
}

/// Where the run of rules starting at the `RULE` keyword at `start` seems to end, and how
/// many rules it has: up to the first `;` not followed by another `RULE`, one rule per `;`.
/// A guess (a `;` in a comment fools it), made at a few instructions a byte: [`read`]
/// checks it exactly, and gives up where it was wrong.
pub(crate) fn scan(b: &[u8], start: usize) -> Option<(usize, usize)> {
    let mut i = start;
    let mut n = 0;
    loop {
        let semi = find_semi(b, i)?;
        n += 1;
        let end = semi + 1;
        let mut j = end;
        while j < b.len() && class(b[j]) & SPACE != 0 {
            j += 1;
        }
        let another = b
            .get(j..j + 4)
            .is_some_and(|w| w.eq_ignore_ascii_case(b"RULE"))
            && !b.get(j + 4).is_some_and(|&c| ident_char(c));
        if !another {
            return Some((end, n));
        }
        i = j + 4;
    }
}

/// The first `;` at or after `i`, eight bytes at a time.
fn find_semi(b: &[u8], mut i: usize) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    while let Some(chunk) = b.get(i..i + 8) {
        let mut a = [0u8; 8];
        a.copy_from_slice(chunk);
        // a zero byte of `x` is a `;` of the chunk (the classic has-zero-byte test; its
        // lowest flagged byte is exact)
        let x = u64::from_le_bytes(a) ^ (ONES * u64::from(b';'));
        let found = x.wrapping_sub(ONES) & !x & HIGH;
        if found != 0 {
            return Some(i + (found.trailing_zeros() / 8) as usize);
        }
        i += 8;
    }
    b.get(i..)?.iter().position(|&c| c == b';').map(|k| i + k)
}

/// Reads the rules from the `RULE` keyword at `start` to `end` (just after a `;`), as
/// [`scan`] found them; returns how many there are.
pub(crate) fn read<S: Sink>(
    src: &str,
    start: usize,
    end: usize,
    cfg: &Cfg,
    sink: &mut S,
) -> R<usize> {
    let mut p = P {
        b: src.as_bytes(),
        src,
        i: start,
        t: Tok::default(),
        cfg,
        sink,
        leaves: 0,
    };
    p.bump()?;
    let mut n = 0;
    loop {
        p.expect_kw(Kw::Rule)?;
        p.rule()?;
        n += 1;
        // just after the rule's `;`
        match p.i.cmp(&end) {
            std::cmp::Ordering::Less => p.bump()?,
            std::cmp::Ordering::Equal => return Ok(n),
            std::cmp::Ordering::Greater => return Err(GiveUp),
        }
    }
}

/// The words the rule grammar needs, recognised once per token.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum Kw {
    #[default]
    None,
    Rule,
    If,
    Then,
    Is,
    And,
    Or,
    Not,
    With,
    /// A hedge other than `not` (`very`, `somewhat`, `extremely`, `seldom`, `any`).
    Hedge,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
enum K {
    /// A word.
    Word,
    /// A numeric literal; `int`: digits only.
    Num { int: bool },
    /// One of `,` `;` `:` `(` `)`.
    Punct(u8),
    /// Anything else, and the end of the text.
    #[default]
    Other,
}

#[derive(Debug, Clone, Copy, Default)]
struct Tok {
    k: K,
    kw: Kw,
    s: u32,
    e: u32,
    key: u64,
}

impl Tok {
    fn range(&self) -> std::ops::Range<usize> {
        self.s as usize..self.e as usize
    }
}

const fn pack(w: &[u8]) -> u64 {
    let mut k = 0u64;
    let mut j = 0;
    while j < w.len() && j < 8 {
        k |= (w[j] as u64) << (8 * j);
        j += 1;
    }
    k
}

/// The words of [`Kw`], by slot of a perfect hash of their packed lower-case bytes.
static KEYWORDS: [(u64, Kw); 16] = {
    let words: [(&[u8], Kw); 12] = [
        (b"rule", Kw::Rule),
        (b"if", Kw::If),
        (b"then", Kw::Then),
        (b"is", Kw::Is),
        (b"and", Kw::And),
        (b"or", Kw::Or),
        (b"not", Kw::Not),
        (b"with", Kw::With),
        (b"very", Kw::Hedge),
        (b"somewhat", Kw::Hedge),
        (b"seldom", Kw::Hedge),
        (b"any", Kw::Hedge),
    ];
    let mut t = [(0u64, Kw::None); 16];
    let mut k = 0;
    while k < words.len() {
        let key = pack(words[k].0);
        // a collision would leave a slot's first word unrecognised (the unit tests read
        // every keyword)
        t[slot(key)] = (key, words[k].1);
        k += 1;
    }
    t
};

/// The perfect hash: distinct slots for the 12 words (found by search).
const fn slot(key: u64) -> usize {
    (key.wrapping_mul(0xa648_a7dd_0683_9eb9) >> 60) as usize
}

fn keyword(key: u64, len: usize, text: &[u8]) -> Kw {
    if len > 8 {
        return if text.eq_ignore_ascii_case(b"extremely") {
            Kw::Hedge
        } else {
            Kw::None
        };
    }
    // ASCII letters to lower case (digits keep their 0x20 bit; `_` becomes 0x7f, which no
    // keyword has)
    let lower = key | (0x2020_2020_2020_2020u64 >> (8 * (8 - len)));
    let (k, kw) = KEYWORDS[slot(lower)];
    if k == lower {
        kw
    } else {
        Kw::None
    }
}

struct P<'s, 'c, S> {
    b: &'s [u8],
    src: &'s str,
    /// Just after the current token.
    i: usize,
    /// The current token.
    t: Tok,
    cfg: &'c Cfg,
    sink: &'c mut S,
    /// Subconditions of the rule being read.
    leaves: usize,
}

/// Byte classes: one table look-up per byte in the scanning loops.
const START: u8 = 1;
const IDENT: u8 = 2;
const DIGIT: u8 = 4;
const SPACE: u8 = 8;
/// `(`, `/`, `#`: may open a comment.
const OPENER: u8 = 16;

static CLASS: [u8; 256] = {
    let mut t = [0u8; 256];
    let mut c = 0;
    while c < 256 {
        let b = c as u8;
        t[c] = if b.is_ascii_alphabetic() || b == b'_' {
            START | IDENT
        } else if b.is_ascii_digit() {
            IDENT | DIGIT
        } else if matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0c) {
            SPACE
        } else if matches!(b, b'(' | b'/' | b'#') {
            OPENER
        } else {
            0
        };
        c += 1;
    }
    t
};

fn class(c: u8) -> u8 {
    CLASS[c as usize]
}

fn ident_char(c: u8) -> bool {
    class(c) & IDENT != 0
}

/// A byte that would continue a numeric literal in the lexer (a separator, a point, a
/// based literal, an exponent) or glue a name to it.
fn number_char(c: u8) -> bool {
    ident_char(c) || c == b'.' || c == b'#'
}

impl<'s, S: Sink> P<'s, '_, S> {
    fn at(&self, j: usize) -> u8 {
        self.b.get(j).copied().unwrap_or(0)
    }

    /// Skips white space and comments as the lexer does.
    #[inline]
    fn ws(&mut self) -> R<()> {
        loop {
            let c = class(self.at(self.i));
            if c & SPACE != 0 {
                self.i += 1;
            } else if c & OPENER != 0 {
                return self.comments();
            } else {
                return Ok(());
            }
        }
    }

    /// [`Self::ws`] at what may be a comment.
    #[cold]
    fn comments(&mut self) -> R<()> {
        loop {
            let c = self.at(self.i);
            if class(c) & SPACE != 0 {
                self.i += 1;
                continue;
            }
            match c {
                b'(' if self.at(self.i + 1) == b'*' => self.i = self.find(b"*)")?,
                b'/' if self.at(self.i + 1) == b'*' => self.i = self.find(b"*/")?,
                b'/' if self.at(self.i + 1) == b'/' => self.skip_line(),
                b'#' if self.cfg.hash_comments => self.skip_line(),
                _ => return Ok(()),
            }
        }
    }

    /// The offset after the first `pat` following the comment opener at `self.i`.
    fn find(&self, pat: &[u8; 2]) -> R<usize> {
        let mut j = self.i + 2;
        while j + 1 < self.b.len() {
            if self.b[j] == pat[0] && self.b[j + 1] == pat[1] {
                return Ok(j + 2);
            }
            j += 1;
        }
        Err(GiveUp)
    }

    fn skip_line(&mut self) {
        while self.i < self.b.len() && self.b[self.i] != b'\n' {
            self.i += 1;
        }
    }

    fn digits(&mut self) -> bool {
        let s = self.i;
        while class(self.at(self.i)) & DIGIT != 0 {
            self.i += 1;
        }
        self.i > s
    }

    /// Reads the next token.
    #[inline]
    fn bump(&mut self) -> R<()> {
        self.ws()?;
        let s = self.i;
        // the common token: a word with 8 bytes of text from its start (one load packs it)
        if let Some(w8) = self.b.get(s..s + 8) {
            if class(w8[0]) & START != 0 {
                let mut a = [0u8; 8];
                a.copy_from_slice(w8);
                let mut j = s + 1;
                while self.b.get(j).is_some_and(|&c| ident_char(c)) {
                    j += 1;
                }
                let len = j - s;
                let key = if len <= 8 {
                    u64::from_le_bytes(a) & (u64::MAX >> (8 * (8 - len)))
                } else {
                    0
                };
                self.t = Tok {
                    k: K::Word,
                    kw: keyword(key, len, &self.b[s..j]),
                    s: s as u32,
                    e: j as u32,
                    key,
                };
                self.i = j;
                return Ok(());
            }
        }
        self.bump_other(s)
    }

    /// [`Self::bump`] for the other tokens, at `s`.
    #[inline(never)]
    fn bump_other(&mut self, s: usize) -> R<()> {
        let c = self.at(s);
        let mut t = Tok {
            s: s as u32,
            ..Tok::default()
        };
        let cls = class(c);
        if cls & START != 0 {
            let mut j = s + 1;
            while j < self.b.len() && ident_char(self.b[j]) {
                j += 1;
            }
            let len = j - s;
            t.k = K::Word;
            if len <= 8 {
                t.key = pack(&self.b[s..j]);
            }
            t.kw = keyword(t.key, len, &self.b[s..j]);
            self.i = j;
        } else if cls & DIGIT != 0 {
            self.digits();
            let mut int = true;
            if self.at(self.i) == b'.' && self.at(self.i + 1).is_ascii_digit() {
                self.i += 1;
                self.digits();
                int = false;
            }
            if matches!(self.at(self.i), b'e' | b'E') {
                self.i += 1;
                if matches!(self.at(self.i), b'+' | b'-') {
                    self.i += 1;
                }
                if !self.digits() {
                    return Err(GiveUp);
                }
                int = false;
            }
            // `1_000`, `1.`, `16#FF`, `1x`: the lexer's business
            if number_char(self.at(self.i)) {
                return Err(GiveUp);
            }
            t.k = K::Num { int };
        } else {
            match c {
                b':' if self.at(s + 1) == b'=' => return Err(GiveUp),
                b',' | b';' | b':' | b'(' | b')' => {
                    t.k = K::Punct(c);
                    self.i += 1;
                }
                _ => {}
            }
        }
        t.e = self.i as u32;
        self.t = t;
        Ok(())
    }

    fn expect_kw(&mut self, k: Kw) -> R<()> {
        if self.t.kw != k {
            return Err(GiveUp);
        }
        self.bump()
    }

    fn expect_punct(&mut self, c: u8) -> R<()> {
        if self.t.k != K::Punct(c) {
            return Err(GiveUp);
        }
        self.bump()
    }

    /// The current token as a name (a word that is none of the rule grammar's words), then
    /// the next token.
    fn name(&mut self) -> R<Word<'s>> {
        if self.t.k != K::Word || self.t.kw != Kw::None {
            return Err(GiveUp);
        }
        let w = Word {
            text: self.src.get(self.t.range()).ok_or(GiveUp)?,
            key: self.t.key,
        };
        self.bump()?;
        Ok(w)
    }

    /// At the label, after `RULE`; ends on the rule's `;` (not consumed).
    fn rule(&mut self) -> R<()> {
        // labels keyed by value in lowering: no leading zeros, at most 18 digits
        let label = match self.t.k {
            K::Num { int: true } => self.src.get(self.t.range()).ok_or(GiveUp)?,
            _ => return Err(GiveUp),
        };
        if label.len() > 18 || (label.len() > 1 && label.starts_with('0')) {
            return Err(GiveUp);
        }
        self.bump()?;
        self.expect_punct(b':')?;
        self.expect_kw(Kw::If)?;
        self.leaves = 0;
        self.cond(0)?;
        self.expect_kw(Kw::Then)?;
        self.conclusion()?;
        let mut conclusions = 1usize;
        let mut weight = None;
        loop {
            match (self.t.k, self.t.kw) {
                (K::Punct(b','), _) | (K::Word, Kw::And) => self.bump()?,
                (K::Word, Kw::With) => {
                    self.bump()?;
                    weight = Some(self.weight()?);
                    break;
                }
                _ => break,
            }
            self.conclusion()?;
            conclusions += 1;
        }
        if self.t.k != K::Punct(b';')
            || conclusions > self.cfg.limits.subconclusions
            || self.leaves > self.cfg.limits.subconditions
        {
            return Err(GiveUp);
        }
        self.sink.finish(label, weight)
    }

    /// A weight literal in [0, 1] (no sign, as the lexer reads it).
    fn weight(&mut self) -> R<f64> {
        if !matches!(self.t.k, K::Num { .. }) {
            return Err(GiveUp);
        }
        let v = crate::lex::number_value(self.src.get(self.t.range()).ok_or(GiveUp)?);
        self.bump()?;
        if (0.0..=1.0).contains(&v) {
            Ok(v)
        } else {
            Err(GiveUp)
        }
    }

    fn conclusion(&mut self) -> R<()> {
        let var = self.name()?;
        self.expect_kw(Kw::Is)?;
        // hedges (and hedge words as terms) are left to the syntax-tree path
        let term = self.name()?;
        self.sink.conclusion(var, term)
    }

    /// A condition: OR of AND chains (the syntax-tree path's `cond`).
    fn cond(&mut self, depth: usize) -> R<()> {
        if depth > self.cfg.max_depth {
            return Err(GiveUp);
        }
        self.and_expr(depth)?;
        let mut parts = 1;
        while self.t.kw == Kw::Or {
            self.bump()?;
            self.and_expr(depth)?;
            parts += 1;
            // longer chains are lowered to a balanced tree
            if parts > crate::lower::LEFT_FOLD_MAX {
                return Err(GiveUp);
            }
            self.sink.or();
        }
        Ok(())
    }

    fn and_expr(&mut self, depth: usize) -> R<()> {
        self.not_expr(depth)?;
        let mut parts = 1;
        while self.t.kw == Kw::And {
            self.bump()?;
            self.not_expr(depth)?;
            parts += 1;
            if parts > crate::lower::LEFT_FOLD_MAX {
                return Err(GiveUp);
            }
            self.sink.and();
        }
        Ok(())
    }

    fn not_expr(&mut self, depth: usize) -> R<()> {
        if depth > self.cfg.max_depth {
            return Err(GiveUp);
        }
        if self.t.kw == Kw::Not {
            self.bump()?;
            self.not_expr(depth + 1)?;
            self.sink.not();
            return Ok(());
        }
        self.primary(depth)
    }

    fn primary(&mut self, depth: usize) -> R<()> {
        if self.t.k == K::Punct(b'(') {
            self.bump()?;
            self.cond(depth + 1)?;
            return self.expect_punct(b')');
        }
        let var = self.name()?;
        self.leaves += 1;
        if self.t.kw != Kw::Is {
            return self.sink.var(var);
        }
        self.bump()?;
        // only `v IS NOT t`: other hedges, and hedge words used as terms, are left to the
        // syntax-tree path (`name` refuses them)
        let negated = self.t.kw == Kw::Not;
        if negated {
            self.bump()?;
        }
        let term = self.name()?;
        self.sink.is(var, term, negated)
    }
}

/// The runs of rules of a file, each attached to its rule block.
#[derive(Debug)]
pub(crate) struct Attached<'s> {
    /// The text the runs are in.
    pub src: &'s str,
    /// How to read them.
    pub cfg: Cfg,
    /// (RULEBLOCK keyword, run), in file order.
    runs: Vec<(crate::span::Span, Region)>,
}

impl Attached<'_> {
    /// The runs of the rule block whose RULEBLOCK keyword is at `keyword`, in order.
    pub fn of(&self, keyword: crate::span::Span) -> impl Iterator<Item = &Region> + '_ {
        // runs are in file order, so their blocks are too
        let from = self.runs.partition_point(|(k, _)| k.start < keyword.start);
        self.runs[from..]
            .iter()
            .take_while(move |(k, _)| *k == keyword)
            .map(|(_, r)| r)
    }
}

/// Attaches each run to the rule block it was cut from, checking that it stood between two
/// items of that block (anywhere else, the syntax-tree path would read its tokens
/// differently); also applies the limit on rules per block. `None` if a run fits nowhere
/// or a block has too many rules. Runs, blocks and items are all in file order: one merge.
pub(crate) fn attach<'s>(
    src: &'s str,
    cfg: Cfg,
    file: &crate::ast::File<'_>,
    regions: &[Region],
) -> Option<Attached<'s>> {
    use crate::ast::{FbItem, RuleBlockItem};
    let item_span = |it: &RuleBlockItem<'_>| match it {
        RuleBlockItem::And(_, s)
        | RuleBlockItem::Or(_, s)
        | RuleBlockItem::Act(_, s)
        | RuleBlockItem::Accu(_, s)
        | RuleBlockItem::Enabled(_, s) => *s,
        RuleBlockItem::Rule(rule) => rule.span,
    };
    let mut blocks = file
        .blocks
        .iter()
        .flat_map(|fb| &fb.items)
        .filter_map(|it| match it {
            FbItem::RuleBlock(rb) => Some(rb),
            _ => None,
        })
        .peekable();
    let mut runs = Vec::with_capacity(regions.len());
    let mut item = 0;
    let mut in_block = 0usize;
    for r in regions {
        // the block whose END_RULEBLOCK (its span's last 13 bytes) is after the run
        while blocks
            .peek()
            .is_some_and(|rb| rb.span.end() < r.end + "END_RULEBLOCK".len())
        {
            blocks.next();
            item = 0;
            in_block = 0;
        }
        let rb = blocks.peek()?;
        let head_end = rb.name.as_ref().map_or(rb.keyword.end(), |n| n.span.end());
        if r.start < head_end {
            return None;
        }
        while rb
            .items
            .get(item)
            .is_some_and(|it| item_span(it).end() <= r.start)
        {
            item += 1;
        }
        if rb
            .items
            .get(item)
            .is_some_and(|it| item_span(it).start() < r.end)
        {
            return None;
        }
        in_block += r.rules;
        if in_block > cfg.limits.rules {
            return None;
        }
        runs.push((rb.keyword, *r));
    }
    Some(Attached { src, cfg, runs })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Records what the reader saw, as text.
    #[derive(Default)]
    struct Trace(Vec<String>);

    impl Sink for Trace {
        fn is(&mut self, v: Word<'_>, t: Word<'_>, n: bool) -> R<()> {
            let (v, t) = (v.text, t.text);
            self.0.push(format!("{v}{}{t}", if n { "!" } else { "=" }));
            Ok(())
        }
        fn var(&mut self, v: Word<'_>) -> R<()> {
            self.0.push(v.text.to_string());
            Ok(())
        }
        fn not(&mut self) {
            self.0.push("NOT".into());
        }
        fn and(&mut self) {
            self.0.push("AND".into());
        }
        fn or(&mut self) {
            self.0.push("OR".into());
        }
        fn conclusion(&mut self, v: Word<'_>, t: Word<'_>) -> R<()> {
            self.0.push(format!("=>{}={}", v.text, t.text));
            Ok(())
        }
        fn finish(&mut self, l: &str, w: Option<f64>) -> R<()> {
            self.0.push(format!("#{l}:{w:?}"));
            Ok(())
        }
    }

    fn trace(src: &str) -> R<(usize, usize, String)> {
        let cfg = Cfg::new(Dialect::Tolerant, &Limits::default()).ok_or(GiveUp)?;
        let mut t = Trace::default();
        let (end, n) = scan(src.as_bytes(), 0).ok_or(GiveUp)?;
        if super::read(src, 0, end, &cfg, &mut t)? != n {
            return Err(GiveUp);
        }
        Ok((end, n, t.0.join(" ")))
    }

    #[test]
    fn postfix_order_and_the_end_of_a_run() {
        let src = "RULE 1 : IF a IS x AND NOT (b IS NOT y OR c) THEN o IS p, q IS r WITH 0.5;\n\
                   rule 2: if a is x or b is y and c is z then o is p; END_RULEBLOCK";
        let (end, n, t) = trace(src).expect("reads");
        assert_eq!(n, 2);
        assert_eq!(&src[end..], " END_RULEBLOCK");
        assert_eq!(
            t,
            "a=x b!y c OR NOT AND =>o=p =>q=r #1:Some(0.5) \
             a=x b=y c=z AND OR =>o=p #2:None"
        );
    }

    #[test]
    fn every_word_of_the_grammar_is_recognised_in_any_case() {
        for (w, k) in [
            ("RULE", Kw::Rule),
            ("if", Kw::If),
            ("Then", Kw::Then),
            ("IS", Kw::Is),
            ("and", Kw::And),
            ("Or", Kw::Or),
            ("NOT", Kw::Not),
            ("with", Kw::With),
            ("VERY", Kw::Hedge),
            ("somewhat", Kw::Hedge),
            ("Seldom", Kw::Hedge),
            ("any", Kw::Hedge),
            ("EXTREMELY", Kw::Hedge),
            ("rules", Kw::None),
            ("i_s", Kw::None),
            ("x10", Kw::None),
            ("nots", Kw::None),
            ("extremelyy", Kw::None),
        ] {
            let b = w.as_bytes();
            let key = if b.len() <= 8 { pack(b) } else { 0 };
            assert_eq!(keyword(key, b.len(), b), k, "{w}");
        }
    }

    #[test]
    fn semicolons_are_found_at_every_offset() {
        for len in 0..40 {
            for at in 0..len {
                let mut b = vec![b'x'; len];
                b[at] = b';';
                // bytes just above and below `;` must not match
                if at + 1 < len {
                    b[at + 1] = b';' + 1;
                }
                for from in 0..=len {
                    let want = (from <= at).then_some(at);
                    assert_eq!(find_semi(&b, from), want, "len {len} at {at} from {from}");
                }
            }
        }
        assert_eq!(find_semi(b"\x3a\xbb;", 0), Some(2));
    }

    #[test]
    fn comments_inside_rules_are_skipped() {
        let src = "RULE 1 (* a *) : /* b */ IF a IS x // c\n THEN # d\n o IS p;";
        assert_eq!(trace(src).map(|r| r.1), Ok(1));
    }

    #[test]
    fn unsupported_or_wrong_forms_give_up() {
        for src in [
            "RULE 01 : IF a IS x THEN o IS p;",
            "RULE r1 : IF a IS x THEN o IS p;",
            "RULE 1_0 : IF a IS x THEN o IS p;",
            "RULE 1 : IF a IS very x THEN o IS p;",
            "RULE 1 : IF a IS x THEN o IS p",
            "RULE 1 : IF a IS x THEN o IS p WITH 1.5;",
            "RULE 1 : IF a IS x THEN o IS p WITH w;",
            "RULE 1 : IF a IS x THEN o IS p WITH 0.5, q IS r;",
            "RULE 1 : IF a IS x THEN o;",
            "RULE 1 : IF a IS and THEN o IS p;",
            "RULE 1 : IF (a IS x THEN o IS p;",
            "RULE 1 : IF a IS x THEN o IS p WITH 0.5.;",
            "RULE 1 := IF a IS x THEN o IS p;",
        ] {
            let r = trace(src);
            assert!(r.is_err(), "{src:?} gave {r:?}");
        }
        let deep = format!(
            "RULE 1 : IF {}a IS x{} THEN o IS p;",
            "(".repeat(300),
            ")".repeat(300)
        );
        assert_eq!(trace(&deep), Err(GiveUp));
        let long = format!(
            "RULE 1 : IF {} THEN o IS p;",
            vec!["a IS x"; 33].join(" AND ")
        );
        assert_eq!(trace(&long), Err(GiveUp));
    }
}
