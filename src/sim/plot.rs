//! PNG plots like the paper's figures: of one simulated attempt ([`plot`]) and of the daemon's
//! telemetry ([`plot_telemetry`]).
//!
//! [`plot`]: four panels over the time since the stand-up command, with the motion's phases
//! marked: (a) the planned right sole (x, z in the base frame, and its pitch) and (a′) the
//! planned right hand (x, z relative to the shoulder), as in Fig. 2/3; (b) the right leg's hip
//! pitch, knee and ankle pitch, goal (dashed) against measured (solid), as in Fig. 7; (c) the
//! torso's fused pitch (and roll) below.
//!
//! [`plot_telemetry`]: three panels over the time since the first row of a telemetry recording
//! (`uprightctl record`, flight-recorder dumps; see [`crate::ipc::csv`]), as in Fig. 7: (a) the
//! right leg's hip pitch, knee and ankle pitch and (b) the right arm's shoulder pitch, shoulder
//! roll and elbow, goal (dashed) against measured (solid); (c) the torso's fused pitch and roll
//! with the stabilizer's total pitch and roll corrections (right axis). Intervals of the daemon
//! states standing-up, sitting-down, safe-hold and limp are shaded, every state change is marked
//! and named (with the motion while one runs), motion phase changes are faint lines, and a red
//! line marks every tick at which fault bits become set (named).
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
use crate::ipc::{DaemonState, TelemetryMsg, WireMotion, fault};
use crate::joints::Role;

/// DejaVu Sans (Bitstream Vera licence, see `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT_TTF: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
/// The font family the plots ask for.
const FAMILY: &str = "sans-serif";
/// Image size of the attempt plot (four panels), px.
const SIZE: (u32, u32) = (1400, 1700);
/// Image size of the telemetry plot (three panels), px.
const TELEMETRY_SIZE: (u32, u32) = (1400, 1300);
/// Most points drawn per line (the trace is decimated above this).
const MAX_POINTS: usize = 1400;
/// Width of the legend column right of each plot, px.
const LEGEND_W: u32 = 190;

const BLUE: RGBColor = RGBColor(31, 119, 180);
const ORANGE: RGBColor = RGBColor(230, 110, 0);
const GREEN: RGBColor = RGBColor(44, 160, 44);
const PURPLE: RGBColor = RGBColor(148, 80, 189);
const GREY: RGBColor = RGBColor(150, 150, 150);
const FAULT_RED: RGBColor = RGBColor(214, 39, 40);
/// Opacity of the state shading.
const SHADE: f64 = 0.16;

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
    let all: Vec<(f64, &TraceRow)> = trace.iter().map(|r| (r.t_s, r)).collect();
    let rows = decimate(&all);
    let marks = phase_marks(trace);
    let ctx = Ctx::new(&rows, "time since the command [s]", &marks, &[]);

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
    render(path, SIZE, title, 4, |panels| {
        ctx.panel(
            &panels[0],
            "(a) Right foot target: sole in the base frame",
            ("position [cm]", Some("pitch [deg]")),
            &[
                Line::solid(
                    "x",
                    BLUE,
                    Box::new(|r: &TraceRow| 100.0 * r.r_sole_target.x_m),
                ),
                Line::solid(
                    "z",
                    ORANGE,
                    Box::new(|r: &TraceRow| 100.0 * r.r_sole_target.z_m),
                ),
                Line::solid(
                    "pitch (right axis)",
                    GREEN,
                    Box::new(|r: &TraceRow| r.r_sole_target.pitch_rad.to_degrees()),
                )
                .on_right(),
            ],
            &[],
        )?;
        ctx.panel(
            &panels[1],
            "(a) Right hand target: relative to the shoulder",
            ("position [cm]", None),
            &[
                Line::solid(
                    "x",
                    BLUE,
                    Box::new(|r: &TraceRow| 100.0 * r.r_hand_target.x_m),
                ),
                Line::solid(
                    "z",
                    ORANGE,
                    Box::new(|r: &TraceRow| 100.0 * r.r_hand_target.z_m),
                ),
            ],
            &[],
        )?;
        ctx.panel(
            &panels[2],
            "(b) Right leg joints: goal (dashed) and measured (solid)",
            ("angle [deg]", None),
            &joints,
            &GOAL_MEASURED,
        )?;
        ctx.panel(
            &panels[3],
            "(c) Torso fused angles",
            ("angle [deg]", None),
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
    })
}

