//! Defuzzification: exact closed forms for piecewise-linear sets, the midpoint rule for
//! smooth ones, weighted averages for singletons.
//!
//! # Exact method
//! Each activated term is piecewise linear: a term's vertices (flat continuation outside
//! them) either scaled by the degree (PROD) or clipped at it (MIN). The accumulated set
//! is built on the merged breakpoints of all activated terms, split further where a
//! clipped term crosses its degree; on every resulting sub-interval each activated term
//! is linear, and the accumulation is either the upper envelope of those lines (MAX,
//! split at their crossings) or their sum (sum types, split where a bounded sum reaches
//! 1). The result is a list of linear pieces on which the area and first moment integrate
//! exactly, the bisector solves a quadratic on one piece, and the supremum sits at a
//! piece end. NSUM's global normalisation is a constant factor that cancels in every
//! defuzzifier, so it is not applied.
//!
//! With MAX accumulation, degrees are first aggregated per output term and activation
//! operator (`max(min(a, μ), min(b, μ)) = min(max(a, b), μ)`, and the same for PROD), so
//! the envelope has at most two sources per term. With sum types and PROD, degrees are
//! summed per term (`Σ aₖ·μ = (Σ aₖ)·μ`); MIN activations with a sum stay separate.

use crate::engine::{CBlock, Plan};
use crate::hedge::Hedge;
use crate::norm::{SNorm, TNorm};
use crate::term::{Kind, Mf};
use crate::variable::Defuzzifier;

/// One activation of an output term by a rule's subconclusion.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Act {
    /// Term index within the output.
    pub term: u32,
    pub act: TNorm,
    pub degree: f64,
    /// Block, rule and subconclusion (for conclusion hedges).
    pub block: u32,
    pub rule: u32,
    pub concl: u32,
}

/// A linear piece `(x0, y0)`–`(x1, y1)` of the accumulated set, `x0 < x1`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Piece {
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
}

#[derive(Debug, Clone, Copy)]
struct Src {
    term: usize,
    /// MIN activation (clip at `d`); otherwise scale by `d`.
    clip: bool,
    d: f64,
    cursor: usize,
    /// Line values at the ends of the current elementary interval.
    l: f64,
    r: f64,
}

/// Preallocated scratch memory for defuzzification.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    srcs: Vec<Src>,
    xs: Vec<f64>,
    splits: Vec<f64>,
    ga: Vec<f64>,
    gb: Vec<f64>,
    pieces: Vec<Piece>,
    slot_min: Vec<f64>,
    slot_prod: Vec<f64>,
    /// Per term, `(scale, cap)` of its activation (scale 0: inactive).
    src: Vec<(f64, f64)>,
    samples: Vec<f64>,
    spikes: Vec<f64>,
}

impl Scratch {
    /// Reserves room for an output with these characteristics, so that no evaluation
    /// allocates.
    pub fn reserve(
        &mut self,
        n_terms: usize,
        max_vertices: usize,
        n_conclusions: usize,
        resolution: usize,
        spikes: usize,
    ) {
        let n_src = n_conclusions + 2 * n_terms;
        let xs = 2 + n_src * max_vertices;
        let splits = n_src + 1;
        let sub = xs + n_src * (max_vertices + 2);
        let pieces = sub * 2 * n_src.min(2 * n_terms + 1).max(2);
        grow(&mut self.srcs, n_src);
        grow(&mut self.xs, xs);
        grow(&mut self.splits, splits);
        grow(&mut self.ga, n_src);
        grow(&mut self.gb, n_src);
        grow(&mut self.pieces, pieces);
        if self.slot_min.len() < n_terms {
            self.slot_min.resize(n_terms, 0.0);
            self.slot_prod.resize(n_terms, 0.0);
            // One more: the always inactive term that pads cells of one line.
            self.src.resize(n_terms + 1, (0.0, f64::INFINITY));
        }
        grow(&mut self.samples, resolution);
        grow(&mut self.spikes, spikes);
    }
}

impl Scratch {
    /// Reserves room for the fast path over these cells: on a cell each line gives at
    /// most two sources, each clipped source one split, and the envelope of `k` lines on
    /// a sub-interval at most `k` pieces.
    pub fn reserve_cells(&mut self, cells: &Cells) {
        let k = 2 * cells.max_lines();
        grow(&mut self.srcs, k);
        grow(&mut self.splits, k);
        grow(&mut self.ga, k);
        grow(&mut self.gb, k);
        grow(&mut self.pieces, cells.len() * (k + 1) * k.max(2));
    }
}

fn grow<T>(v: &mut Vec<T>, n: usize) {
    if v.capacity() < n {
        v.reserve(n - v.len());
    }
}

/// Everything a defuzzification needs about one output.
pub(crate) struct OutputView<'a> {
    pub plan: Plan,
    pub defuzzifier: Defuzzifier,
    pub accumulation: SNorm,
    pub lo: f64,
    pub hi: f64,
    pub resolution: usize,
    pub terms: &'a [Mf],
    pub verts: &'a [Vec<(f64, f64)>],
    /// Precomputed cells (constant terms, per-term aggregation valid).
    pub cells: Option<&'a Cells>,
    /// The rule blocks, for the hedges of subconclusions.
    pub blocks: &'a [CBlock],
}

impl OutputView<'_> {
    /// Hedges of the subconclusion behind an activation.
    fn hedges(&self, a: &Act) -> &[Hedge] {
        &self.blocks[a.block as usize].rules[a.rule as usize].conclusions[a.concl as usize].hedges
    }
}

/// Defuzzifies; `None` when no rule is active (zero area or zero weight).
pub(crate) fn defuzzify(o: &OutputView<'_>, acts: &[Act], s: &mut Scratch) -> Option<f64> {
    if acts.is_empty() {
        return None;
    }
    match o.plan {
        Plan::Weighted => weighted(o, acts, s),
        Plan::Exact => {
            let centroid = o.defuzzifier == Defuzzifier::Centroid;
            let mut pieces = std::mem::take(&mut s.pieces);
            let mut sink = Sink::new(&mut pieces, !centroid);
            match o.cells {
                Some(cells) => cell_pieces(o, cells, acts, s, &mut sink),
                None => build_pieces(o, acts, s, &mut sink),
            }
            let v = if centroid {
                sink.centroid()
            } else {
                from_pieces(o.defuzzifier, sink.pieces)
            };
            s.pieces = pieces;
            v.map(|v| v.clamp(o.lo, o.hi))
        }
        Plan::Numeric => numeric(o, acts, s),
    }
}

