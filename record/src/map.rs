//! What is known before the run: [`log_before_run`] logs the layout, the map (bounds,
//! static obstacles with their exact geometry and ids, starts, goals, planned paths) and
//! the looks of everything the run will move or plot, all static.

use crate::blueprint::{send_blueprint, send_comparison_blueprint};
use crate::error::Fault;
use crate::out::Out;
use crate::paths::{
    self, ARRIVED, BOUNDS, CIRCLES, CONTACTS, D_SAFE, DYNAMIC, GOALS, HEADINGS, MIN_CLEARANCE, PLANS, RECTS, ROBOTS,
    STARTS, STATIC_LABELS, TRAILS, WORLD,
};
use crate::side::Side;
use crate::style::{
    BOUNDS_GREY, CONTACT, DYNAMIC_GREY, HEADING, STATIC_GREY, kind_color, rgb, robot_color, robot_color_alpha, xy,
};
use coati_model::Kind;
use coati_model::{Plan, Scenario, Shape};
use rerun::components::InterpolationMode;
use rerun::{Boxes2D, Color, Ellipses2D, LineStrips2D, Points2D, Radius, SeriesLines, Transform3D};

/// Logs everything known before the run: the blueprint, the map and the planned paths;
/// for a side of a comparison pair, the comparison layout and the looks of its smallest
/// clearances.
pub(crate) fn log_before_run(out: &Out, scenario: &Scenario, plan: &Plan, side: Option<Side>) -> Result<(), Fault> {
    layout(out, scenario, side)?;
    world(out, scenario)?;
    starts_goals_and_plans(out, scenario, plan)?;
    series(out)?;
    step_looks(out, scenario)
}

/// The blueprint, and the looks of the smallest clearances: one instance per kind, in the
/// kind's colour; on a side of a pair the baseline's lines faint and thin, this run's full.
fn layout(out: &Out, scenario: &Scenario, side: Option<Side>) -> Result<(), Fault> {
    match side {
        None => send_blueprint(out, scenario)?,
        Some(_) => send_comparison_blueprint(out, scenario)?,
    }
    let kinds = paths::clearance_kinds(scenario);
    let (alpha, width) = if side == Some(Side::Baseline) { (100, 1.5) } else { (255, 2.5) };
    let prefix = side.map(|s| format!("{}: ", s.root())).unwrap_or_default();
    let names = kinds.iter().map(|&k| format!("{prefix}smallest to {}", series_text(k)));
    let style = SeriesLines::new()
        .with_names(names)
        .with_colors(kinds.iter().map(|&k| kind_color(k, alpha)))
        .with_widths([width]);
    out.log_static(MIN_CLEARANCE, &style)
}

/// The world's bounds and the static obstacles, labelled by id.
fn world(out: &Out, scenario: &Scenario) -> Result<(), Fault> {
    // Image convention has y down: flip it, so the map reads as drawn. A grid map's rows
    // count from the top, as the image convention does, so a grid scenario is not flipped.
    let flip = if scenario.grid.is_some() { 1.0 } else { -1.0 };
    out.log_static(WORLD, &Transform3D::from_scale([1.0, flip, 1.0]))?;
    let w = scenario.world;
    out.log_static(
        BOUNDS,
        &Boxes2D::from_mins_and_sizes([xy(w.min)], [xy(w.size())])
            .with_colors([rgb(BOUNDS_GREY)])
            .with_radii([Radius::new_ui_points(1.0)]),
    )?;
    // Labels go on points at the centres: a 2D view places box and ellipse labels as if
    // y pointed down, which the flip puts outside the map. Only the scenario file's own
    // obstacles are labelled: a grid map's thousands of merged blocks would bury the view.
    let labelled = scenario.file_obstacles().len();
    let (mut circles, mut rects, mut labels) = ((Vec::new(), Vec::new()), (Vec::new(), Vec::new()), Vec::new());
    for (k, o) in scenario.static_obstacles.iter().enumerate() {
        let label = k < labelled;
        match o.shape {
            Shape::Circle { center, radius } => {
                circles.0.push(xy(center));
                circles.1.push([radius as f32; 2]);
                if label {
                    labels.push((xy(center), o.id.as_str()));
                }
            }
            Shape::Rect { min, max } => {
                rects.0.push(xy(min));
                rects.1.push(xy(max - min));
                if label {
                    labels.push((xy((min + max) * 0.5), o.id.as_str()));
                }
            }
        }
    }
    if !circles.0.is_empty() {
        out.log_static(
            CIRCLES,
            &Ellipses2D::from_centers_and_half_sizes(circles.0, circles.1)
                .with_colors([rgb(STATIC_GREY)])
                .with_line_radii([Radius::new_ui_points(1.5)]),
        )?;
    }
    if !rects.0.is_empty() {
        out.log_static(
            RECTS,
            &Boxes2D::from_mins_and_sizes(rects.0, rects.1)
                .with_colors([rgb(STATIC_GREY)])
                .with_radii([Radius::new_ui_points(1.5)]),
        )?;
    }
    if !labels.is_empty() {
        out.log_static(
            STATIC_LABELS,
            &Points2D::new(labels.iter().map(|(p, _)| *p))
                .with_radii([Radius::new_ui_points(1.5)])
                .with_colors([rgb(STATIC_GREY)])
                .with_labels(labels.iter().map(|(_, id)| *id))
                .with_draw_order(12.0),
        )?;
    }
    Ok(())
}

