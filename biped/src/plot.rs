//! Figures of a run (the paper's Figures 9a, 9b and 10, a stick-figure strip and an animated
//! SVG) and generic line and map plots for sweeps. Every figure is written as SVG and PNG,
//! each completely or not at all. Text is drawn with an embedded DejaVu Sans font
//! (`assets/DejaVuSans.ttf`, its licence beside it), so no system font library is needed.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{Error, Result};
use crate::trajectory::{write_atomic, Trajectory};

type DrawResult = std::result::Result<(), Box<dyn std::error::Error>>;

const FONT: &str = "sans-serif";
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

fn ensure_font() {
    static ONCE: OnceLock<bool> = OnceLock::new();
    ONCE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
}

/// Colours of joints 1..6 (and of series in general).
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Colour index of black reference lines.
const REF_BLACK: usize = usize::MAX;

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// Something that can draw itself on any plotters backend.
pub trait Figure {
    /// Pixel size (width, height).
    fn size(&self) -> (u32, u32) {
        (900, 600)
    }
    /// Draws onto `root`.
    ///
    /// # Errors
    /// Drawing errors of the backend.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static;
}

/// Renders `fig` to `dir/stem.svg` and `dir/stem.png`, returning both paths.
///
/// # Errors
/// [`Error::Plot`] or [`Error::Io`] if drawing or writing fails; no file is left half-written.
pub fn save<F: Figure>(fig: &F, dir: &Path, stem: &str) -> Result<[PathBuf; 2]> {
    ensure_font();
    let (w, h) = fig.size();
    let draw_err = |e: Box<dyn std::error::Error>| Error::Plot {
        figure: stem.to_string(),
        message: e.to_string(),
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(Box::new(e)))?;
    }
    let mut rgb = vec![0u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        fig.draw(&root).map_err(draw_err)?;
        root.present().map_err(|e| draw_err(Box::new(e)))?;
    }
    let png = encode_png(&rgb, w, h).map_err(|e| Error::Plot {
        figure: stem.to_string(),
        message: e.to_string(),
    })?;
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    write_atomic(&svg_path, svg.as_bytes()).map_err(|source| Error::Io {
        path: svg_path.clone(),
        source,
    })?;
    write_atomic(&png_path, &png).map_err(|source| Error::Io {
        path: png_path.clone(),
        source,
    })?;
    Ok([svg_path, png_path])
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> std::result::Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

fn range_of(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    let p = (hi - lo) * pad;
    (lo - p, hi + p)
}

/// Draws a time-series panel: `series` are (label, colour index, values per sample), and
/// `refs` horizontal dashed reference lines (label, colour index, value).
#[allow(clippy::too_many_arguments)]
fn time_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    traj: &Trajectory,
    caption: &str,
    y_label: &str,
    series: &[(String, usize, Vec<f64>)],
    refs: &[(String, usize, f64)],
    y_range: Option<(f64, f64)>,
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let t0 = traj.samples.first().map_or(0.0, |s| s.t);
    let t1 = traj.samples.last().map_or(1.0, |s| s.t).max(t0 + 1e-9);
    let (lo, hi) = y_range.unwrap_or_else(|| {
        range_of(
            series
                .iter()
                .flat_map(|s| s.2.iter().copied())
                .chain(refs.iter().map(|r| r.2)),
            0.05,
        )
    });
    let mut chart = ChartBuilder::on(area)
        .caption(caption, (FONT, 20))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, lo..hi)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(y_label)
        .label_style((FONT, 14))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for (label, ci, ys) in series {
        let c = color(*ci);
        chart
            .draw_series(LineSeries::new(
                traj.samples.iter().zip(ys).map(|(s, y)| (s.t, *y)),
                c.stroke_width(2),
            ))?
            .label(label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    for (label, ci, v) in refs {
        // Reference lines are drawn on top of the curves, so once a joint has converged its
        // desired value stays visible: black unless a colour is asked for.
        let c = if *ci == REF_BLACK {
            RGBColor(40, 40, 40)
        } else {
            color(*ci)
        };
        let series = DashedLineSeries::new(vec![(t0, *v), (t1, *v)], 4, 4, c.stroke_width(1));
        let anno = chart.draw_series(series)?;
        if !label.is_empty() {
            anno.label(label.as_str()).legend(move |(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 8, y), (x + 12, y), (x + 20, y)],
                    c.stroke_width(1),
                )
            });
        }
    }
    chart
        .configure_series_labels()
        .label_font((FONT, 13))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// Figure 9a: q3 and q4 (top) and all six joint angles (bottom), desired values dashed.
