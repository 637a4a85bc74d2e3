//! Parsing expressions straight into a shared instruction list.
//!
//! The recursive-descent parser emits nodes into a [`Builder`] as it goes (there is no
//! syntax tree): identical sub-expressions are stored once (hash-consing, so common
//! sub-expressions of all equations of a model are computed once) and operations on
//! constants are folded. The result is a [`Program`] in register form: inputs (state, then
//! parameters), then constants, then one register per instruction, each instruction
//! reading earlier registers only.

use std::collections::HashMap;
use std::fmt;

use crate::indexed::{element_name, select, Scope, Slot, MAX_INTEGER};
use crate::lexer::{lex, Tok, Token};
use crate::program::{Func1, Func2, Op, Program};

/// Deepest nesting of parentheses, unary operators and powers accepted (keeps the parser's
/// recursion bounded on any input).
pub const MAX_DEPTH: usize = 200;

/// An error in one expression: a byte offset into its text and a message.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExprError {
    /// Byte offset of the offending token in the expression text.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
    /// Whether the error is an unknown name (rather than bad syntax).
    pub unknown_name: bool,
    /// The `[boundary]` entry (counted from 0 in file order) whose value holds the error,
    /// when it lies there rather than in the expression that referred to it; `offset` is
    /// then an offset into that value.
    pub boundary: Option<usize>,
}

impl ExprError {
    pub(crate) fn new(offset: usize, message: String) -> Self {
        ExprError {
            offset,
            message,
            unknown_name: false,
            boundary: None,
        }
    }
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{} (at byte {})", self.message, self.offset)
    }
}

impl std::error::Error for ExprError {}

/// Line and column (both from 1; the column counts characters) of byte `offset` in `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let mut cut = offset;
    while !text.is_char_boundary(cut) {
        cut -= 1;
    }
    let before = &text[..cut];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The functions of the language with their number of arguments.
pub const FUNCTIONS: [(&str, usize); 16] = [
    ("sin", 1),
    ("cos", 1),
    ("tan", 1),
    ("exp", 1),
    ("ln", 1),
    ("log", 1),
    ("sqrt", 1),
    ("abs", 1),
    ("sinh", 1),
    ("cosh", 1),
    ("tanh", 1),
    ("atan", 1),
    ("atan2", 2),
    ("pow", 2),
    ("min", 2),
    ("max", 2),
];

/// The constants of the language.
pub const CONSTANTS: [(&str, f64); 2] = [("pi", std::f64::consts::PI), ("e", std::f64::consts::E)];

/// Whether `name` is a function or constant of the language (and so cannot name a
/// variable, parameter or derived quantity).
pub fn is_reserved(name: &str) -> bool {
    FUNCTIONS.iter().any(|(f, _)| *f == name) || CONSTANTS.iter().any(|(c, _)| *c == name)
}