/// Draws daemon telemetry `rows` (see the module docs) as a PNG at `path`, titled `title`.
pub fn plot_telemetry(rows: &[TelemetryMsg], title: &str, path: &Path) -> Result<(), String> {
    let first_ns = rows
        .first()
        .ok_or("nothing to plot: the telemetry has no rows")?
        .t_ns;
    // Signed, so that a clock step backwards plots left of the start instead of wrapping.
    let all: Vec<(f64, &TelemetryMsg)> = rows
        .iter()
        .map(|r| (r.t_ns.wrapping_sub(first_ns) as i64 as f64 * 1e-9, r))
        .collect();
    let decimated = decimate(&all);
    let (marks, spans, states) = telemetry_marks(&all);
    let ctx = Ctx::new(&decimated, "time since the first row [s]", &marks, &spans);

    let joints = |list: [(Role, &'static str, RGBColor); 3]| {
        let mut lines = Vec::new();
        for (role, name, color) in list {
            let i = role.index();
            lines.push(Line::solid(
                name,
                color,
                Box::new(move |r: &TelemetryMsg| r.measured_rad[i].to_degrees()),
            ));
            lines.push(Line::dashed(
                color,
                Box::new(move |r: &TelemetryMsg| r.goals_rad[i].to_degrees()),
            ));
        }
        lines
    };
    let leg = joints([
        (Role::RHipPitch, "hip pitch", BLUE),
        (Role::RKnee, "knee", ORANGE),
        (Role::RAnklePitch, "ankle pitch", GREEN),
    ]);
    let arm = joints([
        (Role::RShoulderPitch, "shoulder pitch", BLUE),
        (Role::RShoulderRoll, "shoulder roll", ORANGE),
        (Role::RElbow, "elbow", GREEN),
    ]);
    let torso = [
        Line::solid(
            "fused pitch",
            PURPLE,
            Box::new(|r: &TelemetryMsg| r.fused_pitch_rad.to_degrees()),
        ),
        Line::solid(
            "fused roll",
            ORANGE,
            Box::new(|r: &TelemetryMsg| r.fused_roll_rad.to_degrees()),
        ),
        Line::dashed(
            PURPLE,
            Box::new(|r: &TelemetryMsg| r.stabilizer_pitch_rad[2].to_degrees()),
        )
        .labelled("pitch corr. (R)")
        .on_right(),
        Line::dashed(
            ORANGE,
            Box::new(|r: &TelemetryMsg| r.stabilizer_roll_rad[2].to_degrees()),
        )
        .labelled("roll corr. (R)")
        .on_right(),
    ];
    render(path, TELEMETRY_SIZE, title, 3, |panels| {
        ctx.panel(
            &panels[0],
            "(a) Right leg joints: goal (dashed) and measured (solid)",
            ("angle [deg]", None),
            &leg,
            &GOAL_MEASURED,
        )?;
        ctx.panel(
            &panels[1],
            "(b) Right arm joints: goal (dashed) and measured (solid)",
            ("angle [deg]", None),
            &arm,
            &GOAL_MEASURED,
        )?;
        ctx.panel(
            &panels[2],
            "(c) Torso fused angles and stabilizer total corrections (R: right axis)",
            ("angle [deg]", Some("correction [deg]")),
            &torso,
            &states,
        )
    })
}

/// Draws a figure of `panels` panels stacked vertically: the title, then `draw` on the panels.
fn render(
    path: &Path,
    size: (u32, u32),
    title: &str,
    panels: usize,
    draw: impl FnOnce(&[Area<'_>]) -> DrawResult<()>,
) -> Result<(), String> {
    font_ready()?;
    let err = |e: &dyn std::fmt::Display| format!("plot {}: {e}", path.display());
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let root = root
        .titled(title, (FAMILY, 30).into_font())
        .map_err(|e| err(&e))?;
    draw(&root.split_evenly((panels, 1))).map_err(|e| err(&e))?;
    root.present().map_err(|e| err(&e))
}

/// At most about [`MAX_POINTS`] of `all`, evenly spaced, always with the last.
fn decimate<T: Copy>(all: &[T]) -> Vec<T> {
    let step = all.len().div_ceil(MAX_POINTS).max(1);
    all.iter()
        .copied()
        .step_by(step)
        .chain(
            all.last()
                .copied()
                .filter(|_| !(all.len() - 1).is_multiple_of(step)),
        )
        .collect()
}

/// A line and a name at each phase start, the first (at the trace start) without the line.
fn phase_marks(trace: &[TraceRow]) -> Vec<Mark> {
    let mut out: Vec<Mark> = Vec::new();
    let mut last = None;
    for r in trace {
        if last != Some(r.phase) {
            out.push(Mark {
                t: r.t_s,
                label: r.phase.to_owned(),
                line: last.is_some().then(|| BLACK.mix(0.35).stroke_width(1)),
                text: BLACK.mix(0.65),
            });
            last = Some(r.phase);
        }
    }
    out
}

/// The shading colour of the intervals in `state` (none for the others).
fn state_color(state: DaemonState) -> Option<RGBColor> {
    match state {
        DaemonState::StandingUp => Some(GREEN),
        DaemonState::SittingDown => Some(BLUE),
        DaemonState::SafeHold => Some(ORANGE),
        DaemonState::Limp => Some(GREY),
        DaemonState::Starting | DaemonState::Holding | DaemonState::Standing => None,
    }
}

/// From every telemetry row (time, row): the state changes (named, with the running motion),
/// the phase changes within a motion and the ticks where fault bits become set, sorted by time;
/// the shaded state intervals; the legend entries for the states and faults that occur.
fn telemetry_marks(rows: &[(f64, &TelemetryMsg)]) -> (Vec<Mark>, Vec<Span>, Vec<Entry>) {
    let mut marks = Vec::new();
    let mut spans: Vec<Span> = Vec::new();
    let mut seen: Vec<DaemonState> = Vec::new();
    let mut any_fault = false;
    let mut prev: Option<&TelemetryMsg> = None;
    for &(t, r) in rows {
        let state = DaemonState::try_from(r.state).ok();
        let in_motion = matches!(
            state,
            Some(DaemonState::StandingUp | DaemonState::SittingDown)
        );
        let changed =
            prev.is_none_or(|p| p.state != r.state || (in_motion && p.motion != r.motion));
        if changed {
            let name = state.map_or("unknown state", |s| s.name());
            let motion = WireMotion::try_from(r.motion).ok();
            let label = match motion {
                Some(m) if in_motion && m != WireMotion::None => format!("{name}: {m}"),
                _ => name.to_owned(),
            };
            marks.push(Mark {
                t,
                label,
                line: prev.is_some().then(|| BLACK.mix(0.45).stroke_width(1)),
                text: BLACK.mix(0.7),
            });
            if let Some(s) = state.filter(|&s| state_color(s).is_some() && !seen.contains(&s)) {
                seen.push(s);
            }
        } else if in_motion && prev.is_some_and(|p| p.phase != r.phase) {
            marks.push(Mark {
                t,
                label: String::new(),
                line: Some(BLACK.mix(0.15).stroke_width(1)),
                text: BLACK.mix(0.0),
            });
        }
        // Shaded intervals: one per run of a shaded state, from its first row to the next row.
        if let Some(span) = spans.last_mut().filter(|s| s.open) {
            span.t.end = t;
            span.open = !changed;
        }
        if changed && let Some(color) = state.and_then(state_color) {
            spans.push(Span {
                t: t..t,
                color,
                open: true,
            });
        }
        let new_faults = r.faults & !prev.map_or(0, |p| p.faults);
        if new_faults != 0 {
            any_fault = true;
            let names: Vec<&str> = fault::names(new_faults).collect();
            let names = if names.is_empty() {
                format!("{new_faults:#x}")
            } else {
                names.join(", ")
            };
            marks.push(Mark {
                t,
                label: format!("fault: {names}"),
                line: Some(FAULT_RED.stroke_width(2)),
                text: FAULT_RED.mix(1.0),
            });
        }
        prev = Some(r);
    }
    marks.sort_by(|a, b| a.t.total_cmp(&b.t));
    let mut legend: Vec<Entry> = seen
        .into_iter()
        .filter_map(|s| {
            state_color(s).map(|color| Entry {
                label: s.name(),
                color,
                swatch: Swatch::Fill,
            })
        })
        .collect();
    if any_fault {
        legend.push(Entry::solid("fault set", FAULT_RED));
    }
    (marks, spans, legend)
}

type Series<R> = Box<dyn Fn(&R) -> f64>;

/// One line of a panel.
struct Line<R> {
    label: Option<&'static str>,
    color: RGBColor,
    dashed: bool,
    /// On the panel's right y axis.
    right: bool,
    value: Series<R>,
}

impl<R> Line<R> {
    fn solid(label: &'static str, color: RGBColor, value: Series<R>) -> Line<R> {
        Line {
            label: Some(label),
            color,
            dashed: false,
            right: false,
            value,
        }
    }

    fn dashed(color: RGBColor, value: Series<R>) -> Line<R> {
        Line {
            label: None,
            color,
            dashed: true,
            right: false,
            value,
        }
    }

    fn labelled(mut self, label: &'static str) -> Line<R> {
        self.label = Some(label);
        self
    }

    fn on_right(mut self) -> Line<R> {
        self.right = true;
        self
    }
}

/// A vertical line across every panel at time `t` (s), named at the top.
#[derive(Debug, Clone)]
struct Mark {
    t: f64,
    /// Empty: no name.
    label: String,
    /// None: the name only.
    line: Option<ShapeStyle>,
    text: RGBAColor,
}

/// A shaded time interval (s) across every panel.
#[derive(Debug, Clone)]
struct Span {
    t: Range<f64>,
    color: RGBColor,
    /// Still being extended (while building).
    open: bool,
}

/// What every panel shares.
struct Ctx<'a, R> {
    /// (time on the x axis in s, row), decimated.
    rows: &'a [(f64, &'a R)],
    t: Range<f64>,
    x_desc: &'a str,
    marks: &'a [Mark],
    spans: &'a [Span],
}