pub struct AnglesFigure<'a>(pub &'a Trajectory);

impl Figure for AnglesFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 900)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let tr = self.0;
        root.fill(&WHITE)?;
        let (top, bottom) = root.split_vertically(380);
        let col = |i: usize| tr.samples.iter().map(|s| s.q[i]).collect::<Vec<_>>();
        let hips: Vec<_> = [2, 3]
            .iter()
            .map(|&i| (format!("q{}", i + 1), i, col(i)))
            .collect();
        let hip_refs = vec![
            ("q3, q4 desired".to_string(), REF_BLACK, tr.q_des[2]),
            (String::new(), REF_BLACK, tr.q_des[3]),
        ];
        time_panel(
            &top,
            tr,
            &format!("Figure 9a: hip angles q3, q4 ({})", tr.name),
            "angle (rad)",
            &hips,
            &hip_refs,
            None,
        )?;
        let all: Vec<_> = (0..6).map(|i| (format!("q{}", i + 1), i, col(i))).collect();
        let refs: Vec<_> = (0..6)
            .map(|i| {
                (
                    if i == 0 {
                        "desired".to_string()
                    } else {
                        String::new()
                    },
                    REF_BLACK,
                    tr.q_des[i],
                )
            })
            .collect();
        time_panel(
            &bottom,
            tr,
            "all joint angles (desired dashed)",
            "angle (rad)",
            &all,
            &refs,
            None,
        )
    }
}

/// Figure 9b: the six joint torques with the ±Tmax limits.
pub struct TorquesFigure<'a>(pub &'a Trajectory);

impl Figure for TorquesFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let tr = self.0;
        root.fill(&WHITE)?;
        let series: Vec<_> = (0..6)
            .map(|i| {
                (
                    format!("tau{}", i + 1),
                    i,
                    tr.samples.iter().map(|s| s.tau[i]).collect(),
                )
            })
            .collect();
        let refs = vec![
            ("+-Tmax".to_string(), 3, tr.tmax),
            (String::new(), 3, -tr.tmax),
        ];
        let m = 1.15 * tr.tmax;
        time_panel(
            root,
            tr,
            &format!("Figure 9b: joint torques ({})", tr.name),
            "torque (N m)",
            &series,
            &refs,
            Some((-m, m)),
        )
    }
}

/// Figure 10: the strategy shares of the HLC.
pub struct SharesFigure<'a>(pub &'a Trajectory);

impl Figure for SharesFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 450)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let tr = self.0;
        root.fill(&WHITE)?;
        let s = &tr.samples;
        let series = vec![
            ("zero".to_string(), 0, s.iter().map(|p| p.p_zero).collect()),
            (
                "ankle".to_string(),
                1,
                s.iter().map(|p| p.p_ankle).collect(),
            ),
            ("hip".to_string(), 2, s.iter().map(|p| p.p_hip).collect()),
        ];
        time_panel(
            root,
            tr,
            &format!("Figure 10: strategy shares ({})", tr.name),
            "share",
            &series,
            &[],
            Some((-0.02, 1.05)),
        )
    }
}

/// Sample indices at (about) the given times.
fn indices_at(tr: &Trajectory, times: &[f64]) -> Vec<usize> {
    let mut out: Vec<usize> = times
        .iter()
        .filter_map(|&t| {
            let i = tr.samples.partition_point(|s| s.t < t - 1e-12);
            (i < tr.samples.len()).then_some(i)
        })
        .collect();
    out.dedup();
    out
}