/// Whether `name` is a valid identifier: a letter or `_`, then letters, digits or `_`.
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Key {
    Const(u64),
    Op(OpKey),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum OpKey {
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    PowI(u32, i32),
    PowF(u32, u64),
    PowD(u32, u32),
    F1(Func1, u32),
    F2(Func2, u32, u32),
}

/// A node under construction: either a constant (kept apart so that it can be folded) or
/// an instruction.
#[derive(Clone, Copy, Debug)]
enum Node {
    Input,
    Const(f64),
    Op(OpKey),
}

/// Collects the nodes of one or more expressions over the same inputs, then lays them out
/// as a [`Program`].
pub struct Builder {
    /// The inputs an expression may name, with their registers (the elements of indexed
    /// families are not named here: `u[3]` is found through the [`Scope`]).
    inputs: Vec<(String, u32)>,
    input_count: usize,
    nodes: Vec<Node>,
    memo: HashMap<Key, u32>,
    outputs: Vec<u32>,
}

impl Builder {
    /// A builder whose expressions may use the names in `inputs` (in register order:
    /// state variables, then parameters).
    pub fn new(inputs: &[String]) -> Self {
        let named = inputs
            .iter()
            .enumerate()
            .map(|(i, name)| (name.clone(), i as u32))
            .collect();
        Self::with_registers(named, inputs.len())
    }

    /// A builder over `count` input registers of which `named` can be named (the
    /// elements of indexed families are reached through a [`Scope`] instead).
    pub(crate) fn with_registers(named: Vec<(String, u32)>, count: usize) -> Self {
        Builder {
            inputs: named,
            input_count: count,
            nodes: vec![Node::Input; count],
            memo: HashMap::new(),
            outputs: Vec::new(),
        }
    }

    /// Parses `src` and appends its value as the next output.
    pub fn add(&mut self, src: &str) -> Result<(), ExprError> {
        let tokens = lex(src)?;
        self.add_tokens(&tokens, &Scope::default(), &[])
    }

    /// Parses the lexed expression `tokens`, whose names may also be the sizes, constants
    /// and families of `scope` and the integer indices `bound`, and appends its value as
    /// the next output.
    pub(crate) fn add_tokens(
        &mut self,
        tokens: &[Token],
        scope: &Scope,
        bound: &[(String, i64)],
    ) -> Result<(), ExprError> {
        let node = Parser::new(tokens, self, scope, bound).whole()?;
        self.outputs.push(node);
        Ok(())
    }

    /// The value of the lexed expression `tokens` when it is a constant (of the
    /// numbers, `scope`'s constants and the indices `bound`), `None` when it reads an
    /// input.
    pub(crate) fn evaluate(
        &mut self,
        tokens: &[Token],
        scope: &Scope,
        bound: &[(String, i64)],
    ) -> Result<Option<f64>, ExprError> {
        let node = Parser::new(tokens, self, scope, bound).whole()?;
        Ok(self.const_value(node))
    }

    /// Parses a declaration of variables from `tokens`: a name, or indexed families
    /// `u[1..n]`, `(u, v)[1..n]` (interleaved), `u[1..n, 1..m]`, whose bounds are integer
    /// expressions of `scope`'s constants. Returns the names with their offsets and the
    /// ranges (none for a plain variable).
    pub(crate) fn declaration(
        &mut self,
        tokens: &[Token],
        scope: &Scope,
    ) -> Result<Declaration, ExprError> {
        Parser::new(tokens, self, scope, &[]).declaration()
    }

    /// Parses a key of a table over variables: a name, or a family's element pattern
    /// `u[i]`, `u[1]`, `u[0, j]` (each index a fresh name, matching any value, or an
    /// integer expression of `scope`'s constants).
    pub(crate) fn key(&mut self, tokens: &[Token], scope: &Scope) -> Result<ParsedKey, ExprError> {
        Parser::new(tokens, self, scope, &[]).key()
    }

    fn constant(&mut self, v: f64) -> u32 {
        // -0.0 and 0.0 are different constants (1/-0 = -inf), so key on the bits.
        let key = Key::Const(v.to_bits());
        if let Some(&id) = self.memo.get(&key) {
            return id;
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node::Const(v));
        self.memo.insert(key, id);
        id
    }

    fn const_value(&self, id: u32) -> Option<f64> {
        match self.nodes[id as usize] {
            Node::Const(v) => Some(v),
            _ => None,
        }
    }

    fn op(&mut self, key: OpKey) -> u32 {
        if let Some(&id) = self.memo.get(&Key::Op(key)) {
            return id;
        }
        let id = self.nodes.len() as u32;
        self.nodes.push(Node::Op(key));
        self.memo.insert(Key::Op(key), id);
        id
    }

    fn neg(&mut self, a: u32) -> u32 {
        match self.const_value(a) {
            Some(v) => self.constant(-v),
            None => self.op(OpKey::Neg(a)),
        }
    }

    fn binary(&mut self, kind: u8, a: u32, b: u32) -> u32 {
        if let (Some(x), Some(y)) = (self.const_value(a), self.const_value(b)) {
            let v = match kind {
                b'+' => x + y,
                b'-' => x - y,
                b'*' => x * y,
                _ => x / y,
            };
            return self.constant(v);
        }
        self.op(match kind {
            b'+' => OpKey::Add(a, b),
            b'-' => OpKey::Sub(a, b),
            b'*' => OpKey::Mul(a, b),
            _ => OpKey::Div(a, b),
        })
    }

    fn pow(&mut self, a: u32, b: u32) -> u32 {
        match (self.const_value(a), self.const_value(b)) {
            (Some(x), Some(y)) => self.constant(crate::program::pow_f64(x, y)),
            (_, Some(y)) if y.fract() == 0.0 && y.abs() <= 64.0 => {
                self.op(OpKey::PowI(a, y as i32))
            }
            (_, Some(y)) => self.op(OpKey::PowF(a, y.to_bits())),
            _ => self.op(OpKey::PowD(a, b)),
        }
    }

    fn call1(&mut self, f: Func1, a: u32) -> u32 {
        match self.const_value(a) {
            Some(x) => self.constant(f.apply(x)),
            None => self.op(OpKey::F1(f, a)),
        }
    }

    fn call2(&mut self, f: Func2, a: u32, b: u32) -> u32 {
        if f == Func2::Pow {
            return self.pow(a, b);
        }
        match (self.const_value(a), self.const_value(b)) {
            (Some(x), Some(y)) => self.constant(f.apply(x, y)),
            _ => self.op(OpKey::F2(f, a, b)),
        }
    }

    /// Lays out the registers: inputs, constants used by instructions or outputs, then the
    /// instructions needed by the outputs, in dependency order.
    pub fn finish(self) -> Program {
        let n_in = self.input_count;
        // Mark what the outputs need (nodes only point to earlier nodes, so one reverse
        // sweep finds everything).
        let mut needed = vec![false; self.nodes.len()];
        for &o in &self.outputs {
            needed[o as usize] = true;
        }
        for id in (0..self.nodes.len()).rev() {
            if !needed[id] {
                continue;
            }
            if let Node::Op(key) = self.nodes[id] {
                for arg in operands(key) {
                    needed[arg as usize] = true;
                }
            }
        }
        let mut map = vec![u32::MAX; self.nodes.len()];
        for (i, slot) in map.iter_mut().enumerate().take(n_in) {
            *slot = i as u32;
        }
        let mut constants = Vec::new();
        for (id, node) in self.nodes.iter().enumerate() {
            if let (Node::Const(v), true) = (node, needed[id]) {
                map[id] = (n_in + constants.len()) as u32;
                constants.push(*v);
            }
        }
        let base = n_in + constants.len();
        let mut ops = Vec::new();
        for (id, node) in self.nodes.iter().enumerate() {
            if let (Node::Op(key), true) = (node, needed[id]) {
                map[id] = (base + ops.len()) as u32;
                let m = |r: u32| map[r as usize];
                ops.push(match *key {
                    OpKey::Add(a, b) => Op::Add(m(a), m(b)),
                    OpKey::Sub(a, b) => Op::Sub(m(a), m(b)),
                    OpKey::Mul(a, b) => Op::Mul(m(a), m(b)),
                    OpKey::Div(a, b) => Op::Div(m(a), m(b)),
                    OpKey::Neg(a) => Op::Neg(m(a)),
                    OpKey::PowI(a, n) => Op::PowI(m(a), n),
                    OpKey::PowF(a, y) => Op::PowF(m(a), f64::from_bits(y)),
                    OpKey::PowD(a, b) => Op::PowD(m(a), m(b)),
                    OpKey::F1(f, a) => Op::F1(f, m(a)),
                    OpKey::F2(f, a, b) => Op::F2(f, m(a), m(b)),
                });
            }
        }
        let outputs = self.outputs.iter().map(|&o| map[o as usize]).collect();
        Program::new(n_in, constants, ops, outputs)
    }
}

fn operands(key: OpKey) -> Vec<u32> {
    match key {
        OpKey::Add(a, b)
        | OpKey::Sub(a, b)
        | OpKey::Mul(a, b)
        | OpKey::Div(a, b)
        | OpKey::PowD(a, b)
        | OpKey::F2(_, a, b) => vec![a, b],
        OpKey::Neg(a) | OpKey::PowI(a, _) | OpKey::PowF(a, _) | OpKey::F1(_, a) => vec![a],
    }
}

/// A parsed declaration of variables: the names (one, or the interleaved families of a
/// group) with their byte offsets, and the inclusive ranges of an indexed declaration
/// with the offset of each.
pub(crate) struct Declaration {
    pub names: Vec<(String, usize)>,
    pub ranges: Option<Vec<(i64, i64, usize)>>,
}

/// A parsed key of a table over variables: the name, its byte offset, and the indices of
/// an element pattern (with the offset of each).
pub(crate) struct ParsedKey {
    pub name: String,
    pub at: usize,
    pub slots: Option<Vec<(Slot, usize)>>,
}

struct Parser<'a> {
    tokens: &'a [Token],
    pos: usize,
    builder: &'a mut Builder,
    scope: &'a Scope,
    bound: &'a [(String, i64)],
    /// Inside the value of this boundary rule, where out-of-range elements are refused.
    in_boundary: Option<usize>,
}