type Area<'b> = DrawingArea<BitMapBackend<'b>, Shift>;
type DrawResult<T> =
    Result<T, DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>>;

impl<'a, R> Ctx<'a, R> {
    fn new(
        rows: &'a [(f64, &'a R)],
        x_desc: &'a str,
        marks: &'a [Mark],
        spans: &'a [Span],
    ) -> Ctx<'a, R> {
        let (lo, hi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.0), hi.max(r.0))
            });
        let t0 = if lo.is_finite() { lo } else { 0.0 };
        let t1 = if hi.is_finite() { hi } else { 1.0 };
        Ctx {
            rows,
            t: t0..t1.max(t0 + 1e-3),
            x_desc,
            marks,
            spans,
        }
    }

    fn points(&self, f: &dyn Fn(&R) -> f64) -> Vec<(f64, f64)> {
        self.rows
            .iter()
            .map(|&(t, r)| (t, f(r)))
            .filter(|(_, v)| v.is_finite())
            .collect()
    }

    /// A panel with `lines` on the left y axis (described by `y_desc.0`) or, marked
    /// [`Line::on_right`], the right one (`y_desc.1`), and `extra` legend entries after theirs.
    fn panel(
        &self,
        area: &Area<'_>,
        caption: &str,
        y_desc: (&str, Option<&str>),
        lines: &[Line<R>],
        extra: &[Entry],
    ) -> DrawResult<()> {
        let data: Vec<Vec<(f64, f64)>> = lines.iter().map(|l| self.points(&*l.value)).collect();
        let axis_range = |right: bool| {
            range(
                lines
                    .iter()
                    .zip(&data)
                    .filter(|(l, _)| l.right == right)
                    .flat_map(|(_, pts)| pts.iter().map(|p| p.1)),
            )
        };
        let y = axis_range(false);
        let y2 = axis_range(true);
        let mut builder = ChartBuilder::on(area);
        builder
            .caption(caption, (FAMILY, 22))
            .margin(12)
            .margin_right(LEGEND_W + 20)
            .x_label_area_size(45)
            .y_label_area_size(75)
            // Also without a right axis, so that the time axes of all panels line up.
            .right_y_label_area_size(75);
        let mut chart = builder
            .build_cartesian_2d(self.t.clone(), y.clone())?
            .set_secondary_coord(self.t.clone(), y2);
        chart
            .configure_mesh()
            .light_line_style(WHITE.mix(0.0))
            .bold_line_style(BLACK.mix(0.08))
            .x_desc(self.x_desc)
            .y_desc(y_desc.0)
            .label_style((FAMILY, 16))
            .axis_desc_style((FAMILY, 18))
            .draw()?;
        if let Some(desc) = y_desc.1 {
            chart
                .configure_secondary_axes()
                .y_desc(desc)
                .label_style((FAMILY, 16))
                .axis_desc_style((FAMILY, 18))
                .draw()?;
        }
        chart.draw_series(self.spans.iter().map(|s| {
            Rectangle::new(
                [(s.t.start, y.start), (s.t.end, y.end)],
                s.color.mix(SHADE).filled(),
            )
        }))?;
        self.draw_marks(&mut chart, &y)?;
        for (line, pts) in lines.iter().zip(data) {
            let style = line.color.stroke_width(2);
            match (line.dashed, line.right) {
                (false, false) => chart.draw_series(LineSeries::new(pts, style)).map(drop)?,
                (false, true) => chart
                    .draw_secondary_series(LineSeries::new(pts, style))
                    .map(drop)?,
                (true, false) => chart
                    .draw_series(DashedLineSeries::new(pts, 7, 5, style))
                    .map(drop)?,
                (true, true) => chart
                    .draw_secondary_series(DashedLineSeries::new(pts, 7, 5, style))
                    .map(drop)?,
            }
        }
        let mut entries: Vec<Entry> = lines
            .iter()
            .filter_map(|l| {
                l.label.map(|label| Entry {
                    label,
                    color: l.color,
                    swatch: if l.dashed {
                        Swatch::Dashed
                    } else {
                        Swatch::Solid
                    },
                })
            })
            .collect();
        entries.extend_from_slice(extra);
        draw_legend(area, &entries)
    }

    /// The marks' lines, and their names at the top.
    fn draw_marks<'b, DB: DrawingBackend + 'b>(
        &self,
        chart: &mut ChartContext<'b, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
        y: &Range<f64>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        // Right end (px) of the last label in each row; a label goes to the first row where it
        // does not overlap the one before it (short phases crowd their names), else to the row
        // that ends first.
        let mut row_end = [i32::MIN / 2; LABEL_ROWS];
        let right_px = chart.backend_coord(&(self.t.end, y.end)).0;
        for mark in self.marks {
            if let Some(style) = mark.line {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(mark.t, y.start), (mark.t, y.end)],
                    style,
                )))?;
            }
            if mark.label.is_empty() {
                continue;
            }
            let line_px = chart.backend_coord(&(mark.t, y.end)).0;
            let width = 8 * i32::try_from(mark.label.len()).unwrap_or(40) + 8;
            // Labels that would run past the plot's right edge end at their line instead.
            let dx = if line_px + width > right_px {
                -width
            } else {
                0
            };
            let x_px = line_px + dx;
            let row = (0..LABEL_ROWS)
                .find(|&r| x_px >= row_end[r] + 4)
                .unwrap_or_else(|| (0..LABEL_ROWS).min_by_key(|&r| row_end[r]).unwrap_or(0));
            row_end[row] = x_px + width;
            let dy = 2 + 16 * row as i32;
            chart.draw_series(std::iter::once(
                EmptyElement::at((mark.t, y.end))
                    + Text::new(
                        format!(" {}", mark.label),
                        (dx, dy),
                        (FAMILY, 14).into_font().color(&mark.text),
                    ),
            ))?;
        }
        Ok(())
    }
}