fn weighted(o: &OutputView<'_>, acts: &[Act], s: &mut Scratch) -> Option<f64> {
    // Accumulate per spike: a Singleton term is one spike, Singletons several.
    s.spikes.clear();
    let mut start = [0usize; 1];
    let _ = &mut start;
    let total: usize = o.terms.iter().map(spike_count).sum();
    s.spikes.resize(total, 0.0);
    let nsum = o.accumulation == SNorm::NormalizedSum;
    for a in acts {
        let t = a.term as usize;
        let off: usize = o.terms[..t].iter().map(spike_count).sum();
        let mf = &o.terms[t];
        let hedges = o.hedges(a);
        for j in 0..spike_count(mf) {
            let y = match mf.kind {
                Kind::Singletons => mf.pts[j].1,
                _ => 1.0,
            };
            let mut m = if mf.valid { mf.height * y } else { 0.0 };
            if !hedges.is_empty() {
                m = Hedge::apply_all(hedges, m);
            }
            let v = a.act.apply(a.degree, m);
            let acc = &mut s.spikes[off + j];
            *acc = if nsum {
                *acc + v
            } else {
                o.accumulation.apply(*acc, v)
            };
        }
    }
    let scale = if nsum {
        1.0 / s.spikes.iter().fold(1.0f64, |m, &v| m.max(v))
    } else {
        1.0
    };
    let (mut sw, mut swx) = (0.0, 0.0);
    let mut k = 0;
    for mf in o.terms {
        for j in 0..spike_count(mf) {
            let x = match mf.kind {
                Kind::Singletons => mf.pts[j].0,
                _ => mf.p[0],
            };
            let w = s.spikes[k] * scale;
            sw += w;
            swx += w * x;
            k += 1;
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

fn spike_count(mf: &Mf) -> usize {
    match mf.kind {
        Kind::Singletons => mf.pts.len(),
        _ => 1,
    }
}

/// Gathers the sources (activated terms) of an exact output into `s.srcs`.
fn gather(o: &OutputView<'_>, acts: &[Act], s: &mut Scratch) {
    s.srcs.clear();
    let n = o.terms.len();
    let aggregate_min = o.accumulation == SNorm::Max;
    s.slot_min[..n].fill(0.0);
    s.slot_prod[..n].fill(0.0);
    for a in acts {
        let t = a.term as usize;
        let clip = a.act == TNorm::Min;
        // Clipping at or above the term's height changes nothing: scale by 1 instead,
        // which needs no crossing points.
        let (clip, d) = if clip && a.degree >= o.terms[t].height {
            (false, 1.0)
        } else {
            (clip, a.degree)
        };
        if aggregate_min {
            let slot = if clip {
                &mut s.slot_min[t]
            } else {
                &mut s.slot_prod[t]
            };
            *slot = slot.max(d);
        } else if clip {
            s.srcs.push(Src {
                term: t,
                clip: true,
                d,
                cursor: 0,
                l: 0.0,
                r: 0.0,
            });
        } else {
            s.slot_prod[t] += d;
        }
    }
    for t in 0..n {
        let (dm, dp) = (s.slot_min[t], s.slot_prod[t]);
        // Both kinds of one term are kept: neither dominates the other pointwise
        // (a clip is higher near the feet, a scaling by more than the clip near the top).
        for (clip, d) in [(true, dm), (false, dp)] {
            if d > 0.0 {
                s.srcs.push(Src {
                    term: t,
                    clip,
                    d,
                    cursor: 0,
                    l: 0.0,
                    r: 0.0,
                });
            }
        }
    }
}

/// Receives the pieces of an accumulated set: integrates area and moment on the fly
/// (all COG needs) and stores the pieces only for the other defuzzifiers.
pub(crate) struct Sink<'a> {
    pieces: &'a mut Vec<Piece>,
    store: bool,
    /// Twice the area.
    area2: f64,
    /// Six times the first moment.
    moment6: f64,
}

impl<'a> Sink<'a> {
    fn new(pieces: &'a mut Vec<Piece>, store: bool) -> Sink<'a> {
        pieces.clear();
        Sink {
            pieces,
            store,
            area2: 0.0,
            moment6: 0.0,
        }
    }

    #[inline]
    fn push(&mut self, x0: f64, y0: f64, x1: f64, y1: f64) {
        if x1 > x0 && (y0 > 0.0 || y1 > 0.0) {
            let w = x1 - x0;
            self.area2 += w * (y0 + y1);
            self.moment6 += w * (y0 * (2.0 * x0 + x1) + y1 * (x0 + 2.0 * x1));
            if self.store {
                self.pieces.push(Piece { x0, y0, x1, y1 });
            }
        }
    }

    /// The centroid, if the area is positive.
    fn centroid(&self) -> Option<f64> {
        (self.area2 > 0.0).then(|| self.moment6 / (3.0 * self.area2))
    }
}

/// Builds the linear pieces of the accumulated set over `[lo, hi]` into `s.pieces`.
fn build_pieces(o: &OutputView<'_>, acts: &[Act], s: &mut Scratch, sink: &mut Sink<'_>) {
    gather(o, acts, s);
    let (lo, hi) = (o.lo, o.hi);
    s.xs.clear();
    s.xs.push(lo);
    s.xs.push(hi);
    for src in &s.srcs {
        for &(x, _) in &o.verts[src.term] {
            if x > lo && x < hi {
                s.xs.push(x);
            }
        }
    }
    s.xs.sort_unstable_by(f64::total_cmp);
    s.xs.dedup();
    let mode = Mode::of(o.accumulation);
    for w in 0..s.xs.len() - 1 {
        let (xl, xr) = (s.xs[w], s.xs[w + 1]);
        // Line of every source on (xl, xr), before activation.
        let mut any = false;
        for src in s.srcs.iter_mut() {
            let v = &o.verts[src.term];
            while src.cursor < v.len() && v[src.cursor].0 <= xl {
                src.cursor += 1;
            }
            let (l, r) = if v.is_empty() {
                (0.0, 0.0)
            } else if src.cursor == 0 {
                (v[0].1, v[0].1)
            } else if src.cursor == v.len() {
                let y = v[v.len() - 1].1;
                (y, y)
            } else {
                let (x0, y0) = v[src.cursor - 1];
                let (x1, y1) = v[src.cursor];
                let k = (y1 - y0) / (x1 - x0);
                (y0 + k * (xl - x0), y0 + k * (xr - x0))
            };
            src.l = l;
            src.r = r;
            any |= l > 0.0 || r > 0.0;
        }
        if !any {
            continue;
        }
        emit_cell(
            xl,
            xr,
            &s.srcs,
            mode,
            &mut s.splits,
            &mut s.ga,
            &mut s.gb,
            sink,
        );
    }
}

/// How the sources of a cell combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Max,
    Sum,
    BoundedSum,
}

impl Mode {
    fn of(s: SNorm) -> Mode {
        match s {
            SNorm::Max => Mode::Max,
            SNorm::BoundedSum => Mode::BoundedSum,
            _ => Mode::Sum,
        }
    }
}

/// Emits the pieces of the accumulated set on one cell `(xl, xr)` on which every source's
/// term is the line from `src.l` to `src.r`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn emit_cell(
    xl: f64,
    xr: f64,
    srcs: &[Src],
    mode: Mode,
    splits: &mut Vec<f64>,
    ga: &mut Vec<f64>,
    gb: &mut Vec<f64>,
    sink: &mut Sink<'_>,
) {
    if srcs.len() <= SMALL {
        emit_small(xl, xr, srcs, mode, sink);
        return;
    }
    // Split where a clipped line crosses its degree.
    splits.clear();
    for src in srcs {
        if src.clip && (src.l - src.d) * (src.r - src.d) < 0.0 {
            let t = (src.d - src.l) / (src.r - src.l);
            splits.push(xl + t * (xr - xl));
        }
    }
    if splits.len() > 1 {
        splits.sort_unstable_by(f64::total_cmp);
    }
    let n_sub = splits.len() + 1;
    let inv = 1.0 / (xr - xl);
    for k in 0..n_sub {
        let a = if k == 0 { xl } else { splits[k - 1] };
        let b = if k == n_sub - 1 { xr } else { splits[k] };
        if b <= a {
            continue;
        }
        let (ta, tb) = ((a - xl) * inv, (b - xl) * inv);
        ga.clear();
        gb.clear();
        for src in srcs {
            let (mut va, mut vb) = src.at(ta, tb);
            // Exactly at the cap where the line meets it (see `emit_small`): the same
            // expression as the split, so equal bit for bit.
            if src.clip && (src.l - src.d) * (src.r - src.d) < 0.0 {
                let x = xl + (src.d - src.l) / (src.r - src.l) * (xr - xl);
                if a == x {
                    va = src.d;
                }
                if b == x {
                    vb = src.d;
                }
            }
            ga.push(va);
            gb.push(vb);
        }
        combine(mode, ga, gb, a, b, sink);
    }
}

/// Cells with at most this many sources are handled on the stack.
const SMALL: usize = 4;

/// [`emit_cell`] for few sources: stack arrays, insertion-sorted splits.
#[inline]
fn emit_small(xl: f64, xr: f64, srcs: &[Src], mode: Mode, sink: &mut Sink<'_>) {
    if let ([src], false) = (srcs, mode == Mode::BoundedSum && !srcs[0].clip) {
        // One activated term on the cell (the common case at the edges of the active
        // region): at most one crossing with its clip level. (A scaled term under BSUM
        // may exceed 1 and takes the general path.)
        if src.clip {
            let (l, r, d) = (src.l, src.r, src.d);
            if (l - d) * (r - d) < 0.0 {
                let x = xl + (d - l) / (r - l) * (xr - xl);
                sink.push(xl, l.min(d), x, d);
                sink.push(x, d, xr, r.min(d));
            } else {
                sink.push(xl, l.min(d), xr, r.min(d));
            }
        } else {
            sink.push(xl, src.l * src.d, xr, src.r * src.d);
        }
        return;
    }
    // Crossing points, then the cell's right end as a sentinel.
    let mut splits = [0.0f64; SMALL + 1];
    let mut n_split = 0;
    // Where each clipped source meets its cap (NaN: nowhere inside).
    let mut cross = [f64::NAN; SMALL];
    for (i, src) in srcs.iter().enumerate() {
        if src.clip && (src.l - src.d) * (src.r - src.d) < 0.0 {
            let x = xl + (src.d - src.l) / (src.r - src.l) * (xr - xl);
            cross[i] = x;
            let mut j = n_split;
            while j > 0 && splits[j - 1] > x {
                splits[j] = splits[j - 1];
                j -= 1;
            }
            splits[j] = x;
            n_split += 1;
        }
    }
    let inv = 1.0 / (xr - xl);
    let mut a = xl;
    let mut ga = [0.0f64; SMALL];
    let mut gb = [0.0f64; SMALL];
    let n = srcs.len();
    splits[n_split] = xr;
    for &b in &splits[..=n_split] {
        if b <= a {
            continue;
        }
        let (ta, tb) = ((a - xl) * inv, (b - xl) * inv);
        for (i, src) in srcs.iter().enumerate() {
            (ga[i], gb[i]) = src.at(ta, tb);
            // At its crossing a clipped source is exactly at its cap; the line evaluated
            // there is off by rounding, which matters when the cap is tiny.
            if a == cross[i] {
                ga[i] = src.d;
            }
            if b == cross[i] {
                gb[i] = src.d;
            }
        }
        match (mode, n) {
            (Mode::Max, 1) => sink.push(a, ga[0], b, gb[0]),
            (Mode::Max, 2) => {
                let (d0, d1) = (ga[0] - ga[1], gb[0] - gb[1]);
                if d0 >= 0.0 && d1 >= 0.0 {
                    sink.push(a, ga[0], b, gb[0]);
                } else if d0 <= 0.0 && d1 <= 0.0 {
                    sink.push(a, ga[1], b, gb[1]);
                } else {
                    // The lines cross inside: the higher one at `a` first.
                    let t = d0 / (d0 - d1);
                    let xm = a + t * (b - a);
                    let ym = ga[0] + (gb[0] - ga[0]) * t;
                    let (first, second) = if d0 > 0.0 { (0, 1) } else { (1, 0) };
                    sink.push(a, ga[first], xm, ym);
                    sink.push(xm, ym, b, gb[second]);
                }
            }
            _ => combine(mode, &ga[..n], &gb[..n], a, b, sink),
        }
        a = b;
    }
}

/// Accumulates lines given by their values at `a` and `b`.
#[inline]
fn combine(mode: Mode, ga: &[f64], gb: &[f64], a: f64, b: f64, sink: &mut Sink<'_>) {
    match mode {
        Mode::Max if ga.len() == 1 => sink.push(a, ga[0], b, gb[0]),
        Mode::Max => envelope(ga, gb, a, b, sink),
        Mode::Sum => {
            let ya: f64 = ga.iter().sum();
            let yb: f64 = gb.iter().sum();
            sink.push(a, ya, b, yb);
        }
        Mode::BoundedSum => {
            let ya: f64 = ga.iter().sum();
            let yb: f64 = gb.iter().sum();
            if (ya - 1.0) * (yb - 1.0) < 0.0 {
                let t = (1.0 - ya) / (yb - ya);
                let xm = a + t * (b - a);
                sink.push(a, ya.min(1.0), xm, 1.0);
                sink.push(xm, 1.0, b, yb.min(1.0));
            } else {
                sink.push(a, ya.min(1.0), b, yb.min(1.0));
            }
        }
    }
}

impl Src {
    const ZERO: Src = Src {
        term: 0,
        clip: false,
        d: 0.0,
        cursor: 0,
        l: 0.0,
        r: 0.0,
    };

    /// Activated values at parameters `ta`, `tb` of the cell.
    #[inline]
    fn at(&self, ta: f64, tb: f64) -> (f64, f64) {
        let la = self.l + (self.r - self.l) * ta;
        let lb = self.l + (self.r - self.l) * tb;
        if self.clip {
            (la.min(self.d), lb.min(self.d))
        } else {
            (la * self.d, lb * self.d)
        }
    }
}

/// The cells of an output whose terms are constant: the merged breakpoints of all its
/// terms inside the range, and on each cell the line of every term that is not zero
/// there. Precomputed so that evaluation neither sorts nor searches.
#[derive(Debug, Clone)]
pub(crate) struct Cells {
    cells: Box<[Cell]>,
    lines: Box<[Line]>,
    /// No cell has more than [`SMALL`] lines.
    small: bool,
    /// Per term, the cells `[first, end)` that have a line of it: only those of active
    /// terms are visited.
    spans: Box<[(u32, u32)]>,
    /// The cells again when none has more than two lines (outputs whose terms overlap
    /// at most pairwise, like partitions): the fastest form.
    pairs: Option<Box<[Pair]>>,
}

/// A cell with its (at most) two lines inline; a missing line has the index of the
/// padding term (one past the last, never active).
#[derive(Debug, Clone, Copy)]
struct Pair {
    a: f64,
    b: f64,
    t: [u32; 2],
    l: [f64; 2],
    r: [f64; 2],
}

#[derive(Debug, Clone, Copy)]
struct Cell {
    a: f64,
    b: f64,
    start: u32,
    end: u32,
}

#[derive(Debug, Clone, Copy)]
struct Line {
    term: u32,
    l: f64,
    r: f64,
}

/// Values of a piecewise-linear function (flat continuation) at the ends of `(a, b)`,
/// taken from inside; no vertex may lie strictly inside.
fn limits(v: &[(f64, f64)], a: f64, b: f64) -> (f64, f64) {
    let i = v.partition_point(|p| p.0 <= a);
    if v.is_empty() {
        (0.0, 0.0)
    } else if i == 0 {
        (v[0].1, v[0].1)
    } else if i == v.len() {
        (v[i - 1].1, v[i - 1].1)
    } else {
        let (x0, y0) = v[i - 1];
        let (x1, y1) = v[i];
        let k = (y1 - y0) / (x1 - x0);
        (y0 + k * (a - x0), y0 + k * (b - x0))
    }
}

impl Cells {
    /// Cells for terms with these vertices over `[lo, hi]`.
    pub fn new(verts: &[Vec<(f64, f64)>], lo: f64, hi: f64) -> Cells {
        let mut xs = vec![lo, hi];
        xs.extend(
            verts
                .iter()
                .flatten()
                .map(|p| p.0)
                .filter(|&x| x > lo && x < hi),
        );
        xs.sort_unstable_by(f64::total_cmp);
        xs.dedup();
        let mut cells = Vec::new();
        let mut lines = Vec::new();
        for w in xs.windows(2) {
            let start = lines.len() as u32;
            for (t, v) in verts.iter().enumerate() {
                let (l, r) = limits(v, w[0], w[1]);
                if l > 0.0 || r > 0.0 {
                    lines.push(Line {
                        term: t as u32,
                        l,
                        r,
                    });
                }
            }
            let end = lines.len() as u32;
            if end > start {
                cells.push(Cell {
                    a: w[0],
                    b: w[1],
                    start,
                    end,
                });
            }
        }
        let small = cells.iter().all(|c| (c.end - c.start) as usize <= SMALL);
        let mut spans = vec![(u32::MAX, 0u32); verts.len()];
        for (ci, c) in cells.iter().enumerate() {
            for l in &lines[c.start as usize..c.end as usize] {
                let sp = &mut spans[l.term as usize];
                sp.0 = sp.0.min(ci as u32);
                sp.1 = ci as u32 + 1;
            }
        }
        let pairs = cells.iter().all(|c| c.end - c.start <= 2).then(|| {
            cells
                .iter()
                .map(|c| {
                    let mut p = Pair {
                        a: c.a,
                        b: c.b,
                        t: [verts.len() as u32; 2],
                        l: [0.0; 2],
                        r: [0.0; 2],
                    };
                    for (k, line) in lines[c.start as usize..c.end as usize].iter().enumerate() {
                        (p.t[k], p.l[k], p.r[k]) = (line.term, line.l, line.r);
                    }
                    p
                })
                .collect()
        });
        Cells {
            cells: cells.into_boxed_slice(),
            lines: lines.into_boxed_slice(),
            small,
            spans: spans.into_boxed_slice(),
            pairs,
        }
    }

    /// The largest number of lines on one cell.
    pub fn max_lines(&self) -> usize {
        self.cells
            .iter()
            .map(|c| (c.end - c.start) as usize)
            .max()
            .unwrap_or(0)
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }
}

/// The fast exact path: precomputed cells, degrees aggregated per term (MAX accumulation,
/// or a sum type with PROD activations only).
fn cell_pieces(
    o: &OutputView<'_>,
    cells: &Cells,
    acts: &[Act],
    s: &mut Scratch,
    sink: &mut Sink<'_>,
) {
    let n = o.terms.len();
    // Sized at creation to the largest output; only the first n are used.
    let slot_min = &mut s.slot_min[..n];
    let slot_prod = &mut s.slot_prod[..n];
    slot_min.fill(0.0);
    slot_prod.fill(0.0);
    let max_acc = o.accumulation == SNorm::Max;
    for a in acts {
        let t = a.term as usize;
        if a.act == TNorm::Min && a.degree < o.terms[t].height {
            let m = &mut slot_min[t];
            *m = m.max(a.degree);
        } else {
            // PROD, or a clip at or above the height, which changes nothing.
            let d = if a.act == TNorm::Min { 1.0 } else { a.degree };
            let p = &mut slot_prod[t];
            *p = if max_acc { p.max(d) } else { *p + d };
        }
    }
    cell_loop(o, cells, s, sink);
}

/// Defuzzifies an output whose per-term degrees were folded by the rules (MAX
/// accumulation, one activation operator, precomputed cells); `None` when all are 0.
pub(crate) fn defuzzify_direct(
    o: &OutputView<'_>,
    degrees: &[f64],
    act: TNorm,
    s: &mut Scratch,
) -> Option<f64> {
    let cells = o.cells?;
    let n = o.terms.len();
    let clip = act == TNorm::Min;
    let (mut c0, mut c1) = (u32::MAX, 0u32);
    let src = &mut s.src[..n];
    let (terms, spans) = (&o.terms[..n], &cells.spans[..n]);
    for (t, &d) in degrees[..n].iter().enumerate() {
        // Each term as a scale and a cap (scale 0: inactive). A clip at or above the
        // height changes nothing: a scale by 1.
        src[t] = if d <= 0.0 {
            (0.0, f64::INFINITY)
        } else {
            let (f, e) = spans[t];
            c0 = c0.min(f);
            c1 = c1.max(e);
            if !clip {
                (d, f64::INFINITY)
            } else if d < terms[t].height {
                (1.0, d)
            } else {
                (1.0, f64::INFINITY)
            }
        };
    }
    if c0 == u32::MAX {
        return None;
    }
    let centroid = o.defuzzifier == Defuzzifier::Centroid;
    if let (true, Some(pairs)) = (centroid, &cells.pairs) {
        // The padding term (another output may have used this slot).
        s.src[n] = (0.0, f64::INFINITY);
        let (a, m) = pair_cells(&pairs[c0 as usize..c1 as usize], &s.src[..=n]);
        // The sink's centroid of the same sums (no pieces are kept for COG).
        return (a > 0.0).then(|| (m / (3.0 * a)).clamp(o.lo, o.hi));
    }
    let mut pieces = std::mem::take(&mut s.pieces);
    let mut sink = Sink::new(&mut pieces, !centroid);
    if centroid && cells.small {
        let range = &cells.cells[c0.min(c1) as usize..c1 as usize];
        small_cells(cells, range, &s.src[..n], &mut sink);
    } else {
        for t in 0..n {
            let (k, c) = s.src[t];
            (s.slot_min[t], s.slot_prod[t]) = if c < f64::INFINITY {
                (c, 0.0)
            } else {
                (0.0, k)
            };
        }
        cell_loop(o, cells, s, &mut sink);
    }
    let v = if centroid {
        sink.centroid()
    } else {
        from_pieces(o.defuzzifier, sink.pieces)
    };
    s.pieces = pieces;
    v.map(|v| v.clamp(o.lo, o.hi))
}

/// `min` for operands known not to be NaN (one instruction, unlike [`f64::min`]).
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b {
        a
    } else {
        b
    }
}

