//! Evaluation: [`Evaluator`] holds the scratch memory and NC state for one engine.

use crate::defuzzify::{defuzzify, defuzzify_direct, Act, OutputView, Scratch};
use crate::engine::{
    Antecedent, CExpr, CRule, Engine, Flat, FlatConcl, FlatRule, Fold, Grid, GridCell, InputId,
    Lit, OutputId, TermId, Weight, MAX_GRID_DIMS, NO_RULE, NO_TERM,
};
use crate::error::Error;
use crate::hedge::Hedge;
use crate::norm::{SNorm, TNorm};
use crate::term::Mf;
use crate::variable::Defuzzifier;

/// Evaluates an [`Engine`]. Holds all scratch memory, so [`Evaluator::evaluate`]
/// allocates nothing, and the previous outputs that `DEFAULT := NC` keeps.
///
/// After an evaluation the degrees of every input term, every rule and every output
/// term can be read back ("which rules fired").
///
/// # No rule active
/// An output whose accumulated set has zero area (integrating defuzzifiers), zero
/// supremum (maximum defuzzifiers) or zero total weight (weighted ones) gets, in order of
/// preference: the previous output of this evaluator if `hold_previous` is set and one was
/// computed; the `default`; NaN.
#[derive(Debug)]
pub struct Evaluator {
    engine: Engine,
    inputs: Vec<f64>,
    in_terms: Vec<Mf>,
    out_terms: Vec<Mf>,
    in_deg: Vec<f64>,
    rule_deg: Vec<f64>,
    acts: Vec<Vec<Act>>,
    out_deg: Vec<f64>,
    /// NSUM outputs with [`COutput::spikes`]: the plain sums behind `out_deg`.
    ///
    /// [`COutput::spikes`]: crate::engine::COutput::spikes
    raw: Vec<f64>,
    verts: Vec<Vec<(f64, f64)>>,
    scratch: Scratch,
    outputs: Vec<f64>,
    has_prev: Vec<bool>,
    /// Per input, the slot of its last value (whose terms are the non-zero ones).
    slots: Vec<usize>,
    /// Per block, the rules a rule table wrote last time (the only non-zero degrees).
    touched: Vec<Vec<u32>>,
    /// Per input, its non-zero terms `(local term, degree)` after fuzzification, at
    /// `term_start..` of the input (in `active_len` entries).
    active: Vec<(u32, f64)>,
    active_len: Vec<usize>,
    /// Some block is a rule table (only those read `active`).
    tables: bool,
    /// The engine has the shape [`Evaluator::evaluate_many`] runs without the per-row
    /// bookkeeping.
    batch: Option<Batch>,
}

/// Most non-zero terms per input [`Batch`] keeps on the stack (bounded by the slot sizes).
const BATCH_TERMS: usize = 16;

/// An engine of a controller's shape: one enabled block, a rule table over two inputs
/// fuzzified through slot tables whose rules fold straight into the term degrees of the
/// one output, defuzzified from those degrees over precomputed cells. `evaluate_many`
/// evaluates every row but the last from stack-held term lists, leaving the evaluator's
/// readable state (degrees, fired rules) to the full evaluation of the last row.
#[derive(Debug, Clone, Copy)]
struct Batch {
    block: usize,
    /// The output's defuzzification interval.
    span: (f64, f64),
}

impl Batch {
    fn plan(e: &crate::engine::Inner) -> Option<Batch> {
        if !e.bindings.is_empty() || e.lists || !e.spike_outs.is_empty() || e.outputs.len() != 1 {
            return None;
        }
        let o = &e.outputs[0];
        let span = o.span?;
        // The interval is fixed: an empty one would always give "no rule active".
        let empty = span.0 >= span.1 || span.0.is_nan() || span.1.is_nan();
        if !o.enabled || !o.direct || o.spikes.is_some() || o.cells.is_none() || empty {
            return None;
        }
        let mut enabled = e.blocks.iter().enumerate().filter(|(_, b)| b.enabled);
        let (block, b) = enabled.next()?;
        if enabled.next().is_some() || b.flat.is_none() {
            return None;
        }
        let g = b.grid.as_ref()?;
        if g.dims.len() != 2
            || g.cells
                .iter()
                .any(|c| c.rule != NO_RULE && c.gterm == NO_TERM)
        {
            return None;
        }
        for d in g.dims.iter() {
            let ci = e.inputs.get(d.input as usize)?;
            if !ci.enabled || ci.seg.as_ref()?.max_entries() > BATCH_TERMS {
                return None;
            }
        }
        Some(Batch { block, span })
    }
}

impl Evaluator {
    pub(crate) fn new(engine: Engine) -> Evaluator {
        let e = &engine.inner;
        let out_terms = e.out_terms.clone();
        let verts: Vec<Vec<(f64, f64)>> = out_terms
            .iter()
            .map(|m| {
                let mut v = Vec::with_capacity(m.max_vertices());
                m.write_vertices(&mut v);
                v
            })
            .collect();
        let mut scratch = Scratch::default();
        for o in &e.outputs {
            let terms = &out_terms[o.term_start..o.term_start + o.n_terms];
            let max_v = terms.iter().map(Mf::max_vertices).max().unwrap_or(0);
            let spikes = terms.iter().map(|m| m.pts.len().max(1)).sum();
            scratch.reserve(o.n_terms, max_v, o.n_conclusions, o.resolution, spikes);
            if let Some(c) = &o.cells {
                scratch.reserve_cells(c);
            }
        }
        let n_in = e.inputs.len();
        let n_out = e.outputs.len();
        Evaluator {
            active: vec![(0, 0.0); e.in_terms.len()],
            active_len: vec![0; n_in],
            tables: e.blocks.iter().any(|b| b.grid.is_some()),
            batch: Batch::plan(e),
            slots: vec![0; n_in],
            touched: e
                .blocks
                .iter()
                .map(|b| {
                    let n = if b.grid.is_some() { b.rules.len() } else { 0 };
                    Vec::with_capacity(n)
                })
                .collect(),

            inputs: vec![0.0; n_in],
            in_terms: e.in_terms.clone(),
            in_deg: vec![0.0; e.in_terms.len()],
            rule_deg: vec![0.0; e.n_rules],
            acts: e
                .outputs
                .iter()
                .map(|o| Vec::with_capacity(o.n_conclusions))
                .collect(),
            out_deg: vec![0.0; out_terms.len()],
            raw: vec![0.0; out_terms.len()],
            out_terms,
            verts,
            scratch,
            outputs: vec![f64::NAN; n_out],
            has_prev: vec![false; n_out],
            engine,
        }
    }

