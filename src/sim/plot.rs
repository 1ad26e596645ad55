//! PNG plots of one simulated attempt, like the paper's figures.
//!
//! Four panels over the time since the stand-up command, with the motion's phases marked:
//! (a) the planned right sole (x, z in the base frame, and its pitch) and (a′) the planned right
//! hand (x, z relative to the shoulder), as in Fig. 2/3; (b) the right leg's hip pitch, knee and
//! ankle pitch, goal (dashed) against measured (solid), as in Fig. 7; (c) the torso's fused pitch
//! (and roll) below.
//!
//! Text is drawn with DejaVu Sans, compiled into the binary from `assets/fonts/` and registered
//! with plotters' `ab_glyph` renderer at run time, so plotting needs no system fonts.
//!
//! Units on the plots: cm, deg, s. Not real-time.

use std::ops::Range;
use std::path::Path;
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use super::scenario::TraceRow;
use crate::joints::Role;

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The font family the plots ask for.
const FAMILY: &str = "sans-serif";
/// Image size, px.
const SIZE: (u32, u32) = (1400, 1700);
/// Most points drawn per line (the trace is decimated above this).
const MAX_POINTS: usize = 1400;
/// Width of the legend column right of each plot, px.
const LEGEND_W: u32 = 190;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(230, 110, 0);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const PURPLE: RGBColor = RGBColor(148, 80, 189);
const GREY: RGBColor = RGBColor(150, 150, 150);

fn font_ready() -> Result<(), String> {
    static READY: OnceLock<bool> = OnceLock::new();
    let ok = *READY.get_or_init(|| register_font(FAMILY, FontStyle::Normal, FONT_TTF).is_ok());
    if ok {
        Ok(())
    } else {
        Err("the bundled font assets/fonts/DejaVuSans.ttf could not be read".into())
    }
}

/// Draws `trace` (one attempt, see the module docs) as a PNG at `path`, titled `title`.
pub fn plot(trace: &[TraceRow], title: &str, path: &Path) -> Result<(), String> {
    if trace.is_empty() {
        return Err("nothing to plot: the trace is empty".into());
    }
    font_ready()?;
    let step = trace.len().div_ceil(MAX_POINTS).max(1);
    let rows: Vec<&TraceRow> = trace
        .iter()
        .step_by(step)
        .chain(
            trace
                .last()
                .filter(|_| !(trace.len() - 1).is_multiple_of(step)),
        )
        .collect();
    let t0 = rows.first().map_or(0.0, |r| r.t_s);
    let t1 = rows.last().map_or(1.0, |r| r.t_s).max(t0 + 1e-3);
    let phases = phase_starts(trace);
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());

    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, (FAMILY, 30).into_font())
        .map_err(|e| err(&e))?;
    let panels = root.split_evenly((4, 1));
    let ctx = Ctx {
        rows: &rows,
        t: t0..t1,
        phases: &phases,
    };

    ctx.foot_panel(
        &panels[0],
        |r| 100.0 * r.r_sole_target.x_m,
        |r| 100.0 * r.r_sole_target.z_m,
    )
    .map_err(|e| err(&e))?;
    ctx.panel(
        &panels[1],
        "(a) Right hand target: relative to the shoulder",
        "position [cm]",
        &[
            Line::solid("x", BLUE, Box::new(|r| 100.0 * r.r_hand_target.x_m)),
            Line::solid("z", ORANGE, Box::new(|r| 100.0 * r.r_hand_target.z_m)),
        ],
        &[],
    )
    .map_err(|e| err(&e))?;
    let mut joints = Vec::new();
    for (role, name, color) in [
        (Role::RHipPitch, "hip pitch", BLUE),
        (Role::RKnee, "knee", ORANGE),
        (Role::RAnklePitch, "ankle pitch", GREEN),
    ] {
        joints.push(Line::solid(
            name,
            color,
            Box::new(move |r: &TraceRow| r.measured_rad[role].to_degrees()),
        ));
        joints.push(Line::dashed(
            color,
            Box::new(move |r: &TraceRow| r.goals_rad[role].to_degrees()),
        ));
    }
    ctx.panel(
        &panels[2],
        "(b) Right leg joints: goal (dashed) and measured (solid)",
        "angle [deg]",
        &joints,
        &[
            Entry::solid("measured", BLACK),
            Entry {
                label: "goal",
                color: BLACK,
                dashed: true,
            },
        ],
    )
    .map_err(|e| err(&e))?;
    ctx.panel(
        &panels[3],
        "(c) Torso fused angles",
        "angle [deg]",
        &[
            Line::solid(
                "fused pitch",
                PURPLE,
                Box::new(|r: &TraceRow| r.fused_pitch_rad.to_degrees()),
            ),
            Line::dashed(GREY, Box::new(|r: &TraceRow| r.fused_roll_rad.to_degrees()))
                .labelled("fused roll"),
        ],
        &[],
    )
    .map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// Where each phase starts: (time, name), the first at the trace start.