/// `max` for operands known not to be NaN.
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b {
        a
    } else {
        b
    }
}

/// Twice the area and six times the first moment of the piece `(x0, y0)`–`(x1, y1)`.
#[inline(always)]
fn piece(acc: &mut (f64, f64), x0: f64, y0: f64, x1: f64, y1: f64) {
    let w = x1 - x0;
    acc.0 += w * (y0 + y1);
    acc.1 += w * (y0 * (2.0 * x0 + x1) + y1 * (x0 + 2.0 * x1));
}

/// `min(line, cap)` with the line from `(x0, y0)` to `(x1, y1)`: one or two pieces.
#[inline(always)]
fn capped(acc: &mut (f64, f64), x0: f64, y0: f64, x1: f64, y1: f64, d: f64) {
    if (y0 - d) * (y1 - d) < 0.0 {
        let x = x0 + (d - y0) / (y1 - y0) * (x1 - x0);
        piece(acc, x0, fmin(y0, d), x, d);
        piece(acc, x, d, x1, fmin(y1, d));
    } else {
        piece(acc, x0, fmin(y0, d), x1, fmin(y1, d));
    }
}

/// MAX accumulation (COG: area and moment only) over cells of at most two lines, each
/// term's activation given as `(scale, cap)` in `src` (scale 0: inactive; the last entry
/// pads cells of one line).
fn pair_cells(pairs: &[Pair], src: &[(f64, f64)]) -> (f64, f64) {
    let mut acc = (0.0, 0.0);
    for p in pairs {
        let (k0, c0) = src[p.t[0] as usize];
        let (k1, c1) = src[p.t[1] as usize];
        let (a, b) = (p.a, p.b);
        match (k0 > 0.0, k1 > 0.0) {
            (false, false) => {}
            (true, false) => capped(&mut acc, a, p.l[0] * k0, b, p.r[0] * k0, c0),
            (false, true) => capped(&mut acc, a, p.l[1] * k1, b, p.r[1] * k1, c1),
            (true, true) => {
                let (l0, r0, l1, r1) = (p.l[0] * k0, p.r[0] * k0, p.l[1] * k1, p.r[1] * k1);
                if (l0 - r0) * (l1 - r1) < 0.0 {
                    // One falling, one rising: the envelope is the falling one up to
                    // where they meet, then the rising one.
                    let ((fl, fr, fc), (gl, gr, gc)) = if l0 > r0 {
                        ((l0, r0, c0), (l1, r1, c1))
                    } else {
                        ((l1, r1, c1), (l0, r0, c0))
                    };
                    falling_rising(&mut acc, a, b, (fl, fr, fc), (gl, gr, gc));
                } else {
                    two_same(&mut acc, a, b, [l0, l1], [r0, r1], [c0, c1]);
                }
            }
        }
    }
    acc
}