    /// The engine being evaluated.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// Evaluates: `inputs` in the engine's input order, results into `outputs` in output
    /// order. Allocates nothing.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if a slice has the wrong length; [`Error::NonFiniteInput`]
    /// if an enabled input is NaN or infinite (nothing is evaluated then).
    pub fn evaluate(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), Error> {
        if outputs.len() != self.outputs.len() {
            return Err(Error::LengthMismatch {
                what: "outputs",
                expected: self.outputs.len(),
                found: outputs.len(),
            });
        }
        self.load(inputs)?;
        self.run();
        copy_out(&self.outputs, outputs);
        Ok(())
    }

    /// Evaluates many rows: `inputs` row-major with one row per evaluation,
    /// `outputs` likewise. Every row's outputs are those [`Evaluator::evaluate`] gives on
    /// that row, bit for bit; NC state carries over from row to row, and afterwards the
    /// evaluator reads back (degrees, fired rules, outputs) as after evaluating the last
    /// row alone. Allocates nothing. The lengths are checked once, and for engines of a
    /// controller's shape (one rule table over two inputs, one output) every row but the
    /// last skips the bookkeeping only the read-back needs.
    ///
    /// # Errors
    /// As [`Evaluator::evaluate`]: [`Error::LengthMismatch`] (nothing evaluated), or
    /// [`Error::NonFiniteInput`] for the first row with a NaN or infinite enabled input;
    /// the rows before it have been written (and the evaluator is as after the last of
    /// them), that row and the ones after it have not.
    ///
    /// ```
    /// use fuzzy::*;
    ///
    /// let engine = EngineDef::new("p")
    ///     .input(InputVariable::new("e", -1.0, 1.0)
    ///         .term("neg", Shape::triangle(-2.0, -1.0, 1.0))
    ///         .term("pos", Shape::triangle(-1.0, 1.0, 2.0)))
    ///     .output(OutputVariable::new("u", -1.0, 1.0)
    ///         .term("down", Shape::triangle(-1.0, -0.5, 0.0))
    ///         .term("up", Shape::triangle(0.0, 0.5, 1.0)))
    ///     .rule_block(RuleBlock::new("r")
    ///         .rule(Rule::new(Expr::is("e", "neg"), "u", "up"))
    ///         .rule(Rule::new(Expr::is("e", "pos"), "u", "down")))
    ///     .build()?;
    /// let mut ev = engine.evaluator();
    /// // Three rows of one input each, three outputs: the same as three `evaluate` calls.
    /// let rows = [-0.5, 0.0, 0.7];
    /// let mut u = [0.0; 3];
    /// ev.evaluate_many(&rows, &mut u)?;
    /// for (x, y) in rows.iter().zip(u) {
    ///     let mut one = [0.0];
    ///     ev.evaluate(&[*x], &mut one)?;
    ///     assert_eq!(one[0].to_bits(), y.to_bits());
    /// }
    /// assert!(u[0] > 0.0 && u[2] < 0.0);
    ///
    /// // A NaN in row 1: row 0 is written, rows 1 and 2 are not, the error names the input.
    /// let before = u;
    /// let err = ev.evaluate_many(&[0.2, f64::NAN, 0.3], &mut u).unwrap_err();
    /// assert!(matches!(err, Error::NonFiniteInput { ref variable, .. } if variable == "e"));
    /// let mut one = [0.0];
    /// ev.evaluate(&[0.2], &mut one)?;
    /// assert_eq!(u[0].to_bits(), one[0].to_bits());
    /// assert_eq!(u[1..], before[1..]);
    /// # Ok::<(), fuzzy::Error>(())
    /// ```
    pub fn evaluate_many(&mut self, inputs: &[f64], outputs: &mut [f64]) -> Result<(), Error> {
        let (ni, no) = (self.inputs.len(), self.outputs.len());
        let rows = inputs
            .len()
            .checked_div(ni)
            .unwrap_or(outputs.len() / no.max(1));
        if inputs.len() != rows * ni {
            return Err(Error::LengthMismatch {
                what: "inputs",
                expected: rows * ni,
                found: inputs.len(),
            });
        }
        if outputs.len() != rows * no {
            return Err(Error::LengthMismatch {
                what: "outputs",
                expected: rows * no,
                found: outputs.len(),
            });
        }
        let row = |r: usize| inputs.get(r * ni..(r + 1) * ni).unwrap_or(&[]);
        // The rows before the first rejected one are evaluated, as row by row.
        let bad = (0..rows).find(|&r| self.rejects(row(r)));
        let good = bad.unwrap_or(rows);
        if let Some(last) = good.checked_sub(1) {
            if let (Some(p), 1) = (self.batch, no) {
                // The last full evaluation left its term degrees; `batch_row` starts from
                // 0 and leaves 0.
                self.out_deg.fill(0.0);
                self.batch_rows(p, &inputs[..last * ni], ni, &mut outputs[..last]);
            } else {
                for r in 0..last {
                    self.load_values(row(r));
                    self.run();
                    copy_out(&self.outputs, &mut outputs[r * no..(r + 1) * no]);
                }
            }
            self.load_values(row(last));
            self.run();
            copy_out(&self.outputs, &mut outputs[last * no..(last + 1) * no]);
        }
        match bad {
            Some(r) => self.check_values(row(r)),
            None => Ok(()),
        }
    }

    /// Whether [`Evaluator::evaluate_many`] evaluates the rows before the last without
    /// the per-row bookkeeping (the engine has a controller's shape). For tests and
    /// instruction counts; the results are the same either way.
    pub fn batches_rows(&self) -> bool {
        self.batch.is_some() && self.outputs.len() == 1
    }