fn phase_starts(trace: &[TraceRow]) -> Vec<(f64, &'static str)> {
    let mut out: Vec<(f64, &'static str)> = Vec::new();
    for r in trace {
        if out.last().is_none_or(|(_, p)| *p != r.phase) {
            out.push((r.t_s, r.phase));
        }
    }
    out
}

type Series = Box<dyn Fn(&TraceRow) -> f64>;

/// One line of a panel.
struct Line {
    label: Option<&'static str>,
    color: RGBColor,
    dashed: bool,
    value: Series,
}

impl Line {
    fn solid(label: &'static str, color: RGBColor, value: Series) -> Line {
        Line {
            label: Some(label),
            color,
            dashed: false,
            value,
        }
    }

    fn dashed(color: RGBColor, value: Series) -> Line {
        Line {
            label: None,
            color,
            dashed: true,
            value,
        }
    }

    fn labelled(mut self, label: &'static str) -> Line {
        self.label = Some(label);
        self
    }
}

/// What every panel shares.
struct Ctx<'a> {
    rows: &'a [&'a TraceRow],
    t: Range<f64>,
    phases: &'a [(f64, &'static str)],
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;
type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

impl Ctx<'_> {
    fn points(&self, f: &dyn Fn(&TraceRow) -> f64) -> Vec<(f64, f64)> {
        self.rows
            .iter()
            .map(|r| (r.t_s, f(r)))
            .filter(|(_, v)| v.is_finite())
            .collect()
    }

    /// A panel with lines `lines` on one y axis, and `extra` legend entries after theirs.
    fn panel(
        &self,
        area: &Area<'_>,
        caption: &str,
        y_desc: &str,
        lines: &[Line],
        extra: &[Entry],
    ) -> DrawResult<()> {
        let data: Vec<Vec<(f64, f64)>> = lines.iter().map(|l| self.points(&*l.value)).collect();
        let y = range(data.iter().flatten().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FAMILY, 22))
            .margin(12)
            .margin_right(LEGEND_W + 20)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(self.t.clone(), y.clone())?;
        mesh(&mut chart, y_desc)?;
        self.draw_phases(&mut chart, &y)?;
        for (line, pts) in lines.iter().zip(data) {
            if line.dashed {
                chart.draw_series(DashedLineSeries::new(pts, 7, 5, line.color.stroke_width(2)))?;
            } else {
                chart.draw_series(LineSeries::new(pts, line.color.stroke_width(2)))?;
            }
        }
        let mut entries: Vec<Entry> = lines
            .iter()
            .filter_map(|l| {
                l.label.map(|label| Entry {
                    label,
                    color: l.color,
                    dashed: l.dashed,
                })
            })
            .collect();
        entries.extend_from_slice(extra);
        draw_legend(area, &entries)
    }

    /// Panel (a): right sole x and z (cm) on the left axis, its pitch (deg) on the right.
    fn foot_panel(
        &self,
        area: &Area<'_>,
        x: impl Fn(&TraceRow) -> f64,
        z: impl Fn(&TraceRow) -> f64,
    ) -> DrawResult<()> {
        let xs = self.points(&x);
        let zs = self.points(&z);
        let pitch = self.points(&|r: &TraceRow| r.r_sole_target.pitch_rad.to_degrees());
        let y = range(xs.iter().chain(&zs).map(|p| p.1));
        let y2 = range(pitch.iter().map(|p| p.1));
        let mut chart = ChartBuilder::on(area)
            .caption(
                "(a) Right foot target: sole in the base frame",
                (FAMILY, 22),
            )
            .margin(12)
            .margin_right(LEGEND_W + 20)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .right_y_label_area_size(75)
            .build_cartesian_2d(self.t.clone(), y.clone())?
            .set_secondary_coord(self.t.clone(), y2);
        mesh(&mut chart, "position [cm]")?;
        chart
            .configure_secondary_axes()
            .y_desc("pitch [deg]")
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .draw()?;
        self.draw_phases(&mut chart, &y)?;
        for (color, pts) in [(BLUE, xs), (ORANGE, zs)] {
            chart.draw_series(LineSeries::new(pts, color.stroke_width(2)))?;
        }
        chart.draw_secondary_series(LineSeries::new(pitch, GREEN.stroke_width(2)))?;
        draw_legend(
            area,
            &[
                Entry::solid("x", BLUE),
                Entry::solid("z", ORANGE),
                Entry::solid("pitch (right axis)", GREEN),
            ],
        )
    }

    /// Thin vertical lines at the phase starts, named at the top.
    fn draw_phases<'b, DB: DrawingBackend + 'b>(
        &self,
        chart: &mut ChartContext<'b, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        y: &Range<f64>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let style = BLACK.mix(0.35).stroke_width(1);
        let text_style = (FAMILY, 14).into_font().color(&BLACK.mix(0.65));
        // Right end (px) of the last label in each of two rows; a label that would overlap the
        // one before it goes to the other row.
        let mut row_end = [i32::MIN / 2; 2];
        let right_px = chart.backend_coord(&(self.t.end, y.end)).0;
        for (i, &(t, name)) in self.phases.iter().enumerate() {
            if i > 0 {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(t, y.start), (t, y.end)],
                    style,
                )))?;
            }
            let line_px = chart.backend_coord(&(t, y.end)).0;
            let width = 8 * i32::try_from(name.len()).unwrap_or(40) + 8;
            // Labels that would run past the plot's right edge end at their line instead.
            let dx = if line_px + width > right_px {
                -width
            } else {
                0
            };
            let x_px = line_px + dx;
            let row = usize::from(x_px < row_end[0] + 4 && x_px >= row_end[1] + 4);
            row_end[row] = x_px + width;
            let dy = 2 + 16 * row as i32;
            chart.draw_series(std::iter::once(
                EmptyElement::at((t, y.end))
                    + Text::new(format!(" {name}"), (dx, dy), text_style.clone()),
            ))?;
        }
        Ok(())
    }
}