/// How a legend entry is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Swatch {
    Solid,
    Dashed,
    /// A shaded box (a [`Span`]'s colour).
    Fill,
}

/// One legend line.
#[derive(Debug, Clone, Copy)]
struct Entry {
    label: &'static str,
    color: RGBColor,
    swatch: Swatch,
}

impl Entry {
    const fn solid(label: &'static str, color: RGBColor) -> Entry {
        Entry {
            label,
            color,
            swatch: Swatch::Solid,
        }
    }
}

/// The legend entries explaining goal and measured lines.
const GOAL_MEASURED: [Entry; 2] = [
    Entry::solid("measured", BLACK),
    Entry {
        label: "goal",
        color: BLACK,
        swatch: Swatch::Dashed,
    },
];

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
        match e.swatch {
            Swatch::Dashed => {
                for k in 0..3 {
                    let x = x0 + 11 * k;
                    area.draw(&PathElement::new(vec![(x, y), (x + 7, y)], style))?;
                }
            }
            Swatch::Solid => area.draw(&PathElement::new(vec![(x0, y), (x0 + 29, y)], style))?,
            Swatch::Fill => area.draw(&Rectangle::new(
                [(x0, y - 8), (x0 + 29, y + 8)],
                e.color.mix(2.0 * SHADE).filled(),
            ))?,
        }
        area.draw(&Text::new(
            e.label,
            (x0 + 38, y - 9),
            (FAMILY, 16).into_font().color(&BLACK),
        ))?;
    }
    Ok(())
}