    /// Checks one row of inputs as [`Evaluator::evaluate`] does, evaluating nothing: the
    /// error `evaluate` would return for it, if any (to find which row of
    /// [`Evaluator::evaluate_many`] was rejected).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] or [`Error::NonFiniteInput`], as [`Evaluator::evaluate`].
    pub fn check_inputs(&self, inputs: &[f64]) -> Result<(), Error> {
        self.check(inputs)
    }

    /// Rows of a [`Batch`] engine (finite inputs, `inputs` row-major with `ni` per row,
    /// one output per row into `outputs`): the NC state updated and nothing else that
    /// can be read back touched. The arithmetic is that of `fuzzify`, `run_grid` /
    /// `fire_cell` and `defuzzify` in the same order, so every value is the same bits.
    /// Everything that does not depend on the row is looked up once.
    fn batch_rows(&mut self, p: Batch, inputs: &[f64], ni: usize, outputs: &mut [f64]) {
        let e = &*self.engine.inner;
        let b = &e.blocks[p.block];
        // (`Batch::plan` checked the shape.)
        let Some(g) = &b.grid else {
            return;
        };
        let [d0, d1] = &g.dims[..] else {
            return;
        };
        let (i0, i1) = (d0.input as usize, d1.input as usize);
        let (c0, c1) = (&e.inputs[i0], &e.inputs[i1]);
        let (Some(s0), Some(s1), false) = (&c0.seg, &c1.seg, ni == 0) else {
            return;
        };
        let t0 = &self.in_terms[c0.term_start..c0.term_start + c0.n_terms];
        let t1 = &self.in_terms[c1.term_start..c1.term_start + c1.n_terms];
        let (st0, st1) = (d0.stride, d1.stride);
        let cells = &g.cells[..];
        let o = &e.outputs[0];
        let od = &mut self.out_deg[o.term_start..o.term_start + o.n_terms];
        let view = OutputView {
            plan: o.plan,
            defuzzifier: o.defuzzifier,
            accumulation: o.accumulation,
            lo: p.span.0,
            hi: p.span.1,
            resolution: o.resolution,
            terms: &self.out_terms[o.term_start..o.term_start + o.n_terms],
            verts: &self.verts[o.term_start..o.term_start + o.n_terms],
            cells: o.cells.as_ref(),
            blocks: &e.blocks,
        };
        let min = b.and == TNorm::Min;
        let (out, has_prev) = (&mut self.outputs[0], &mut self.has_prev[0]);
        // The non-zero terms of one input, compacted as `fuzzify` does.
        let fuzzify = |seg: &crate::term::Segments,
                       terms: &[Mf],
                       ci: &crate::engine::CInput,
                       x: f64,
                       list: &mut [(u32, f64); BATCH_TERMS]| {
            let x = clamp_input(ci, x);
            let mut n = 0;
            for en in seg.entries(seg.slot(x)) {
                let d = en.degree(terms, x);
                if let Some(a) = list.get_mut(n) {
                    *a = (en.term, d);
                }
                n += usize::from(d > 0.0);
            }
            n.min(BATCH_TERMS)
        };
        let mut l0 = [(0u32, 0.0f64); BATCH_TERMS];
        let mut l1 = [(0u32, 0.0f64); BATCH_TERMS];
        for (row, y) in inputs.chunks_exact(ni).zip(outputs.iter_mut()) {
            let (Some(&x0), Some(&x1)) = (row.get(i0), row.get(i1)) else {
                continue;
            };
            let n0 = fuzzify(s0, t0, c0, x0, &mut l0);
            let n1 = fuzzify(s1, t1, c1, x1, &mut l1);
            for &(ia, da) in &l0[..n0] {
                let r0 = ia * st0;
                for &(ib, db) in &l1[..n1] {
                    let Some(c) = cells.get((r0 + ib * st1) as usize) else {
                        continue;
                    };
                    if c.rule == NO_RULE {
                        continue;
                    }
                    let t = if min {
                        if da < db {
                            da
                        } else {
                            db
                        }
                    } else {
                        b.and.apply(da, db)
                    };
                    let w = t * c.weight * c.cweight;
                    if let Some(d) = od.get_mut((c.gterm as usize).wrapping_sub(o.term_start)) {
                        *d = if w > *d { w } else { *d };
                    }
                }
            }
            let value = defuzzify_direct(&view, od, o.direct_act, &mut self.scratch);
            // For the next row (`fire` clears them anyway).
            for d in od.iter_mut() {
                *d = 0.0;
            }
            finish(o, out, has_prev, value);
            *y = *out;
        }
    }

    /// Sets one input by name for [`Evaluator::process`].
    ///
    /// # Errors
    /// [`Error::NoSuchVariable`] for an unknown name.
    pub fn set_input(&mut self, name: &str, value: f64) -> Result<(), Error> {
        let id = self
            .engine
            .input_id(name)
            .ok_or_else(|| Error::NoSuchVariable {
                kind: "input",
                name: name.to_owned(),
            })?;
        self.inputs[id.0] = value;
        Ok(())
    }

    /// Evaluates with the inputs set by [`Evaluator::set_input`] (0 for those never set);
    /// read results with [`Evaluator::output`].
    ///
    /// # Errors
    /// [`Error::NonFiniteInput`] as for [`Evaluator::evaluate`].
    pub fn process(&mut self) -> Result<(), Error> {
        self.check(&self.inputs)?;
        self.clamp_inputs();
        self.run();
        Ok(())
    }

    /// The last value of an output, by name.
    ///
    /// # Errors
    /// [`Error::NoSuchVariable`] for an unknown name.
    pub fn output(&self, name: &str) -> Result<f64, Error> {
        let id = self
            .engine
            .output_id(name)
            .ok_or_else(|| Error::NoSuchVariable {
                kind: "output",
                name: name.to_owned(),
            })?;
        Ok(self.outputs[id.0])
    }