/// The envelope over `[a, b]` of a falling capped line `f` and a rising capped line `g`,
/// each `(left, right, cap)`: `f` up to where they meet, then `g`.
#[inline(always)]
fn falling_rising(
    acc: &mut (f64, f64),
    a: f64,
    b: f64,
    (fl, fr, fc): (f64, f64, f64),
    (gl, gr, gc): (f64, f64, f64),
) {
    if fmin(fl, fc) <= fmin(gl, gc) {
        // The rising one is above everywhere.
        capped(acc, a, gl, b, gr, gc);
    } else if fmin(fr, fc) >= fmin(gr, gc) {
        capped(acc, a, fl, b, fr, fc);
    } else {
        // They meet at the level min(crossing of the lines, caps); see where.
        let (dl, dr) = (fl - gl, fr - gr);
        let t_lines = dl / (dl - dr);
        let y_lines = fl + (fr - fl) * t_lines;
        let t = if y_lines <= fmin(fc, gc) {
            t_lines
        } else if fc <= gc {
            (fc - gl) / (gr - gl)
        } else {
            (gc - fl) / (fr - fl)
        };
        let t = fmin(fmax(t, 0.0), 1.0);
        let xm = a + t * (b - a);
        capped(acc, a, fl, xm, fl + (fr - fl) * t, fc);
        capped(acc, xm, gl + (gr - gl) * t, b, gr, gc);
    }
}