/// Each robot's start, goal and planned path, in its colour.
fn starts_goals_and_plans(out: &Out, scenario: &Scenario, plan: &Plan) -> Result<(), Fault> {
    let n = scenario.robots.len();
    let colors: Vec<Color> = (0..n).map(robot_color).collect();
    let ids: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
    let starts = Points2D::new(scenario.robots.iter().map(|r| xy(r.start)))
        .with_radii(scenario.robots.iter().map(|r| 0.35 * r.params.radius as f32))
        .with_colors(colors.iter().copied())
        .with_labels(ids.iter().copied())
        .with_draw_order(25.0);
    out.log_static(STARTS, &labels_on_hover(starts, scenario))?;
    let goals = Points2D::new(scenario.robots.iter().map(|r| xy(r.goal)))
        .with_radii(scenario.robots.iter().map(|r| r.params.radius as f32))
        .with_colors((0..n).map(|i| robot_color_alpha(i, 90)))
        .with_labels(ids.iter().copied())
        .with_draw_order(24.0);
    out.log_static(GOALS, &labels_on_hover(goals, scenario))?;
    out.log_static(
        PLANS,
        &LineStrips2D::new(
            plan.ordered(scenario).iter().map(|rp| rp.waypoints.iter().map(|&p| xy(p)).collect::<Vec<_>>()),
        )
        .with_colors((0..n).map(|i| robot_color_alpha(i, 150)))
        .with_radii([Radius::new_ui_points(1.0)])
        .with_draw_order(15.0),
    )?;
    Ok(())
}

/// The looks of the time series: d_safe, the arrivals (those of the robots' own clearances
/// come with them, at the end of the run).
fn series(out: &Out) -> Result<(), Fault> {
    out.log_static(D_SAFE, &SeriesLines::new().with_names(["d_safe"]).with_colors([rgb(CONTACT)]).with_widths([2.5]))?;
    out.log_static(
        ARRIVED,
        &SeriesLines::new()
            .with_names(["robots arrived"])
            .with_colors([rgb([230, 230, 230])])
            .with_widths([2.0])
            .with_interpolation_mode(InterpolationMode::StepAfter),
    )?;
    Ok(())
}

/// The static looks of what moves every step (trails, contact markers, the robots' and
/// dynamic obstacles' disks); their positions come with the steps.
fn step_looks(out: &Out, scenario: &Scenario) -> Result<(), Fault> {
    let colors: Vec<Color> = (0..scenario.robots.len()).map(robot_color).collect();
    let ids: Vec<&str> = scenario.robots.iter().map(|r| r.id.as_str()).collect();
    let detailed = crate::detailed(scenario);
    if detailed {
        out.log_static(
            TRAILS,
            &LineStrips2D::update_fields()
                .with_colors(colors.iter().copied())
                .with_radii([Radius::new_ui_points(2.0)])
                .with_draw_order(30.0),
        )?;
    }
    out.log_static(
        CONTACTS,
        &Points2D::update_fields()
            .with_radii([Radius::new_ui_points(5.0)])
            .with_colors([rgb(CONTACT)])
            .with_draw_order(60.0),
    )?;
    // The disks' looks are static; their positions come every step. A large run's ids show
    // on hover only.
    // A large run's map shows the whole map, where a robot's true disk is smaller than a
    // pixel: its robots are dots of a fixed size on screen.
    let radii: Vec<Radius> = if detailed {
        scenario.robots.iter().map(|r| Radius::new_scene_units(r.params.radius as f32)).collect()
    } else {
        vec![Radius::new_ui_points(LARGE_RUN_DOT)]
    };
    let robots = Points2D::update_fields()
        .with_radii(radii)
        .with_colors(colors.iter().copied())
        .with_labels(ids.iter().copied())
        .with_draw_order(50.0);
    out.log_static(ROBOTS, &labels_on_hover(robots, scenario))?;
    let turning: Vec<usize> =
        (0..scenario.robots.len()).filter(|&i| scenario.robots[i].drive.differential().is_some()).collect();
    if !turning.is_empty() {
        // Dark on the robot's own colour, so the line shows on its disk.
        out.log_static(
            HEADINGS,
            &LineStrips2D::update_fields()
                .with_colors([rgb(HEADING)])
                .with_radii([Radius::new_ui_points(1.5)])
                .with_labels(turning.iter().map(|&i| ids[i]))
                .with_show_labels(false)
                .with_draw_order(55.0),
        )?;
    }
    if !scenario.dynamic_obstacles.is_empty() {
        let [r, g, b, a] = DYNAMIC_GREY;
        out.log_static(
            DYNAMIC,
            &Points2D::update_fields()
                .with_radii(scenario.dynamic_obstacles.iter().map(|d| d.radius as f32))
                .with_colors([Color::from_unmultiplied_rgba(r, g, b, a)])
                .with_labels(scenario.dynamic_obstacles.iter().map(|d| d.id.as_str()))
                .with_draw_order(40.0),
        )?;
    }
    Ok(())
}

/// The radius of a large run's robots on screen (UI points).
const LARGE_RUN_DOT: f32 = 1.5;

/// A large run's robot ids show on hover only: ten thousand labels would bury the map.
fn labels_on_hover(points: Points2D, scenario: &Scenario) -> Points2D {
    if crate::detailed(scenario) { points } else { points.with_show_labels(false) }
}

/// What a clearance series is to, in its name: `R1 to robots`, `R1 to static`, `R1 to dynamic`.
pub(crate) fn series_text(kind: Kind) -> &'static str {
    match kind {
        Kind::Robot => "robots",
        Kind::Static => "static",
        Kind::Dynamic => "dynamic",
        Kind::Wall => "walls",
    }
}