impl<'a> Parser<'a> {
    fn new(
        tokens: &'a [Token],
        builder: &'a mut Builder,
        scope: &'a Scope,
        bound: &'a [(String, i64)],
    ) -> Self {
        Parser {
            tokens,
            pos: 0,
            builder,
            scope,
            bound,
            in_boundary: None,
        }
    }

    /// A whole expression: `expr` and then the end.
    fn whole(&mut self) -> Result<u32, ExprError> {
        let node = self.expr(0)?;
        self.end()?;
        Ok(node)
    }

    fn end(&self) -> Result<(), ExprError> {
        let next = self.peek();
        if next.tok == Tok::End {
            return Ok(());
        }
        let msg = match &next.tok {
            Tok::RParen => "unmatched ')'".to_string(),
            Tok::Num(_) | Tok::Name(_) | Tok::LParen => format!(
                "expected an operator before {} (write '*' for products)",
                next.tok.describe()
            ),
            t => format!("unexpected {}", t.describe()),
        };
        Err(ExprError::new(next.at, msg))
    }

    /// An integer expression (of numbers, constants and bound indices) at `at`.
    fn integer(&mut self, what: &str, depth: usize) -> Result<i64, ExprError> {
        let at = self.peek().at;
        let node = self.expr(depth + 1)?;
        let Some(v) = self.builder.const_value(node) else {
            return Err(ExprError::new(
                at,
                format!(
                    "{what} must be an integer expression of numbers, sizes, constants and indices; this one reads a variable or parameter"
                ),
            ));
        };
        if v.fract() != 0.0 || v.abs() > MAX_INTEGER {
            return Err(ExprError::new(
                at,
                format!("{what} is {v}, which is not an integer (or too large)"),
            ));
        }
        Ok(v as i64)
    }