/// The envelope of two capped lines that are not one falling and one rising: split
/// where each meets its cap, then at most one crossing per sub-interval.
fn two_same(acc: &mut (f64, f64), a: f64, b: f64, l: [f64; 2], r: [f64; 2], cap: [f64; 2]) {
    let mut ts = [1.0f64; 3];
    let mut ns = 0;
    let mut cross = [f64::NAN; 2];
    for i in 0..2 {
        if (l[i] - cap[i]) * (r[i] - cap[i]) < 0.0 {
            ts[ns] = (cap[i] - l[i]) / (r[i] - l[i]);
            cross[i] = ts[ns];
            ns += 1;
        }
    }
    if ns == 2 && ts[0] > ts[1] {
        ts.swap(0, 1);
    }
    ts[ns] = 1.0;
    let w = b - a;
    let mut ta = 0.0;
    for &tb in &ts[..=ns] {
        if tb <= ta {
            continue;
        }
        let mut ga = [0.0; 2];
        let mut gb = [0.0; 2];
        for i in 0..2 {
            let s = r[i] - l[i];
            ga[i] = fmin(l[i] + s * ta, cap[i]);
            gb[i] = fmin(l[i] + s * tb, cap[i]);
            // Exactly at the cap where the line meets it (see `emit_small`).
            if ta == cross[i] {
                ga[i] = cap[i];
            }
            if tb == cross[i] {
                gb[i] = cap[i];
            }
        }
        let (xa, xb) = (a + ta * w, if tb >= 1.0 { b } else { a + tb * w });
        let (d0, d1) = (ga[0] - ga[1], gb[0] - gb[1]);
        if d0 >= 0.0 && d1 >= 0.0 {
            piece(acc, xa, ga[0], xb, gb[0]);
        } else if d0 <= 0.0 && d1 <= 0.0 {
            piece(acc, xa, ga[1], xb, gb[1]);
        } else {
            // The lines cross inside: the higher one at `xa` first.
            let t = d0 / (d0 - d1);
            let xm = xa + t * (xb - xa);
            let ym = ga[0] + (gb[0] - ga[0]) * t;
            let (f, g) = if d0 > 0.0 { (0, 1) } else { (1, 0) };
            piece(acc, xa, ga[f], xm, ym);
            piece(acc, xm, ym, xb, gb[g]);
        }
        ta = tb;
    }
}