/// Times shown by the stick-figure strip for a run of `duration` seconds.
fn strip_times(duration: f64) -> Vec<f64> {
    let mut t: Vec<f64> = [0.0, 0.1, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 7.5, 10.0]
        .into_iter()
        .filter(|&t| t < duration - 1e-9)
        .collect();
    t.push(duration);
    t
}

/// Stick figures of the posture at several instants, side by side.
pub struct StripFigure<'a>(pub &'a Trajectory);

impl Figure for StripFigure<'_> {
    fn size(&self) -> (u32, u32) {
        let n = strip_times(self.0.duration()).len() as u32;
        (160 * n + 40, 360)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        let tr = self.0;
        let t0 = tr.samples.first().map_or(0.0, |s| s.t);
        let times: Vec<f64> = strip_times(tr.duration())
            .into_iter()
            .map(|t| t + t0)
            .collect();
        let idx = indices_at(tr, &times);
        root.fill(&WHITE)?;
        let g = &tr.geometry;
        let width = (g.support[1] - g.support[0]).max(0.3) + 0.15;
        let n = idx.len().max(1) as f64;
        let y_lo = g.support[0] - 0.05;
        let height = 2.0 * (g.a1 + g.a2) + g.a_g;
        let mut chart = ChartBuilder::on(root)
            .caption(format!("postures over time ({})", tr.name), (FONT, 20))
            .margin(10)
            .build_cartesian_2d(y_lo..y_lo + n * width, -0.05..height)?;
        for (k, &i) in idx.iter().enumerate() {
            let s = &tr.samples[i];
            let off = k as f64 * width;
            let p = g.points(&s.q);
            // Ground and the support area.
            chart.draw_series(std::iter::once(PathElement::new(
                vec![
                    (off + g.support[0] - 0.03, 0.0),
                    (off + g.support[1] + 0.03, 0.0),
                ],
                BLACK.stroke_width(1),
            )))?;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(off + g.support[0], -0.012), (off + g.support[1], 0.0)],
                RGBColor(200, 200, 200).filled(),
            )))?;
            let xy = |j: usize| (off + p[j][1], p[j][0]);
            chart.draw_series(std::iter::once(PathElement::new(
                (0..5).map(xy).collect::<Vec<_>>(),
                color(0).stroke_width(3),
            )))?;
            chart.draw_series(std::iter::once(PathElement::new(
                vec![xy(2), xy(5)],
                color(3).stroke_width(4),
            )))?;
            chart.draw_series((0..5).map(|j| Circle::new(xy(j), 3, BLACK.filled())))?;
            chart.draw_series(std::iter::once(Circle::new(xy(5), 6, color(3).filled())))?;
            // Vertical through G's horizontal position, to judge it against the support area.
            chart.draw_series(DashedLineSeries::new(
                vec![(off + s.g_y, 0.0), (off + s.g_y, p[5][0])],
                3,
                3,
                RGBColor(120, 120, 120).stroke_width(1),
            ))?;
            chart.draw_series(std::iter::once(Text::new(
                format!("t = {:.2} s", s.t),
                (off + g.support[0], height - 0.02),
                (FONT, 14),
            )))?;
        }
        Ok(())
    }
}