    fn expect(&mut self, tok: Tok, what: &str) -> Result<(), ExprError> {
        let next = self.peek().clone();
        if next.tok != tok {
            return Err(ExprError::new(
                next.at,
                format!("expected {what}, found {}", next.tok.describe()),
            ));
        }
        self.bump();
        Ok(())
    }

    fn identifier(&mut self, what: &str) -> Result<(String, usize), ExprError> {
        let token = self.bump();
        match token.tok {
            Tok::Name(name) => Ok((name, token.at)),
            other => Err(ExprError::new(
                token.at,
                format!("expected {what}, found {}", other.describe()),
            )),
        }
    }

    /// declaration := name ['[' range {',' range} ']'] | '(' name {',' name} ')' '[' ... ']'
    /// range := integer '..' integer
    fn declaration(&mut self) -> Result<Declaration, ExprError> {
        let group = self.peek().tok == Tok::LParen;
        let names = if group {
            self.bump();
            let names = self.comma_list(|p| p.identifier("a variable name"))?;
            self.expect(Tok::RParen, "',' or ')' after the names of a group")?;
            names
        } else {
            vec![self.identifier("a variable name")?]
        };
        if self.peek().tok != Tok::LBracket {
            if group {
                return Err(ExprError::new(
                    self.peek().at,
                    "a group of variables needs its ranges: (u, v)[1..n]".into(),
                ));
            }
            self.end()?;
            return Ok(Declaration {
                names,
                ranges: None,
            });
        }
        self.bump();
        let ranges = self.comma_list(|p| {
            let at = p.peek().at;
            let lo = p.integer("the lower bound of a range", 0)?;
            p.expect(Tok::DotDot, "'..' between the bounds of a range (1..n)")?;
            let hi = p.integer("the upper bound of a range", 0)?;
            Ok((lo, hi, at))
        })?;
        self.expect(Tok::RBracket, "',' or ']' after a range")?;
        self.end()?;
        Ok(Declaration {
            names,
            ranges: Some(ranges),
        })
    }

