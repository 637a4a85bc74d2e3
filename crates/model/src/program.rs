//! The compiled form of expressions and its evaluation, generic over [`Scalar`].

use std::any::Any;
use std::cell::RefCell;

use continuation::Scalar;

/// A one-argument function of the language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func1 {
    /// `sin`
    Sin,
    /// `cos`
    Cos,
    /// `tan`
    Tan,
    /// `exp`
    Exp,
    /// `ln` and `log` (both the natural logarithm)
    Ln,
    /// `sqrt`
    Sqrt,
    /// `abs`; derivative `sign(x)`, `+1` at 0
    Abs,
    /// `sinh`
    Sinh,
    /// `cosh`
    Cosh,
    /// `tanh`
    Tanh,
    /// `atan`
    Atan,
}

impl Func1 {
    /// The function called `name` (`log` is the natural logarithm, like `ln`).
    pub fn from_name(name: &str) -> Option<Func1> {
        Some(match name {
            "sin" => Func1::Sin,
            "cos" => Func1::Cos,
            "tan" => Func1::Tan,
            "exp" => Func1::Exp,
            "ln" | "log" => Func1::Ln,
            "sqrt" => Func1::Sqrt,
            "abs" => Func1::Abs,
            "sinh" => Func1::Sinh,
            "cosh" => Func1::Cosh,
            "tanh" => Func1::Tanh,
            "atan" => Func1::Atan,
            _ => return None,
        })
    }

    /// Applies the function (with derivatives when `S` is a dual number).
    #[inline(always)]
    pub fn apply<S: Scalar>(self, x: S) -> S {
        match self {
            Func1::Sin => x.sin(),
            Func1::Cos => x.cos(),
            Func1::Tan => x.tan(),
            Func1::Exp => x.exp(),
            Func1::Ln => x.ln(),
            Func1::Sqrt => x.sqrt(),
            Func1::Abs => {
                if x.re() < 0.0 {
                    -x
                } else {
                    x
                }
            }
            Func1::Sinh => x.sinh(),
            Func1::Cosh => x.cosh(),
            Func1::Tanh => x.tanh(),
            Func1::Atan => x.atan(),
        }
    }
}

/// A two-argument function of the language.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Func2 {
    /// `atan2(y, x)`
    Atan2,
    /// `pow(x, y)`, the same as `x^y`
    Pow,
    /// `min(a, b)`: the smaller by value, with that argument's derivatives; `a` on a tie
    Min,
    /// `max(a, b)`: the larger by value, with that argument's derivatives; `a` on a tie
    Max,
}

impl Func2 {
    /// Applies the function (with derivatives when `S` is a dual number).
    #[inline(always)]
    pub fn apply<S: Scalar>(self, a: S, b: S) -> S {
        match self {
            Func2::Atan2 => a.atan2(b),
            Func2::Pow => a.powd(b),
            Func2::Min => {
                if b.re() < a.re() {
                    b
                } else {
                    a
                }
            }
            Func2::Max => {
                if b.re() > a.re() {
                    b
                } else {
                    a
                }
            }
        }
    }
}

/// `x^y` for constants, the same way the compiled code computes it: an integer exponent
/// (|y| <= 64) by repeated multiplication, any other by `powf`.
pub(crate) fn pow_f64(x: f64, y: f64) -> f64 {
    if y.fract() == 0.0 && y.abs() <= 64.0 {
        x.powi(y as i32)
    } else {
        x.powf(y)
    }
}

/// One instruction: reads earlier registers, writes the next one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// `a + b`
    Add(u32, u32),
    /// `a - b`
    Sub(u32, u32),
    /// `a * b`
    Mul(u32, u32),
    /// `a / b`
    Div(u32, u32),
    /// `-a`
    Neg(u32),
    /// `a^n` for an integer constant `n`
    PowI(u32, i32),
    /// `a^y` for a non-integer constant `y`
    PowF(u32, f64),
    /// `a^b` for a non-constant exponent: `exp(b ln a)`
    PowD(u32, u32),
    /// A one-argument function.
    F1(Func1, u32),
    /// A two-argument function.
    F2(Func2, u32, u32),
}

/// Compiled expressions in register form: registers `0..inputs` are the inputs (state,
/// then parameters, then the time of a forced system), then the constants, then one register per instruction. Evaluation
/// allocates nothing: the registers live in a stack array (or, for programs with more than
/// 256 registers, in a reused thread-local buffer).
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    inputs: usize,
    constants: Vec<f64>,
    ops: Vec<Op>,
    outputs: Vec<u32>,
}

thread_local! {
    /// Register buffers for large programs, one per scalar type.
    static LARGE: RefCell<Vec<Box<dyn Any>>> = const { RefCell::new(Vec::new()) };
}

impl Program {
    pub(crate) fn new(inputs: usize, constants: Vec<f64>, ops: Vec<Op>, outputs: Vec<u32>) -> Self {
        Program {
            inputs,
            constants,
            ops,
            outputs,
        }
    }

    /// Number of inputs (state variables plus parameters, plus the time when forced).
    pub fn inputs(&self) -> usize {
        self.inputs
    }

    /// Number of outputs (one per compiled expression).
    pub fn outputs(&self) -> usize {
        self.outputs.len()
    }

    /// The instructions, in execution order.
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    /// The constants, in register order after the inputs.
    pub fn constants(&self) -> &[f64] {
        &self.constants
    }