    /// The last outputs in index order.
    pub fn outputs(&self) -> &[f64] {
        &self.outputs
    }

    /// The inputs as used by the last evaluation (after `lock_range` clamping).
    pub fn inputs(&self) -> &[f64] {
        &self.inputs
    }

    /// Degree of a term of an input in the last evaluation (height and clamping included).
    ///
    /// # Panics
    /// If the ids are out of range (they come from this engine's lookups).
    #[track_caller]
    pub fn input_degree(&self, input: InputId, term: TermId) -> f64 {
        self.input_degrees(input)[term.0]
    }

    /// Degrees of all terms of an input, in term order.
    ///
    /// # Panics
    /// If the id is out of range.
    #[track_caller]
    pub fn input_degrees(&self, input: InputId) -> &[f64] {
        let i = &self.engine.inner.inputs[input.0];
        &self.in_deg[i.term_start..i.term_start + i.n_terms]
    }

    /// Degree of a rule in the last evaluation: its antecedent times its weight
    /// (0 for rules of disabled blocks and for skipped rules).
    ///
    /// # Panics
    /// If the indices are out of range.
    #[track_caller]
    pub fn rule_degree(&self, block: usize, rule: usize) -> f64 {
        self.rule_degrees(block)[rule]
    }

    /// Degrees of all rules of a block, in rule order.
    ///
    /// # Panics
    /// If the block index is out of range.
    #[track_caller]
    pub fn rule_degrees(&self, block: usize) -> &[f64] {
        let b = &self.engine.inner.blocks[block];
        &self.rule_deg[b.offset..b.offset + b.rules.len()]
    }

    /// The rules that fired (non-zero degree): `(block, rule, degree)`.
    pub fn fired_rules(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.engine
            .inner
            .blocks
            .iter()
            .enumerate()
            .flat_map(move |(bi, b)| {
                self.rule_deg[b.offset..b.offset + b.rules.len()]
                    .iter()
                    .enumerate()
                    .filter(|(_, &d)| d > 0.0)
                    .map(move |(ri, &d)| (bi, ri, d))
            })
    }

    /// Accumulated activation degree of every term of an output: the output's
    /// accumulation S-norm folded over the degrees of the subconclusions naming the term
    /// (NSUM folds as the bounded sum here).
    ///
    /// # Panics
    /// If the id is out of range.
    #[track_caller]
    pub fn output_term_degrees(&self, output: OutputId) -> &[f64] {
        let o = &self.engine.inner.outputs[output.0];
        &self.out_deg[o.term_start..o.term_start + o.n_terms]
    }

    /// The accumulated (implied) fuzzy set of an output after the last evaluation, at
    /// `x`: every activation of the output's terms, accumulated pointwise. NSUM is shown
    /// before its global normalisation (a constant factor). Useful for plots and as the
    /// reference the exact defuzzifiers are tested against.
    ///
    /// # Panics
    /// If the id is out of range.
    #[track_caller]
    pub fn membership(&self, output: OutputId, x: f64) -> f64 {
        let e = &*self.engine.inner;
        let o = &e.outputs[output.0];
        let terms = &self.out_terms[o.term_start..o.term_start + o.n_terms];
        if o.direct {
            // Degrees were folded per term (see `COutput::direct`).
            let deg = &self.out_deg[o.term_start..o.term_start + o.n_terms];
            return deg
                .iter()
                .zip(terms)
                .filter(|(&d, _)| d > 0.0)
                .fold(0.0, |acc, (&d, mf)| {
                    acc.max(o.direct_act.apply(d, mf.eval(x)))
                });
        }
        let sum = o.accumulation.is_sum();
        let mut acc = 0.0;
        if o.spikes.is_some() {
            // Degrees were folded per term (see `COutput::spikes`): every activation of a
            // term is one degree, at membership 1 (sums) or under MAX.
            let from = if o.accumulation == SNorm::NormalizedSum {
                &self.raw
            } else {
                &self.out_deg
            };
            let deg = &from[o.term_start..o.term_start + o.n_terms];
            for (&d, mf) in deg.iter().zip(terms) {
                if d <= 0.0 {
                    continue;
                }
                let m = mf.eval(x);
                let g = if m == 1.0 {
                    d
                } else if o.spike_clip {
                    d.min(m)
                } else {
                    d * m
                };
                acc = if sum {
                    acc + g
                } else {
                    o.accumulation.apply(acc, g)
                };
            }
        }
        for a in &self.acts[output.0] {
            let mut m = terms[a.term as usize].eval(x);
            let hedges = &e.blocks[a.block as usize].rules[a.rule as usize].conclusions
                [a.concl as usize]
                .hedges;
            if !hedges.is_empty() {
                m = Hedge::apply_all(hedges, m);
            }
            let g = a.act.apply(a.degree, m);
            acc = if sum {
                acc + g
            } else {
                o.accumulation.apply(acc, g)
            };
        }
        if o.accumulation == SNorm::BoundedSum {
            acc = acc.min(1.0);
        }
        acc
    }

    fn load(&mut self, inputs: &[f64]) -> Result<(), Error> {
        self.check(inputs)?;
        self.load_values(inputs);
        Ok(())
    }

    /// Copies and clamps a checked row of inputs.
    #[inline(always)]
    fn load_values(&mut self, inputs: &[f64]) {
        for ((ci, dst), &x) in self
            .engine
            .inner
            .inputs
            .iter()
            .zip(&mut self.inputs)
            .zip(inputs)
        {
            *dst = clamp_input(ci, x);
        }
    }

    fn check(&self, inputs: &[f64]) -> Result<(), Error> {
        let e = &self.engine.inner;
        if inputs.len() != e.inputs.len() {
            return Err(Error::LengthMismatch {
                what: "inputs",
                expected: e.inputs.len(),
                found: inputs.len(),
            });
        }
        self.check_values(inputs)
    }

    /// A row (of the right length) [`Evaluator::check_values`] rejects.
    #[inline]
    fn rejects(&self, inputs: &[f64]) -> bool {
        let e = &self.engine.inner;
        e.inputs
            .iter()
            .zip(inputs)
            .any(|(ci, &x)| ci.enabled && !x.is_finite())
    }