    /// `item {',' item}`: the items of a comma-separated list, each parsed by `item`.
    fn comma_list<T>(
        &mut self,
        mut item: impl FnMut(&mut Self) -> Result<T, ExprError>,
    ) -> Result<Vec<T>, ExprError> {
        let mut items = vec![item(self)?];
        while self.peek().tok == Tok::Comma {
            self.bump();
            items.push(item(self)?);
        }
        Ok(items)
    }

    /// key := name ['[' slot {',' slot} ']']; slot := fresh name | integer
    fn key(&mut self) -> Result<ParsedKey, ExprError> {
        let (name, at) = self.identifier("a variable name")?;
        if self.peek().tok != Tok::LBracket {
            self.end()?;
            return Ok(ParsedKey {
                name,
                at,
                slots: None,
            });
        }
        self.bump();
        let slots = self.comma_list(|p| {
            let token = p.peek().clone();
            let next = p.tokens.get(p.pos + 1).map(|t| &t.tok);
            let fresh = match &token.tok {
                Tok::Name(n) if matches!(next, Some(Tok::Comma | Tok::RBracket)) => {
                    (!p.scope.constants.iter().any(|(c, _)| c == n)).then(|| n.clone())
                }
                _ => None,
            };
            Ok(match fresh {
                Some(n) => {
                    p.bump();
                    (Slot::Any(n), token.at)
                }
                None => (Slot::Fixed(p.integer("an index", 0)?), token.at),
            })
        })?;
        self.expect(Tok::RBracket, "',' or ']' after an index")?;
        self.end()?;
        Ok(ParsedKey {
            name,
            at,
            slots: Some(slots),
        })
    }