/// MAX accumulation over cells of at most [`SMALL`] lines, each term either clipped
/// (`slot_min`) or scaled (`slot_prod`), never both: every source is `min(line, cap)`
/// with the scaling folded into the line, so a cell needs only stack arrays.
fn small_cells(cells: &Cells, range: &[Cell], src: &[(f64, f64)], sink: &mut Sink<'_>) {
    // Area and moment only: a piece of zero width or height adds exactly 0, so the
    // sink's checks are not needed.
    let mut acc = (0.0, 0.0);
    let mut l = [0.0f64; SMALL];
    let mut r = [0.0f64; SMALL];
    let mut cap = [0.0f64; SMALL];
    for c in range {
        let (a, b) = (c.a, c.b);
        let mut n = 0;
        for line in &cells.lines[c.start as usize..c.end as usize] {
            let (k, cp) = src[line.term as usize];
            if k == 0.0 {
                continue;
            }
            // `cells.small` bounds the lines of a cell.
            l[n] = line.l * k;
            r[n] = line.r * k;
            cap[n] = cp;
            n += 1;
        }
        // Two sources, one falling and one rising (terms that form a partition).
        let opposite = n == 2 && (l[0] - r[0]) * (l[1] - r[1]) < 0.0;
        match n {
            0 => {}
            1 => capped(&mut acc, a, l[0], b, r[0], cap[0]),
            2 if opposite => {
                let (f, g) = if l[0] > r[0] { (0, 1) } else { (1, 0) };
                falling_rising(&mut acc, a, b, (l[f], r[f], cap[f]), (l[g], r[g], cap[g]));
            }
            2 => two_same(&mut acc, a, b, [l[0], l[1]], [r[0], r[1]], [cap[0], cap[1]]),
            _ => {
                // Parameters in (0, 1) where a line crosses its cap, sorted, then 1.
                let mut ts = [1.0f64; SMALL + 1];
                let mut ns = 0;
                // Where each line meets its cap (NaN: nowhere inside).
                let mut cross = [f64::NAN; SMALL];
                for i in 0..n {
                    let (li, ri, ci) = (l[i], r[i], cap[i]);
                    if (li - ci) * (ri - ci) < 0.0 {
                        let t = (ci - li) / (ri - li);
                        cross[i] = t;
                        let mut j = ns;
                        while j > 0 && ts[j - 1] > t {
                            ts[j] = ts[j - 1];
                            j -= 1;
                        }
                        ts[j] = t;
                        ns += 1;
                    }
                }
                ts[ns] = 1.0;
                let w = b - a;
                let mut ta = 0.0;
                let mut ga = [0.0f64; SMALL];
                let mut gb = [0.0f64; SMALL];
                for &tb in &ts[..=ns] {
                    if tb <= ta {
                        continue;
                    }
                    for i in 0..n {
                        let s = r[i] - l[i];
                        ga[i] = fmin(l[i] + s * ta, cap[i]);
                        gb[i] = fmin(l[i] + s * tb, cap[i]);
                        // Exactly at the cap where the line meets it (see `emit_small`).
                        if ta == cross[i] {
                            ga[i] = cap[i];
                        }
                        if tb == cross[i] {
                            gb[i] = cap[i];
                        }
                    }
                    let (xa, xb) = (a + ta * w, if tb >= 1.0 { b } else { a + tb * w });
                    envelope(&ga[..n], &gb[..n], xa, xb, sink);
                    ta = tb;
                }
            }
        }
    }
    sink.area2 += acc.0;
    sink.moment6 += acc.1;
}