/// An animated SVG (SMIL) of the recovery, looping, in real time.
///
/// # Errors
/// [`Error::Plot`] for an empty trajectory.
pub fn animated_svg(tr: &Trajectory, frame_dt: f64) -> Result<String> {
    if tr.samples.is_empty() {
        return Err(Error::Plot {
            figure: "recovery".into(),
            message: "no samples to animate".into(),
        });
    }
    let g = &tr.geometry;
    let t0 = tr.samples[0].t;
    let dur = tr.duration().max(frame_dt);
    let n = ((dur / frame_dt).round() as usize).max(1);
    let times: Vec<f64> = (0..=n).map(|k| t0 + k as f64 * dur / n as f64).collect();
    let idx = indices_at(tr, &times);
    let (w, h) = (480.0, 520.0);
    let y_lo = g.support[0] - 0.1;
    let y_hi = g.support[1] + 0.1;
    let height = 2.0 * (g.a1 + g.a2) + g.a_g + 0.05;
    let scale = (w / (y_hi - y_lo)).min((h - 60.0) / height);
    let px = |p: [f64; 2]| ((p[1] - y_lo) * scale, h - 30.0 - p[0] * scale);
    let mut legs = Vec::with_capacity(idx.len());
    let mut trunk = Vec::with_capacity(idx.len());
    for &i in &idx {
        let p = g.points(&tr.samples[i].q);
        let mut s = String::new();
        for q in &p[..5] {
            let (x, y) = px(*q);
            let _ = write!(s, "{x:.1},{y:.1} ");
        }
        legs.push(s.trim_end().to_string());
        let (a, b) = (px(p[2]), px(p[5]));
        trunk.push((a, b));
    }
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
    );
    let _ = writeln!(svg, r#"<rect width="100%" height="100%" fill="white"/>"#);
    let (gx0, gy) = px([0.0, g.support[0]]);
    let (gx1, _) = px([0.0, g.support[1]]);
    let _ = writeln!(
        svg,
        r##"<rect x="{gx0:.1}" y="{gy:.1}" width="{:.1}" height="6" fill="#c8c8c8"/>"##,
        gx1 - gx0
    );
    let _ = writeln!(
        svg,
        r#"<text x="10" y="20" font-family="DejaVu Sans, sans-serif" font-size="14">{} — recovery, {:.2} s, looping</text>"#,
        xml_escape(&tr.name),
        dur
    );
    let d = format!("{dur:.3}s");
    let _ = writeln!(
        svg,
        r##"<polyline fill="none" stroke="#1f77b4" stroke-width="4" stroke-linejoin="round" points="{}"><animate attributeName="points" dur="{d}" repeatCount="indefinite" calcMode="discrete" values="{}"/></polyline>"##,
        legs[0],
        legs.join(";")
    );
    let (a0, b0) = trunk[0];
    let _ = writeln!(
        svg,
        r##"<line stroke="#d62728" stroke-width="5" x1="{:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}">"##,
        a0.0, a0.1, b0.0, b0.1
    );
    for (k, attr) in ["x1", "y1", "x2", "y2"].iter().enumerate() {
        let vals: Vec<String> = trunk
            .iter()
            .map(|(a, b)| format!("{:.1}", [a.0, a.1, b.0, b.1][k]))
            .collect();
        let _ = writeln!(
            svg,
            r#"<animate attributeName="{attr}" dur="{d}" repeatCount="indefinite" calcMode="discrete" values="{}"/>"#,
            vals.join(";")
        );
    }
    let _ = writeln!(svg, "</line>\n</svg>");
    Ok(svg)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// A generic line plot (sweeps): several labelled series of (x, y) points.
pub struct LinePlot {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// (label, points).
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

impl Figure for LinePlot {
    fn size(&self) -> (u32, u32) {
        (800, 500)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        let (x0, x1) = range_of(
            self.series.iter().flat_map(|s| s.1.iter().map(|p| p.0)),
            0.02,
        );
        let (y0, y1) = range_of(
            self.series.iter().flat_map(|s| s.1.iter().map(|p| p.1)),
            0.08,
        );
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, (FONT, 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FONT, 14))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()?;
        for (k, (label, pts)) in self.series.iter().enumerate() {
            let c = color(k);
            let finite: Vec<(f64, f64)> = pts.iter().copied().filter(|p| p.1.is_finite()).collect();
            chart
                .draw_series(LineSeries::new(finite.iter().copied(), c.stroke_width(2)))?
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                });
            chart.draw_series(finite.iter().map(|&p| Circle::new(p, 3, c.filled())))?;
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()?;
        Ok(())
    }
}

/// A map of a scalar over a regular 2-D grid (sweeps over two parameters). Cells with a
/// non-finite value (e.g. "never settled") are drawn hatched grey.
pub struct MapPlot {
    /// Title.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// Colour bar label.
    pub z_label: String,
    /// Grid values along x (ascending).
    pub xs: Vec<f64>,
    /// Grid values along y (ascending).
    pub ys: Vec<f64>,
    /// `z[iy][ix]`.
    pub z: Vec<Vec<f64>>,
}