    /// The finiteness part of [`Evaluator::check`] (the length is right).
    #[inline]
    fn check_values(&self, inputs: &[f64]) -> Result<(), Error> {
        let e = &self.engine.inner;
        for (i, (ci, &x)) in e.inputs.iter().zip(inputs).enumerate() {
            if ci.enabled && !x.is_finite() {
                return Err(Error::NonFiniteInput {
                    variable: e.def.inputs[i].name.clone(),
                    value: x,
                });
            }
        }
        Ok(())
    }

    fn clamp_inputs(&mut self) {
        for (ci, x) in self.engine.inner.inputs.iter().zip(&mut self.inputs) {
            *x = clamp_input(ci, *x);
        }
    }

    fn run(&mut self) {
        let e = &*self.engine.inner;
        // On-line adaptation: copy bound inputs into term parameters.
        if !e.bindings.is_empty() {
            for b in &e.bindings {
                let v = self.inputs[b.input];
                let mf = if b.output {
                    &mut self.out_terms[b.term]
                } else {
                    &mut self.in_terms[b.term]
                };
                mf.set_slot(b.slot, v);
            }
            for b in &e.bindings {
                if b.output {
                    let mf = &mut self.out_terms[b.term];
                    mf.prepare();
                    mf.write_vertices(&mut self.verts[b.term]);
                } else {
                    self.in_terms[b.term].prepare();
                }
            }
        }

        self.fuzzify();
        self.fire();
        self.defuzzify();
    }

    /// Input term degrees (and the non-zero ones for rule tables).
    #[inline(always)]
    fn fuzzify(&mut self) {
        let e = &*self.engine.inner;
        for (i, ci) in e.inputs.iter().enumerate() {
            let x = self.inputs[i];
            let terms = &self.in_terms[ci.term_start..ci.term_start + ci.n_terms];
            let deg = &mut self.in_deg[ci.term_start..ci.term_start + ci.n_terms];
            let active = &mut self.active[ci.term_start..ci.term_start + ci.n_terms];
            if let Some(seg) = &ci.seg {
                let slot = seg.slot(x);
                let prev = self.slots[i];
                if prev != slot {
                    // Only the terms of the previous slot can be non-zero (in the same
                    // slot, the same terms are written again below).
                    for en in seg.entries(prev) {
                        deg[en.term as usize] = 0.0;
                    }
                }
                if !self.tables {
                    for en in seg.entries(slot) {
                        deg[en.term as usize] = en.degree(terms, x);
                    }
                    self.slots[i] = slot;
                    continue;
                }
                // The non-zero terms, compacted as they come: each entry is written at
                // the next free place, which only advances past a non-zero degree.
                let mut n = 0;
                for en in seg.entries(slot) {
                    let d = en.degree(terms, x);
                    deg[en.term as usize] = d;
                    if let Some(a) = active.get_mut(n) {
                        *a = (en.term, d);
                    }
                    n += usize::from(d > 0.0);
                }
                self.slots[i] = slot;
                self.active_len[i] = n;
                continue;
            } else if ci.enabled {
                for ((d, mf), &(lo, hi)) in deg.iter_mut().zip(terms).zip(ci.support.iter()) {
                    *d = if lo <= x && x <= hi { mf.eval(x) } else { 0.0 };
                }
            } else {
                deg.fill(0.0);
            }
            if !self.tables {
                continue;
            }
            let mut n = 0;
            for (t, &d) in deg.iter().enumerate() {
                if d > 0.0 {
                    active[n] = (t as u32, d);
                    n += 1;
                }
            }
            self.active_len[i] = n;
        }
    }

    /// Rule degrees, and their activations or folded term degrees.
    #[inline(always)]
    fn fire(&mut self) {
        let e = &*self.engine.inner;
        self.out_deg.fill(0.0);
        if e.lists {
            for a in &mut self.acts {
                a.clear();
            }
        }
        let ctx = Ctx {
            deg: &self.in_deg,
            inputs: &self.inputs,
        };
        for (bi, b) in e.blocks.iter().enumerate() {
            if !b.enabled {
                continue;
            }
            if let (Some(g), Some((f, _))) = (&b.grid, &b.flat) {
                let touched = &mut self.touched[bi];
                for &r in touched.iter() {
                    self.rule_deg[b.offset + r as usize] = 0.0;
                }
                touched.clear();
                let mut out = FlatOut {
                    act: b.act,
                    block: bi as u32,
                    offset: b.offset,
                    rule_deg: &mut self.rule_deg,
                    acts: &mut self.acts,
                    out_deg: &mut self.out_deg,
                    touched,
                };
                let act = Active {
                    terms: &self.active,
                    len: &self.active_len,
                    inputs: &e.inputs,
                };
                if b.and == TNorm::Min {
                    run_grid::<true>(g, f, b.and, &act, &mut out);
                } else {
                    run_grid::<false>(g, f, b.and, &act, &mut out);
                }
                continue;
            }
            self.rule_deg[b.offset..b.offset + b.rules.len()].fill(0.0);
            let leftover: &[usize] = if let Some((f, rest)) = &b.flat {
                if b.and == TNorm::Min {
                    run_flat::<true>(
                        f,
                        b.and,
                        b.act,
                        bi,
                        b.offset,
                        ctx.deg,
                        &mut self.rule_deg,
                        &mut self.acts,
                        &mut self.out_deg,
                    );
                } else {
                    run_flat::<false>(
                        f,
                        b.and,
                        b.act,
                        bi,
                        b.offset,
                        ctx.deg,
                        &mut self.rule_deg,
                        &mut self.acts,
                        &mut self.out_deg,
                    );
                }
                rest
            } else {
                &[]
            };
            let mut fire = |ri: usize, rule: &CRule| {
                let mut d = match &rule.antecedent {
                    Antecedent::Conj(lits) => conj(b.and, lits, ctx.deg),
                    Antecedent::Disj(lits) => lits
                        .iter()
                        .fold(0.0, |acc, l| b.or.apply(acc, lit(l, ctx.deg))),
                    Antecedent::Tree(t) => tree(t, b.and, b.or, &ctx),
                };
                d *= ctx.weight(rule.weight);
                self.rule_deg[b.offset + ri] = d;
                if d > 0.0 {
                    for (ci, c) in rule.conclusions.iter().enumerate() {
                        let w = d * ctx.weight(c.weight);
                        if w > 0.0 {
                            self.acts[c.output].push(Act {
                                term: c.term as u32,
                                act: b.act,
                                degree: w,
                                block: bi as u32,
                                rule: ri as u32,
                                concl: ci as u32,
                            });
                        }
                    }
                }
            };
            if b.flat.is_some() {
                for &ri in leftover {
                    fire(ri, &b.rules[ri]);
                }
                continue;
            }
            for g in b.groups.iter() {
                if ctx.deg[g.term] == 0.0 {
                    continue;
                }
                for &ri in g.rules.iter() {
                    fire(ri, &b.rules[ri]);
                }
            }
            for &ri in b.ungrouped.iter() {
                fire(ri, &b.rules[ri]);
            }
        }
    }