/// The cells' pieces for the per-term degrees in `s.slot_min` and `s.slot_prod`.
fn cell_loop(o: &OutputView<'_>, cells: &Cells, s: &mut Scratch, sink: &mut Sink<'_>) {
    let mode = Mode::of(o.accumulation);
    let mut buf = [Src::ZERO; SMALL];
    for c in cells.cells.iter() {
        let lines = &cells.lines[c.start as usize..c.end as usize];
        let mut n = 0;
        for line in lines {
            let t = line.term as usize;
            let (dm, dp) = (s.slot_min[t], s.slot_prod[t]);
            for (clip, d) in [(true, dm), (false, dp)] {
                if d > 0.0 {
                    if n < SMALL {
                        buf[n] = Src {
                            term: t,
                            clip,
                            d,
                            cursor: 0,
                            l: line.l,
                            r: line.r,
                        };
                    }
                    n += 1;
                }
            }
        }
        if n == 0 {
            continue;
        }
        if n <= SMALL {
            emit_small(c.a, c.b, &buf[..n], mode, sink);
            continue;
        }
        s.srcs.clear();
        for line in lines {
            let t = line.term as usize;
            for (clip, d) in [(true, s.slot_min[t]), (false, s.slot_prod[t])] {
                if d > 0.0 {
                    s.srcs.push(Src {
                        term: t,
                        clip,
                        d,
                        cursor: 0,
                        l: line.l,
                        r: line.r,
                    });
                }
            }
        }
        emit_cell(
            c.a,
            c.b,
            &s.srcs,
            mode,
            &mut s.splits,
            &mut s.ga,
            &mut s.gb,
            sink,
        );
    }
}

/// Upper envelope of lines given by their values at `a` and `b`.
fn envelope(ga: &[f64], gb: &[f64], a: f64, b: f64, sink: &mut Sink<'_>) {
    let n = ga.len();
    // Start with the highest line at `a`, ties to the steeper one.
    let mut cur = 0;
    for i in 1..n {
        let better = ga[i] > ga[cur] || (ga[i] == ga[cur] && gb[i] - ga[i] > gb[cur] - ga[cur]);
        if better {
            cur = i;
        }
    }
    let mut t0 = 0.0;
    let w = b - a;
    loop {
        let sc = gb[cur] - ga[cur];
        let mut best = 1.0;
        let mut next = usize::MAX;
        for i in 0..n {
            if i == cur {
                continue;
            }
            let si = gb[i] - ga[i];
            let ds = si - sc;
            if ds > 0.0 {
                let t = (ga[cur] - ga[i]) / ds;
                if t > t0
                    && (t < best || (t == best && next != usize::MAX && si > gb[next] - ga[next]))
                {
                    best = t;
                    next = i;
                }
            }
        }
        let y0 = ga[cur] + sc * t0;
        let y1 = ga[cur] + sc * best;
        sink.push(a + t0 * w, y0, a + best * w, y1);
        if next == usize::MAX || best >= 1.0 {
            break;
        }
        cur = next;
        t0 = best;
    }
}

/// Defuzzifies a list of linear pieces in increasing x.
pub(crate) fn from_pieces(d: Defuzzifier, pieces: &[Piece]) -> Option<f64> {
    match d {
        Defuzzifier::Centroid => {
            let (mut area, mut moment) = (0.0, 0.0);
            for p in pieces {
                let w = p.x1 - p.x0;
                area += w * (p.y0 + p.y1);
                moment += w * (p.y0 * (2.0 * p.x0 + p.x1) + p.y1 * (p.x0 + 2.0 * p.x1));
            }
            // area is twice the area, moment six times the moment
            (area > 0.0).then(|| moment / (3.0 * area))
        }
        Defuzzifier::Bisector => {
            let area: f64 = pieces
                .iter()
                .map(|p| (p.x1 - p.x0) * (p.y0 + p.y1))
                .sum::<f64>()
                * 0.5;
            if area <= 0.0 {
                return None;
            }
            let half = 0.5 * area;
            let mut cum = 0.0;
            for p in pieces {
                let w = p.x1 - p.x0;
                let a = 0.5 * w * (p.y0 + p.y1);
                if cum + a >= half {
                    let r = half - cum;
                    // Area from x0 to x0 + u is y0·u + s·u²/2 with slope s; solve for u in
                    // the cancellation-free form u = 2r / (y0 + √(y0² + 2sr)).
                    let s = (p.y1 - p.y0) / w;
                    let disc = (p.y0 * p.y0 + 2.0 * s * r).max(0.0);
                    let den = p.y0 + disc.sqrt();
                    let u = if den > 0.0 { 2.0 * r / den } else { 0.0 };
                    return Some(p.x0 + u.clamp(0.0, w));
                }
                cum += a;
            }
            pieces.last().map(|p| p.x1)
        }
        Defuzzifier::SmallestOfMaximum
        | Defuzzifier::LargestOfMaximum
        | Defuzzifier::MeanOfMaximum => {
            let sup = pieces.iter().fold(0.0f64, |m, p| m.max(p.y0).max(p.y1));
            if sup <= 0.0 {
                return None;
            }
            // Crossing points are computed, not given, so allow a few ulps below the sup.
            let thr = sup * (1.0 - 8.0 * f64::EPSILON);
            let lm = pieces.iter().find_map(|p| {
                if p.y0 >= thr {
                    Some(p.x0)
                } else if p.y1 >= thr {
                    Some(p.x1)
                } else {
                    None
                }
            });
            let rm = pieces.iter().rev().find_map(|p| {
                if p.y1 >= thr {
                    Some(p.x1)
                } else if p.y0 >= thr {
                    Some(p.x0)
                } else {
                    None
                }
            });
            let (lm, rm) = (lm?, rm?);
            Some(match d {
                Defuzzifier::SmallestOfMaximum => lm,
                Defuzzifier::LargestOfMaximum => rm,
                _ => 0.5 * (lm + rm),
            })
        }
        Defuzzifier::WeightedAverage | Defuzzifier::WeightedSum => None,
    }
}