/// The mesh and axis descriptions every panel has.
fn mesh<'b, DB: DrawingBackend + 'b>(
    chart: &mut ChartContext<'b, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    y_desc: &str,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_mesh()
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .x_desc("time since the command [s]")
        .y_desc(y_desc)
        .label_style((FAMILY, 16))
        .axis_desc_style((FAMILY, 18))
        .draw()
}

/// One legend line.
#[derive(Debug, Clone, Copy)]
struct Entry {
    label: &'static str,
    color: RGBColor,
    dashed: bool,
}

impl Entry {
    const fn solid(label: &'static str, color: RGBColor) -> Entry {
        Entry {
            label,
            color,
            dashed: false,
        }
    }
}

/// The legend, in the panel's right margin (outside the plot, so it never hides data).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[Entry],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, _) = area.dim_in_pixel();
    let x0 = i32::try_from(w).unwrap_or(i32::MAX) - LEGEND_W as i32 - 4;
    let y0 = 52;
    for (i, e) in entries.iter().enumerate() {
        let y = y0 + 26 * i as i32;
        let style = e.color.stroke_width(3);
        if e.dashed {
            for k in 0..3 {
                let x = x0 + 11 * k;
                area.draw(&PathElement::new(vec![(x, y), (x + 7, y)], style))?;
            }
        } else {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 29, y)], style))?;
        }
        area.draw(&Text::new(
            e.label,
            (x0 + 38, y - 9),
            (FAMILY, 16).into_font().color(&BLACK),
        ))?;
    }
    Ok(())
}

/// A y range covering `values` with 8 % margin (and room for the phase labels on top).
fn range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return -1.0..1.0;
    }
    let span = (hi - lo).max(1.0);
    (lo - 0.08 * span)..(hi + 0.2 * span)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

    use super::*;

    #[test]
    fn font_registers_and_ranges_are_sane() {
        font_ready().unwrap();
        let r = range([1.0, 3.0].into_iter());
        assert!(r.start < 1.0 && r.end > 3.0);
        let r = range(std::iter::empty());
        assert_eq!(r, -1.0..1.0);
        let r = range([5.0].into_iter());
        assert!(r.start < 5.0 && r.end > 5.0);
    }
}