    /// The element `family[...]` whose name is at `at` (the '[' is next): its register,
    /// or the value its boundary rule gives it outside the family's ranges.
    fn element(&mut self, family: usize, at: usize, depth: usize) -> Result<u32, ExprError> {
        let scope = self.scope;
        let f = &scope.families[family];
        self.bump();
        let index = self.comma_list(|p| p.integer("an index", depth))?;
        self.expect(Tok::RBracket, "',' or ']' after an index")?;
        if index.len() != f.ranges.len() {
            let plural = if f.ranges.len() == 1 { "" } else { "es" };
            return Err(ExprError::new(
                at,
                format!(
                    "'{}' has {} index{plural} ({}), found {}",
                    f.name,
                    f.ranges.len(),
                    f.describe(),
                    index.len()
                ),
            ));
        }
        if let Some(register) = f.register(&index) {
            return Ok(register as u32);
        }
        let element = element_name(&f.name, &index);
        if let Some(rule) = self.in_boundary {
            return Err(ExprError::new(
                at,
                format!(
                    "{element} is outside {}: the value of [boundary] \"{}\" may use only elements inside the ranges",
                    f.describe(),
                    scope.boundary[rule].text
                ),
            ));
        }
        let rule = match select(scope.boundary.iter().map(|r| &r.key), family, &index) {
            Ok(Some(rule)) => rule,
            Ok(None) => {
                return Err(ExprError::new(
                    at,
                    format!(
                        "{element} is outside {} (index {}) and no [boundary] entry gives its value",
                        f.describe(),
                        index
                            .iter()
                            .map(i64::to_string)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ))
            }
            Err((a, b)) => {
                return Err(ExprError::new(
                    at,
                    format!(
                        "{element} matches both [boundary] \"{}\" and \"{}\" (as many fixed indices); give it an entry of its own",
                        scope.boundary[a].text, scope.boundary[b].text
                    ),
                ))
            }
        };
        let bound = scope.boundary[rule].key.bindings(&index);
        let mut inner = Parser::new(&scope.boundary[rule].tokens, self.builder, scope, &bound);
        inner.in_boundary = Some(rule);
        inner.whole().map_err(|mut e| {
            e.boundary.get_or_insert(rule);
            e
        })
    }

    fn peek(&self) -> &Token {
        &self.tokens[self.pos]
    }

    fn bump(&mut self) -> Token {
        let t = self.tokens[self.pos].clone();
        self.bump_index();
        t
    }

    fn bump_index(&mut self) {
        if self.pos + 1 < self.tokens.len() {
            self.pos += 1;
        }
    }

    fn check_depth(&self, depth: usize) -> Result<(), ExprError> {
        if depth > MAX_DEPTH {
            return Err(ExprError::new(
                self.peek().at,
                format!("expression nested more than {MAX_DEPTH} levels deep"),
            ));
        }
        Ok(())
    }

    /// expr := term (('+' | '-') term)*
    fn expr(&mut self, depth: usize) -> Result<u32, ExprError> {
        self.check_depth(depth)?;
        let mut acc = self.term(depth)?;
        loop {
            let kind = match self.peek().tok {
                Tok::Plus => b'+',
                Tok::Minus => b'-',
                _ => return Ok(acc),
            };
            self.bump();
            let rhs = self.term(depth)?;
            acc = self.builder.binary(kind, acc, rhs);
        }
    }

    /// term := unary (('*' | '/') unary)*
    fn term(&mut self, depth: usize) -> Result<u32, ExprError> {
        let mut acc = self.unary(depth)?;
        loop {
            let kind = match self.peek().tok {
                Tok::Star => b'*',
                Tok::Slash => b'/',
                _ => return Ok(acc),
            };
            self.bump();
            let rhs = self.unary(depth)?;
            acc = self.builder.binary(kind, acc, rhs);
        }
    }

    /// unary := ('-' | '+') unary | power
    fn unary(&mut self, depth: usize) -> Result<u32, ExprError> {
        self.check_depth(depth)?;
        match self.peek().tok {
            Tok::Minus => {
                self.bump();
                let a = self.unary(depth + 1)?;
                Ok(self.builder.neg(a))
            }
            Tok::Plus => {
                self.bump();
                self.unary(depth + 1)
            }
            _ => self.power(depth),
        }
    }

    /// power := primary ('^' unary)?   (right-associative; `-x^2` is `-(x^2)`)
    fn power(&mut self, depth: usize) -> Result<u32, ExprError> {
        let base = self.primary(depth)?;
        if self.peek().tok == Tok::Caret {
            self.bump();
            let exponent = self.unary(depth + 1)?;
            return Ok(self.builder.pow(base, exponent));
        }
        Ok(base)
    }

    /// primary := number | name | function '(' args ')' | '(' expr ')'
    fn primary(&mut self, depth: usize) -> Result<u32, ExprError> {
        // The token borrowed from the slice, not cloned: a name is read once per row of
        // an indexed equation.
        let tokens = self.tokens;
        let token = &tokens[self.pos];
        self.bump_index();
        match &token.tok {
            Tok::Num(v) => Ok(self.builder.constant(*v)),
            Tok::LParen => {
                let inner = self.expr(depth + 1)?;
                let close = self.peek().clone();
                if close.tok != Tok::RParen {
                    return Err(ExprError::new(
                        close.at,
                        format!(
                            "expected ')' to close the '(' at byte {}, found {}",
                            token.at,
                            close.tok.describe()
                        ),
                    ));
                }
                self.bump();
                Ok(inner)
            }
            Tok::Name(name) => self.name(name, token.at, depth),
            other => Err(ExprError::new(
                token.at,
                format!(
                    "expected a number, a name or '(', found {}",
                    other.describe()
                ),
            )),
        }
    }

    fn name(&mut self, name: &str, at: usize, depth: usize) -> Result<u32, ExprError> {
        let called = self.peek().tok == Tok::LParen;
        if let Some(&(_, arity)) = FUNCTIONS.iter().find(|(f, _)| *f == name) {
            if !called {
                return Err(ExprError::new(
                    at,
                    format!("'{name}' is a function: write {name}(...)"),
                ));
            }
            self.bump();
            let mut args = Vec::new();
            if self.peek().tok != Tok::RParen {
                loop {
                    args.push(self.expr(depth + 1)?);
                    if self.peek().tok == Tok::Comma {
                        self.bump();
                        continue;
                    }
                    break;
                }
            }
            let close = self.peek().clone();
            if close.tok != Tok::RParen {
                return Err(ExprError::new(
                    close.at,
                    format!(
                        "expected ',' or ')' in the arguments of '{name}', found {}",
                        close.tok.describe()
                    ),
                ));
            }
            self.bump();
            if args.len() != arity {
                let plural = if arity == 1 { "" } else { "s" };
                return Err(ExprError::new(
                    at,
                    format!(
                        "'{name}' takes {arity} argument{plural}, found {}",
                        args.len()
                    ),
                ));
            }
            let b = &mut self.builder;
            return Ok(match name {
                "atan2" => b.call2(Func2::Atan2, args[0], args[1]),
                "pow" => b.call2(Func2::Pow, args[0], args[1]),
                "min" => b.call2(Func2::Min, args[0], args[1]),
                "max" => b.call2(Func2::Max, args[0], args[1]),
                _ => {
                    let f = Func1::from_name(name).unwrap_or(Func1::Abs);
                    b.call1(f, args[0])
                }
            });
        }
        if called {
            return Err(ExprError::new(
                at,
                format!("'{name}' is not a function (write '*' for products)"),
            ));
        }
        if let Some(&(_, v)) = CONSTANTS.iter().find(|(c, _)| *c == name) {
            return Ok(self.builder.constant(v));
        }
        if let Some(&(_, v)) = self.bound.iter().find(|(n, _)| n == name) {
            return Ok(self.builder.constant(v as f64));
        }
        if let Some(&(_, v)) = self.scope.constants.iter().find(|(n, _)| n == name) {
            return Ok(self.builder.constant(v));
        }
        if let Some(&(_, register)) = self.builder.inputs.iter().find(|(n, _)| n == name) {
            return Ok(register);
        }
        if let Some(family) = self.scope.families.iter().position(|f| f.name == name) {
            if self.peek().tok == Tok::LBracket {
                return self.element(family, at, depth);
            }
            return Err(ExprError::new(
                at,
                format!(
                    "'{name}' is an indexed variable ({}): write one element, {name}[...]",
                    self.scope.families[family].describe()
                ),
            ));
        }
        let mut known: Vec<String> = self.builder.inputs.iter().map(|(n, _)| n.clone()).collect();
        known.extend(
            self.scope
                .families
                .iter()
                .map(|f| format!("{}[...]", f.name)),
        );
        known.extend(self.bound.iter().map(|(n, _)| n.clone()));
        known.extend(self.scope.constants.iter().map(|(n, _)| n.clone()));
        let known = if known.is_empty() {
            "none".to_string()
        } else {
            known.join(", ")
        };
        Err(ExprError {
            offset: at,
            message: format!("unknown name '{name}'; known names: {known}, pi, e"),
            unknown_name: true,
            boundary: None,
        })
    }
}

/// Compiles expressions over the named inputs into one program (one output per
/// expression). On error, gives the index of the failing expression.
pub fn compile(sources: &[&str], inputs: &[String]) -> Result<Program, (usize, ExprError)> {
    let mut builder = Builder::new(inputs);
    for (i, src) in sources.iter().enumerate() {
        builder.add(src).map_err(|e| (i, e))?;
    }
    Ok(builder.finish())
}