/// Rows of phase names at the top of a panel.
const LABEL_ROWS: usize = 3;

/// A y range covering `values` with 8 % margin (and room for the phase labels on top).
fn range(values: impl Iterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if !(lo.is_finite() && hi.is_finite()) {
        return -1.0..1.0;
    }
    let span = (hi - lo).max(1.0);
    (lo - 0.08 * span)..(hi + 0.3 * span)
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

    #[test]
    fn decimation_keeps_the_ends() {
        let all: Vec<usize> = (0..3001).collect();
        let d = decimate(&all);
        assert!(d.len() <= MAX_POINTS + 1, "{}", d.len());
        assert_eq!((d[0], d[d.len() - 1]), (0, 3000));
        assert_eq!(decimate(&[7]), vec![7]);
    }

    #[test]
    fn telemetry_marks_states_phases_and_new_faults() {
        let msg = |state: DaemonState, phase: u32, faults: u32| TelemetryMsg {
            state: state as u32,
            motion: WireMotion::Front as u32,
            phase,
            faults,
            ..TelemetryMsg::default()
        };
        let msgs = [
            msg(DaemonState::Holding, 0, 0),
            msg(DaemonState::StandingUp, 0, 0),
            msg(DaemonState::StandingUp, 1, 0),
            msg(DaemonState::SafeHold, 1, fault::JOINT_TRACKING),
            msg(DaemonState::SafeHold, 1, fault::JOINT_TRACKING),
        ];
        let rows: Vec<(f64, &TelemetryMsg)> = msgs
            .iter()
            .enumerate()
            .map(|(i, m)| (i as f64, m))
            .collect();
        let (marks, spans, legend) = telemetry_marks(&rows);
        let labels: Vec<&str> = marks.iter().map(|m| m.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "holding",
                "standing-up: front",
                "",
                "safe-hold",
                "fault: joint-tracking"
            ]
        );
        let spans: Vec<Range<f64>> = spans.iter().map(|s| s.t.clone()).collect();
        assert_eq!(spans, [1.0..3.0, 3.0..4.0]);
        let legend: Vec<&str> = legend.iter().map(|e| e.label).collect();
        assert_eq!(legend, ["standing-up", "safe-hold", "fault set"]);
    }
}