/// Composite midpoint rule with `resolution` cells over `[lo, hi]`.
fn numeric(o: &OutputView<'_>, acts: &[Act], s: &mut Scratch) -> Option<f64> {
    let n = o.resolution;
    let h = (o.hi - o.lo) / n as f64;
    let sum = o.accumulation.is_sum();
    let bounded = o.accumulation == SNorm::BoundedSum;
    s.samples.clear();
    for i in 0..n {
        let x = o.lo + (i as f64 + 0.5) * h;
        let mut acc = 0.0;
        for a in acts {
            let mut m = o.terms[a.term as usize].eval(x);
            let hedges = o.hedges(a);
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
        if bounded {
            acc = acc.min(1.0);
        }
        s.samples.push(acc);
    }
    let f = &s.samples;
    match o.defuzzifier {
        Defuzzifier::Centroid => {
            let (mut a, mut m) = (0.0, 0.0);
            for (i, &y) in f.iter().enumerate() {
                a += y;
                m += y * (o.lo + (i as f64 + 0.5) * h);
            }
            (a > 0.0).then(|| (m / a).clamp(o.lo, o.hi))
        }
        Defuzzifier::Bisector => {
            let total: f64 = f.iter().sum();
            if total <= 0.0 {
                return None;
            }
            let half = 0.5 * total;
            let mut cum = 0.0;
            for (i, &y) in f.iter().enumerate() {
                if cum + y >= half && y > 0.0 {
                    return Some(o.lo + (i as f64 + (half - cum) / y) * h);
                }
                cum += y;
            }
            Some(o.hi)
        }
        _ => {
            let sup = f.iter().fold(0.0f64, |m, &y| m.max(y));
            if sup <= 0.0 {
                return None;
            }
            let lm = f.iter().position(|&y| y == sup)?;
            let rm = f.iter().rposition(|&y| y == sup)?;
            let x = |i: usize| o.lo + (i as f64 + 0.5) * h;
            Some(match o.defuzzifier {
                Defuzzifier::SmallestOfMaximum => x(lm),
                Defuzzifier::LargestOfMaximum => x(rm),
                _ => 0.5 * (x(lm) + x(rm)),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pc(x0: f64, y0: f64, x1: f64, y1: f64) -> Piece {
        Piece { x0, y0, x1, y1 }
    }

    #[test]
    fn centroid_of_triangle() {
        let p = [pc(0.0, 0.0, 1.0, 1.0), pc(1.0, 1.0, 4.0, 0.0)];
        let c = from_pieces(Defuzzifier::Centroid, &p).unwrap();
        assert!((c - 5.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn bisector_splits_area() {
        let p = [pc(0.0, 0.0, 2.0, 1.0)];
        // area 1; F(u) = u²/4 = 0.5 → u = √2
        let b = from_pieces(Defuzzifier::Bisector, &p).unwrap();
        assert!((b - 2f64.sqrt()).abs() < 1e-14);
    }

    #[test]
    fn maxima_on_plateau() {
        let p = [
            pc(0.0, 0.0, 1.0, 0.5),
            pc(1.0, 0.5, 3.0, 0.5),
            pc(3.0, 0.5, 4.0, 0.0),
        ];
        assert_eq!(from_pieces(Defuzzifier::SmallestOfMaximum, &p), Some(1.0));
        assert_eq!(from_pieces(Defuzzifier::LargestOfMaximum, &p), Some(3.0));
        assert_eq!(from_pieces(Defuzzifier::MeanOfMaximum, &p), Some(2.0));
    }

    #[test]
    fn tiny_caps_keep_relative_precision() {
        // A line rising from 0 on [0.5, 1] clipped at a tiny cap: its crossing rounds onto
        // the cell's left end, where the value must be the cap, not the line's 0 (that
        // would halve the area). A second, zero source avoids the one-source shortcut.
        let d = 1e-30;
        let src = |l: f64, r: f64| Src {
            term: 0,
            clip: true,
            d,
            cursor: 0,
            l,
            r,
        };
        let mut out = Vec::new();
        let mut sink = Sink::new(&mut out, false);
        emit_small(
            0.5,
            1.0,
            &[src(0.0, 1.0), src(0.0, 0.0)],
            Mode::Max,
            &mut sink,
        );
        // Exact: the rectangle of height d on [0.5, 1].
        assert!((sink.area2 / d - 1.0).abs() < 1e-12, "area {}", sink.area2);
        let c = sink.centroid().unwrap();
        assert!((c - 0.75).abs() < 1e-12, "centroid {c}");
    }

    #[test]
    fn envelope_switches_at_crossing() {
        let mut out = Vec::new();
        // y = t and y = 1 - t on [0, 2]: crossing at x = 1
        envelope(
            &[0.0, 1.0],
            &[1.0, 0.0],
            0.0,
            2.0,
            &mut Sink::new(&mut out, true),
        );
        assert_eq!(out.len(), 2);
        assert!((out[0].x1 - 1.0).abs() < 1e-15);
        assert!((out[0].y1 - 0.5).abs() < 1e-15);
    }
}