    /// Accumulated sets and output values.
    #[inline(always)]
    fn defuzzify(&mut self) {
        let e = &*self.engine.inner;
        // Singleton outputs: weighted sums of the term degrees.
        for so in e.spike_outs.iter() {
            let oi = so.out as usize;
            let o = &e.outputs[oi];
            if e.lists {
                // Rules outside the flat form (other antecedents, input weights).
                let od = &mut self.out_deg[o.term_start..o.term_start + o.n_terms];
                for a in &self.acts[oi] {
                    o.fold
                        .apply(o.accumulation, &mut od[a.term as usize], a.degree);
                }
            }
            let spikes = e
                .spikes
                .get(so.spikes.0 as usize..so.spikes.1 as usize)
                .unwrap_or(&[]);
            let deg = &self.out_deg;
            let (mut sw, mut swx) = (0.0, 0.0);
            // The arithmetic of the general path (`defuzzify::weighted`), spike by spike.
            if so.unit {
                for s in spikes {
                    let w = deg.get(s.gterm as usize).copied().unwrap_or(0.0);
                    sw += w;
                    swx += w * s.x;
                }
            } else {
                for s in spikes {
                    let d = deg.get(s.gterm as usize).copied().unwrap_or(0.0);
                    let w = if s.m == 1.0 {
                        d
                    } else if so.clip {
                        d.min(s.m)
                    } else {
                        d * s.m
                    };
                    sw += w;
                    swx += w * s.x;
                }
            }
            let value = (sw > 0.0).then(|| if so.sum { swx } else { swx / sw });
            finish(o, &mut self.outputs[oi], &mut self.has_prev[oi], value);
        }

        // Accumulate and defuzzify the others.
        for &oi in e.others.iter() {
            let oi = oi as usize;
            let o = &e.outputs[oi];
            let acts = &self.acts[oi];
            let od = &mut self.out_deg[o.term_start..o.term_start + o.n_terms];
            if o.fold != Fold::List {
                // Rules outside the flat form (other antecedents, input weights).
                for a in acts {
                    o.fold
                        .apply(o.accumulation, &mut od[a.term as usize], a.degree);
                }
            } else {
                let fold = if o.accumulation == SNorm::NormalizedSum {
                    SNorm::BoundedSum
                } else {
                    o.accumulation
                };
                for a in acts {
                    let d = &mut od[a.term as usize];
                    *d = fold.apply(*d, a.degree);
                }
            }
            if let Some(spikes) = &o.spikes {
                let raw = &mut self.raw[o.term_start..o.term_start + o.n_terms];
                let value = spike_average(o, spikes, od, raw);
                finish(o, &mut self.outputs[oi], &mut self.has_prev[oi], value);
                continue;
            }
            if !o.enabled {
                self.outputs[oi] = f64::NAN;
                continue;
            }
            let terms = &self.out_terms[o.term_start..o.term_start + o.n_terms];
            let (lo, hi) = match o.span {
                Some(r) => r,
                None => match o.range {
                    Some(r) => r,
                    None => terms
                        .iter()
                        .filter_map(Mf::hull)
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), (c, d)| {
                            (a.min(c), b.max(d))
                        }),
                },
            };
            let empty = lo >= hi || lo.is_nan() || hi.is_nan();
            let value = if empty && !o.defuzzifier.is_weighted() {
                None
            } else {
                let view = OutputView {
                    plan: o.plan,
                    defuzzifier: o.defuzzifier,
                    accumulation: o.accumulation,
                    lo,
                    hi,
                    resolution: o.resolution,
                    terms,
                    verts: &self.verts[o.term_start..o.term_start + o.n_terms],
                    cells: o.cells.as_ref(),
                    blocks: &e.blocks,
                };
                if o.direct {
                    defuzzify_direct(
                        &view,
                        &self.out_deg[o.term_start..o.term_start + o.n_terms],
                        o.direct_act,
                        &mut self.scratch,
                    )
                } else {
                    defuzzify(&view, acts, &mut self.scratch)
                }
            };
            finish(o, &mut self.outputs[oi], &mut self.has_prev[oi], value);
        }
    }
}

/// Copies the outputs of an evaluation (equal lengths).
#[inline(always)]
fn copy_out(from: &[f64], to: &mut [f64]) {
    if let ([o], [v]) = (&mut *to, from) {
        // One output (a controller's torque): no call to memcpy.
        *o = *v;
    } else {
        to.copy_from_slice(from);
    }
}

/// An input as the engine uses it: `lock_range` clamping, and 0 for a non-finite value of a
/// disabled input (not checked, but it may still feed a term parameter or a weight).
#[inline(always)]
fn clamp_input(ci: &crate::engine::CInput, x: f64) -> f64 {
    if ci.enabled && ci.lock.is_none() {
        return x;
    }
    let x = if !ci.enabled && !x.is_finite() {
        0.0
    } else {
        x
    };
    match ci.lock {
        Some((lo, hi)) => x.clamp(lo, hi),
        None => x,
    }
}