fn cell_edges(v: &[f64], i: usize) -> (f64, f64) {
    let h = |a: f64, b: f64| 0.5 * (b - a);
    let left = if i > 0 {
        h(v[i - 1], v[i])
    } else if v.len() > 1 {
        h(v[0], v[1])
    } else {
        0.5
    };
    let right = if i + 1 < v.len() {
        h(v[i], v[i + 1])
    } else {
        left
    };
    (v[i] - left, v[i] + right)
}

fn viridis(x: f64) -> RGBColor {
    // A 5-stop approximation of viridis: perceptually ordered and colour-blind safe.
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let x = x.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let m = |p: f64, q: f64| (p + f * (q - p)).round() as u8;
    RGBColor(m(a.0, b.0), m(a.1, b.1), m(a.2, b.2))
}

impl Figure for MapPlot {
    fn size(&self) -> (u32, u32) {
        (860, 600)
    }
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult
    where
        DB::ErrorType: 'static,
    {
        root.fill(&WHITE)?;
        if self.xs.is_empty() || self.ys.is_empty() {
            return Ok(());
        }
        let (main, bar) = root.split_horizontally(760);
        let (x0, _) = cell_edges(&self.xs, 0);
        let (_, x1) = cell_edges(&self.xs, self.xs.len() - 1);
        let (y0, _) = cell_edges(&self.ys, 0);
        let (_, y1) = cell_edges(&self.ys, self.ys.len() - 1);
        let (z0, z1) = range_of(self.z.iter().flatten().copied(), 0.0);
        let norm = |z: f64| if z1 > z0 { (z - z0) / (z1 - z0) } else { 0.5 };
        let mut chart = ChartBuilder::on(&main)
            .caption(&self.title, (FONT, 20))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style((FONT, 14))
            .draw()?;
        for (iy, row) in self.z.iter().enumerate().take(self.ys.len()) {
            for (ix, &z) in row.iter().enumerate().take(self.xs.len()) {
                let (a, b) = cell_edges(&self.xs, ix);
                let (c, d) = cell_edges(&self.ys, iy);
                let style = if z.is_finite() {
                    viridis(norm(z)).filled()
                } else {
                    RGBColor(200, 200, 200).filled()
                };
                chart.draw_series(std::iter::once(Rectangle::new([(a, c), (b, d)], style)))?;
                if !z.is_finite() {
                    chart.draw_series(std::iter::once(PathElement::new(
                        vec![(a, c), (b, d)],
                        RGBColor(120, 120, 120).stroke_width(1),
                    )))?;
                }
            }
        }
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(50)
            .margin_bottom(50)
            .y_label_area_size(45)
            .build_cartesian_2d(0.0..1.0, z0..z1.max(z0 + 1e-9))?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .y_desc(self.z_label.as_str())
            .label_style((FONT, 12))
            .draw()?;
        let steps = 64;
        cb.draw_series((0..steps).map(|k| {
            let a = z0 + (z1 - z0) * k as f64 / steps as f64;
            let b = z0 + (z1 - z0) * (k + 1) as f64 / steps as f64;
            Rectangle::new(
                [(0.0, a), (1.0, b)],
                viridis(k as f64 / (steps - 1) as f64).filled(),
            )
        }))?;
        Ok(())
    }
}