    /// Number of registers an evaluation uses.
    pub fn registers(&self) -> usize {
        self.inputs + self.constants.len() + self.ops.len()
    }

    /// For each output, the sorted inputs it reads (structurally: through any chain of
    /// instructions, whatever their values), the sparsity of the program's Jacobian.
    pub fn dependencies(&self) -> Vec<Vec<usize>> {
        let mut reads: Vec<Vec<usize>> = (0..self.inputs).map(|i| vec![i]).collect();
        reads.extend(std::iter::repeat_n(Vec::new(), self.constants.len()));
        for op in &self.ops {
            let operands: (u32, Option<u32>) = match *op {
                Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => (a, Some(b)),
                Op::PowD(a, b) | Op::F2(_, a, b) => (a, Some(b)),
                Op::Neg(a) | Op::PowI(a, _) | Op::PowF(a, _) | Op::F1(_, a) => (a, None),
            };
            let mut merged = reads[operands.0 as usize].clone();
            if let Some(b) = operands.1 {
                merged.extend_from_slice(&reads[b as usize]);
                merged.sort_unstable();
                merged.dedup();
            }
            reads.push(merged);
        }
        self.outputs
            .iter()
            .map(|&r| reads[r as usize].clone())
            .collect()
    }

    /// Evaluates every output at inputs `x` followed by `p` (state, then parameters) into
    /// `out`. Missing inputs count as 0; extra inputs and outputs beyond `out` are ignored.
    #[inline]
    pub fn eval<S: Scalar>(&self, x: &[S], p: &[S], out: &mut [S]) {
        self.eval_inputs(x, p, &[], out);
    }

    /// Evaluates every output of a program of a forced system, whose inputs are the
    /// state, the parameters and then the time `t`, into `out` (as [`eval`](Self::eval);
    /// `t` is ignored by a program without that input).
    #[inline]
    pub fn eval_at<S: Scalar>(&self, x: &[S], p: &[S], t: S, out: &mut [S]) {
        self.eval_inputs(x, p, &[t], out);
    }

    #[inline(always)]
    fn eval_inputs<S: Scalar>(&self, x: &[S], p: &[S], tail: &[S], out: &mut [S]) {
        let n = self.registers();
        let zero = S::from(0.0);
        let inputs = (x, p, tail);
        // Fixed-size tiers keep the zeroing of the stack array close to the size needed.
        if n <= 16 {
            self.exec(&mut [zero; 16][..n], inputs, out);
        } else if n <= 32 {
            self.exec(&mut [zero; 32][..n], inputs, out);
        } else if n <= 64 {
            self.exec(&mut [zero; 64][..n], inputs, out);
        } else if n <= 256 {
            self.exec(&mut [zero; 256][..n], inputs, out);
        } else {
            self.eval_large(inputs, out);
        }
    }

    fn eval_large<S: Scalar>(&self, inputs: (&[S], &[S], &[S]), out: &mut [S]) {
        let n = self.registers();
        let done = LARGE.with(|cell| {
            let Ok(mut buffers) = cell.try_borrow_mut() else {
                return false;
            };
            let index = match buffers.iter().position(|b| b.is::<Vec<S>>()) {
                Some(i) => i,
                None => {
                    buffers.push(Box::new(Vec::<S>::new()));
                    buffers.len() - 1
                }
            };
            if let Some(regs) = buffers[index].downcast_mut::<Vec<S>>() {
                regs.resize(n, S::from(0.0));
                self.exec(regs, inputs, out);
                return true;
            }
            false
        });
        if !done {
            self.exec(&mut vec![S::from(0.0); n], inputs, out);
        }
    }

    #[inline(always)]
    fn exec<S: Scalar>(&self, r: &mut [S], (x, p, tail): (&[S], &[S], &[S]), out: &mut [S]) {
        let nx = x.len().min(self.inputs);
        for (dst, src) in r[..nx].iter_mut().zip(x) {
            *dst = *src;
        }
        let np = p.len().min(self.inputs - nx);
        for (dst, src) in r[nx..nx + np].iter_mut().zip(p) {
            *dst = *src;
        }
        for (dst, src) in r[nx + np..self.inputs].iter_mut().zip(tail) {
            *dst = *src;
        }
        let base = self.inputs + self.constants.len();
        for (dst, c) in r[self.inputs..base].iter_mut().zip(&self.constants) {
            *dst = S::from(*c);
        }
        for (k, op) in self.ops.iter().enumerate() {
            let v = match *op {
                Op::Add(a, b) => r[a as usize] + r[b as usize],
                Op::Sub(a, b) => r[a as usize] - r[b as usize],
                Op::Mul(a, b) => r[a as usize] * r[b as usize],
                Op::Div(a, b) => r[a as usize] / r[b as usize],
                Op::Neg(a) => -r[a as usize],
                Op::PowI(a, n) => r[a as usize].powi(n),
                Op::PowF(a, y) => r[a as usize].powf(y),
                Op::PowD(a, b) => r[a as usize].powd(r[b as usize]),
                Op::F1(f, a) => f.apply(r[a as usize]),
                Op::F2(f, a, b) => f.apply(r[a as usize], r[b as usize]),
            };
            r[base + k] = v;
        }
        for (o, &reg) in out.iter_mut().zip(&self.outputs) {
            *o = r[reg as usize];
        }
    }
}