/// Stores the value of output `o` (`None`: no rule active) in `out`, with the NC /
/// DEFAULT fallback and the `lock_range` clamp.
#[inline(always)]
fn finish(o: &crate::engine::COutput, out: &mut f64, has_prev: &mut bool, value: Option<f64>) {
    if !o.enabled {
        *out = f64::NAN;
        return;
    }
    let v = match value {
        Some(v) => {
            *has_prev = true;
            v
        }
        None if o.hold && *has_prev => *out,
        None => o.default.unwrap_or(f64::NAN),
    };
    *out = match o.lock {
        Some((lo, hi)) if !v.is_nan() => v.clamp(lo, hi),
        _ => v,
    };
}

/// The weighted average (or sum) of a [`COutput::spikes`] output from its per-term degrees
/// `deg`, with the arithmetic of the general path (`defuzzify::weighted`); `None` when
/// the total weight is 0. NSUM: `deg` holds the plain sums, kept in `raw` (for
/// [`Evaluator::membership`]) and replaced by their bounded sums.
///
/// [`COutput::spikes`]: crate::engine::COutput::spikes
#[inline]
fn spike_average(
    o: &crate::engine::COutput,
    spikes: &[crate::engine::Spike],
    deg: &mut [f64],
    raw: &mut [f64],
) -> Option<f64> {
    let (mut sw, mut swx) = (0.0, 0.0);
    if o.accumulation == SNorm::NormalizedSum {
        // Spike values are the plain sums (memberships are 1 for sum types).
        let scale = 1.0
            / spikes
                .iter()
                .fold(1.0f64, |m, s| m.max(deg[s.term as usize]));
        for s in spikes {
            let w = deg[s.term as usize] * scale;
            sw += w;
            swx += w * s.x;
        }
        raw.copy_from_slice(deg);
        for d in deg.iter_mut() {
            // min(1, Σ) is the bounded sum folded in the same order, exactly.
            *d = d.min(1.0);
        }
    } else {
        for s in spikes {
            let d = deg[s.term as usize];
            let w = if s.m == 1.0 {
                d
            } else if o.spike_clip {
                d.min(s.m)
            } else {
                d * s.m
            };
            sw += w;
            swx += w * s.x;
        }
    }
    if sw <= 0.0 {
        return None;
    }
    Some(match o.defuzzifier {
        Defuzzifier::WeightedSum => swx,
        _ => swx / sw,
    })
}

/// Where fired flat rules go.
struct FlatOut<'a> {
    act: TNorm,
    block: u32,
    offset: usize,
    rule_deg: &'a mut [f64],
    acts: &'a mut [Vec<Act>],
    out_deg: &'a mut [f64],
    touched: &'a mut Vec<u32>,
}

impl FlatOut<'_> {
    /// Records the antecedent degree `d` (before the rule weight) of flat rule `r`.
    #[inline(always)]
    fn fire(&mut self, f: &Flat, r: u32, d: f64) {
        let r = &f.rules[r as usize];
        let d = d * r.weight;
        self.rule_deg[self.offset + r.rule as usize] = d;
        self.touched.push(r.rule);
        if d > 0.0 {
            let (act, block, acts) = (self.act, self.block, &mut *self.acts);
            fold_concls(f, r, d, self.out_deg, |c, w| {
                acts[c.output as usize].push(Act {
                    term: c.term,
                    act,
                    degree: w,
                    block,
                    rule: r.rule,
                    concl: c.index,
                });
            });
        }
    }
}

/// Sends the conclusions of flat rule `r`, fired with degree `d` (after the rule weight),
/// to their outputs: folded into the term degrees, or to `list` (with the conclusion's
/// degree) when the output keeps an activation list.
#[inline(always)]
fn fold_concls(
    f: &Flat,
    r: &FlatRule,
    d: f64,
    out_deg: &mut [f64],
    mut list: impl FnMut(&FlatConcl, f64),
) {
    let cs = f
        .concls
        .get(r.concls.0 as usize..r.concls.1 as usize)
        .unwrap_or(&[]);
    // One test per rule for the usual uniform rules (a rule concluding several outputs
    // with the same accumulation, as a controller's gain schedule).
    macro_rules! each {
        ($c:ident, $o:ident, $w:ident, $e:expr) => {
            for $c in cs {
                let $w = d * $c.weight;
                if let Some($o) = out_deg.get_mut($c.gterm as usize) {
                    $e
                }
            }
        };
    }
    match r.fold {
        Fold::Max => each!(c, o, w, *o = if w > *o { w } else { *o }),
        Fold::Sum => each!(c, o, w, *o += w),
        Fold::BSum => each!(c, o, w, {
            let t = *o + w;
            *o = if t < 1.0 { t } else { 1.0 };
        }),
        _ => {
            for c in cs {
                let w = d * c.weight;
                if c.fold != Fold::List {
                    if let Some(o) = out_deg.get_mut(c.gterm as usize) {
                        c.fold.apply(c.accu, o, w);
                    }
                } else if w > 0.0 {
                    list(c, w);
                }
            }
        }
    }
}

/// The non-zero input terms after fuzzification (see `Evaluator::active`).
struct Active<'a> {
    terms: &'a [(u32, f64)],
    len: &'a [usize],
    inputs: &'a [crate::engine::CInput],
}

impl Active<'_> {
    #[inline(always)]
    fn of(&self, input: u32) -> &[(u32, f64)] {
        let i = input as usize;
        let start = self.inputs[i].term_start;
        &self.terms[start..start + self.len[i]]
    }
}

impl FlatOut<'_> {
    /// Fires a rule of a table with antecedent degree `d` (before the rule weight).
    #[inline(always)]
    fn fire_cell(&mut self, f: &Flat, c: &GridCell, d: f64) {
        if c.gterm == NO_TERM {
            self.fire(f, c.flat, d);
            return;
        }
        let d = d * c.weight;
        self.rule_deg[self.offset + c.rule as usize] = d;
        self.touched.push(c.rule);
        let w = d * c.cweight;
        let o = &mut self.out_deg[c.gterm as usize];
        // (0 never raises a degree: no test of d > 0 needed.)
        *o = if w > *o { w } else { *o };
    }
}