/// Writes every figure of a run into `dir`: `fig9a`, `fig9b`, `fig10`, `postures`
/// (SVG + PNG each) and `recovery.svg` (animated). Returns the paths written.
///
/// # Errors
/// [`Error::Plot`] or [`Error::Io`] on the first failure.
pub fn run_figures(tr: &Trajectory, dir: &Path) -> Result<Vec<PathBuf>> {
    if tr.samples.is_empty() {
        return Err(Error::Plot {
            figure: tr.name.clone(),
            message: "no samples to plot".into(),
        });
    }
    let mut out = Vec::new();
    out.extend(save(&AnglesFigure(tr), dir, "fig9a")?);
    out.extend(save(&TorquesFigure(tr), dir, "fig9b")?);
    out.extend(save(&SharesFigure(tr), dir, "fig10")?);
    out.extend(save(&StripFigure(tr), dir, "postures")?);
    let svg = animated_svg(tr, 0.02)?;
    let p = dir.join("recovery.svg");
    write_atomic(&p, svg.as_bytes()).map_err(|source| Error::Io {
        path: p.clone(),
        source,
    })?;
    out.push(p);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::{Geometry, Sample};

    pub(crate) fn synthetic(duration: f64) -> Trajectory {
        let l = 2.0 * 0.45 * 17f64.to_radians().sin();
        let beta = 17f64.to_radians();
        let q_des = [beta, 0.0, -beta, -beta, 0.0, beta];
        let q0: [f64; 6] = [-20f64, 65.0, -90.0, 40.0, -45.0, 50.0].map(f64::to_radians);
        let samples = (0..=(duration * 1000.0) as usize)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let f = (-2.0 * t).exp();
                let mut q = [0.0; 6];
                let mut tau = [0.0; 6];
                for j in 0..6 {
                    q[j] = q_des[j] + (q0[j] - q_des[j]) * f;
                    tau[j] = (1.24 * (q_des[j] - q[j]) * 4.0).clamp(-1.24, 1.24);
                }
                let p_hip = (0.23 - t).max(0.0);
                let p_zero = (t / 1.2).min(0.74);
                Sample {
                    t,
                    q,
                    tau,
                    p_hip,
                    p_zero,
                    p_ankle: 1.0 - p_hip - p_zero,
                    g_y: -0.02 * f,
                    ..Sample::default()
                }
            })
            .collect();
        Trajectory {
            name: "synthetic".into(),
            geometry: Geometry {
                a1: 0.225,
                a2: 0.225,
                a_g: 0.15,
                l,
                support: [-0.1125, l + 0.05625],
                support_foot: [-0.1125, 0.05625],
            },
            q_des,
            tmax: 1.24,
            samples,
        }
    }

    #[test]
    fn every_run_figure_is_written_as_svg_and_png() {
        let dir = std::env::temp_dir().join(format!("biped-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let tr = synthetic(2.0);
        let files = run_figures(&tr, &dir).expect("figures");
        assert_eq!(files.len(), 9);
        for f in &files {
            let bytes = std::fs::read(f).expect("written");
            if f.extension().is_some_and(|e| e == "png") {
                assert_eq!(&bytes[1..4], b"PNG");
                // Text was rasterised with the embedded font: the image is not blank white.
                assert!(
                    bytes.len() > 5_000,
                    "{} is {} bytes",
                    f.display(),
                    bytes.len()
                );
            } else {
                let s = String::from_utf8(bytes).expect("svg text");
                assert!(s.starts_with("<svg"), "{}", f.display());
            }
        }
        let anim = std::fs::read_to_string(dir.join("recovery.svg")).expect("anim");
        assert!(anim.contains("<animate attributeName=\"points\""));
        let fig9a = std::fs::read_to_string(dir.join("fig9a.svg")).expect("svg");
        assert!(fig9a.contains("Figure 9a"));
        if std::env::var_os("BIPED_KEEP_PLOTS").is_none() {
            let _ = std::fs::remove_dir_all(&dir);
        }
    }

    #[test]
    fn sweep_plots_render_with_missing_values() {
        let dir = std::env::temp_dir().join(format!("biped-plot-sweep-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let lp = LinePlot {
            title: "settle".into(),
            x_label: "mu".into(),
            y_label: "s".into(),
            series: vec![("a".into(), vec![(1.0, 1.0), (2.0, f64::NAN), (3.0, 2.0)])],
        };
        save(&lp, &dir, "line").expect("line plot");
        let mp = MapPlot {
            title: "map".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            z_label: "z".into(),
            xs: vec![0.0, 1.0, 2.0],
            ys: vec![0.0, 0.5],
            z: vec![vec![1.0, 2.0, f64::NAN], vec![3.0, 4.0, 5.0]],
        };
        save(&mp, &dir, "map").expect("map plot");
        assert!(dir.join("map.png").exists() && dir.join("line.svg").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