/// Fires a rule table: every combination of non-zero terms, in the rules' literal order
/// (so the T-norm folds exactly as in the general path).
#[inline]
fn run_grid<const MIN: bool>(
    g: &Grid,
    f: &Flat,
    and: TNorm,
    act: &Active<'_>,
    out: &mut FlatOut<'_>,
) {
    let t = |a: f64, b: f64| {
        if MIN {
            if a < b {
                a
            } else {
                b
            }
        } else {
            and.apply(a, b)
        }
    };
    let n = g.dims.len();
    if let [d0] = &g.dims[..] {
        for &(ia, da) in act.of(d0.input) {
            let c = &g.cells[(ia * d0.stride) as usize];
            if c.rule != NO_RULE {
                out.fire_cell(f, c, da);
            }
        }
        return;
    }
    if let [d0, d1] = &g.dims[..] {
        let (a, b) = (act.of(d0.input), act.of(d1.input));
        for &(ia, da) in a {
            let row = ia * d0.stride;
            for &(ib, db) in b {
                let c = &g.cells[(row + ib * d1.stride) as usize];
                if c.rule != NO_RULE {
                    out.fire_cell(f, c, t(da, db));
                }
            }
        }
        return;
    }
    let mut lists: [&[(u32, f64)]; MAX_GRID_DIMS] = [&[]; MAX_GRID_DIMS];
    for (k, d) in g.dims.iter().enumerate() {
        lists[k] = act.of(d.input);
        if lists[k].is_empty() {
            return;
        }
    }
    // An odometer over the dimensions; `acc[k]` folds the degrees of dimensions < k.
    let mut pos = [0usize; MAX_GRID_DIMS];
    let mut acc = [(0u32, 0.0f64); MAX_GRID_DIMS + 1];
    let mut k = 0;
    loop {
        // Descend, folding in the current term of each dimension.
        while k < n {
            let (i, x) = lists[k][pos[k]];
            let i = i * g.dims[k].stride;
            acc[k + 1] = if k == 0 {
                (i, x)
            } else {
                (acc[k].0 + i, t(acc[k].1, x))
            };
            k += 1;
        }
        let (idx, d) = acc[n];
        let c = &g.cells[idx as usize];
        if c.rule != NO_RULE {
            out.fire_cell(f, c, d);
        }
        // Advance the deepest dimension that has terms left; reset those below it.
        loop {
            if k == 0 {
                return;
            }
            k -= 1;
            pos[k] += 1;
            if pos[k] < lists[k].len() {
                break;
            }
            pos[k] = 0;
        }
    }
}

/// Fires a flat block (see `engine::Flat`); `MIN` specialises the common T-norm.
#[allow(clippy::too_many_arguments)]
#[inline]
fn run_flat<const MIN: bool>(
    f: &Flat,
    and: TNorm,
    act: TNorm,
    block: usize,
    offset: usize,
    deg: &[f64],
    rule_deg: &mut [f64],
    acts: &mut [Vec<Act>],
    out_deg: &mut [f64],
) {
    let t = |a: f64, b: f64| if MIN { a.min(b) } else { and.apply(a, b) };
    for g in f.groups.iter() {
        let d0 = deg[g.term as usize];
        if d0 == 0.0 {
            continue;
        }
        for s in &f.subs[g.subs.0 as usize..g.subs.1 as usize] {
            let d1 = if s.term == NO_TERM {
                d0
            } else {
                let x = deg[s.term as usize];
                if x == 0.0 {
                    continue;
                }
                t(d0, x)
            };
            for r in &f.rules[s.rules.0 as usize..s.rules.1 as usize] {
                let mut d = d1;
                for &l in &f.lits[r.lits.0 as usize..r.lits.1 as usize] {
                    if d == 0.0 {
                        break;
                    }
                    d = t(d, deg[l as usize]);
                }
                d *= r.weight;
                rule_deg[offset + r.rule as usize] = d;
                if d > 0.0 {
                    fold_concls(f, r, d, out_deg, |c, w| {
                        acts[c.output as usize].push(Act {
                            term: c.term,
                            act,
                            degree: w,
                            block: block as u32,
                            rule: r.rule,
                            concl: c.index,
                        });
                    });
                }
            }
        }
    }
}

struct Ctx<'a> {
    deg: &'a [f64],
    inputs: &'a [f64],
}

impl Ctx<'_> {
    #[inline]
    fn weight(&self, w: Weight) -> f64 {
        match w {
            Weight::Const(c) => c,
            Weight::Input(i) => self.inputs[i].clamp(0.0, 1.0),
        }
    }
}

#[inline]
fn lit(l: &Lit, deg: &[f64]) -> f64 {
    let mut d = deg[l.term];
    if !l.hedges.is_empty() {
        d = Hedge::apply_all(&l.hedges, d);
    }
    if l.negated {
        1.0 - d
    } else {
        d
    }
}

#[inline]
fn conj(t: TNorm, lits: &[Lit], deg: &[f64]) -> f64 {
    let mut acc = lit(&lits[0], deg);
    for l in &lits[1..] {
        // 0 absorbs every T-norm.
        if acc == 0.0 {
            return 0.0;
        }
        acc = t.apply(acc, lit(l, deg));
    }
    acc
}

fn tree(e: &CExpr, and: TNorm, or: SNorm, ctx: &Ctx<'_>) -> f64 {
    match e {
        CExpr::Lit(l) => lit(l, ctx.deg),
        CExpr::Var(i) => ctx.inputs[*i].clamp(0.0, 1.0),
        CExpr::Not(a) => 1.0 - tree(a, and, or, ctx),
        CExpr::And(a, b) => {
            let x = tree(a, and, or, ctx);
            if x == 0.0 {
                0.0
            } else {
                and.apply(x, tree(b, and, or, ctx))
            }
        }
        CExpr::Or(a, b) => or.apply(tree(a, and, or, ctx), tree(b, and, or, ctx)),
    }
}
