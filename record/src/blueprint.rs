//! The layouts a recording opens on, as chunks of a blueprint store of its own:
//! [`send_blueprint`] for one run (the map large on the left, showing the trails and
//! contact markers up to the time cursor; on the right the smallest clearance of each kind,
//! the clearances of the robots that touched or broke a margin, the event log, the report
//! and the arrivals), [`send_comparison_blueprint`] for the two sides of a
//! comparison pair (the two maps side by side, the two clearance plots under them, the
//! smallest clearances of both runs in one plot, the comparison, events and reports in tabs).

use crate::error::Fault;
use crate::out::Out;
use crate::paths::{ARRIVED, CLEARANCE, CONTACTS, D_SAFE, EVENTS, GOALS, MIN_CLEARANCE, PLANS, REPORT, STARTS, TRAILS};
use crate::side::{COMPARISON, PAIR_APPLICATION_ID, Side};
use crate::{APPLICATION_ID, TIMELINE};
use coati_model::Scenario;
use rerun::blueprint::components::{
    ColumnShare, ContainerKind, IncludedContent, PanelState, PlayState, QueryExpression, RootContainer, RowShare,
    TimelineName, ViewClass, VisibleTimeRange,
};
use rerun::components::Name;
use rerun::datatypes::{self, TimeRange, TimeRangeBoundary};
use rerun::external::re_log_types::{
    BlueprintActivationCommand, RecordingId, SetStoreInfo, StoreId, StoreInfo, StoreSource,
};
use rerun::external::re_sdk_types::blueprint::archetypes as bpa;
use rerun::external::re_tuid::Tuid;
use rerun::log::{Chunk, LogMsg, RowId};
use rerun::{StoreKind, TimePoint, Timeline};

/// The default layout: the map large on the left; on the right the smallest clearance of
/// each kind over the robots with `d_safe`, the clearances of the robots that touched or
/// broke a margin (both zoomed on the band around d_safe, legends hidden: names show on
/// hover), the event log, and the report beside the arrivals. A large run's map hides the
/// planned paths, starts and goals ([`crate::DETAILED_UP_TO`]).
///
/// Built from the blueprint archetypes rather than `rerun::blueprint::Blueprint`, whose
/// views cannot yet set properties such as a plot's axis range; and as chunks of a
/// blueprint store directly, rather than through a second stream, whose threads would
/// outlive it.
pub(crate) fn send_blueprint(out: &Out, scenario: &Scenario) -> Result<(), Fault> {
    let d_safe = scenario.d_safe;
    let mut b = Layout::new(APPLICATION_ID);
    let map = b.map("map", "", crate::detailed(scenario))?;
    let minima = b.view_of(
        "TimeSeries",
        "smallest clearance over the robots: to robots blue, static orange, dynamic green",
        "/",
        &[format!("+ {MIN_CLEARANCE}"), format!("+ {D_SAFE}")],
    )?;
    b.axis(&minima, d_safe)?;
    b.log(&format!("{minima}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
    let clearance = b.clearance("clearance of each robot that touched or came within d_safe", CLEARANCE, d_safe)?;
    let events = b.view("TextLog", "events", EVENTS, "$origin/**")?;
    let report = b.view("TextDocument", "report", REPORT, "$origin/**")?;
    let arrived = b.view("TimeSeries", "arrived", ARRIVED, "$origin/**")?;
    let bottom = b.container(ContainerKind::Horizontal, &[&report, &arrived], Some(&[3.0, 2.0]), None)?;
    let right = b.container(
        ContainerKind::Vertical,
        &[&minima, &clearance, &events, &bottom],
        None,
        Some(&[2.0, 2.0, 1.5, 1.5]),
    )?;
    let root = b.container(ContainerKind::Horizontal, &[&map, &right], Some(&[3.0, 2.0]), None)?;
    b.finish(out, &root)
}

/// The layout of a comparison pair, the same in both files (a viewer that opens both keeps
/// one): on the left the baseline's map and this run's side by side on the one time bar,
/// each side's clearance plot under its map on the same axis; on the right the smallest
/// clearance of each kind of both runs in one plot (the baseline's lines faint), and tabs
/// with the comparison, this run's and the baseline's events and reports.
pub(crate) fn send_comparison_blueprint(out: &Out, scenario: &Scenario) -> Result<(), Fault> {
    let d_safe = scenario.d_safe;
    let (base, cur) = (Side::Baseline, Side::Current);
    let mut b = Layout::new(PAIR_APPLICATION_ID);
    let detailed = crate::detailed(scenario);
    let base_map = b.map(base.title(), base.root(), detailed)?;
    let cur_map = b.map(cur.title(), cur.root(), detailed)?;
    let clearance = |side: Side| format!("{}/{CLEARANCE}", side.root());
    let base_plot = b.clearance(&format!("{}: clearance", base.title()), &clearance(base), d_safe)?;
    let cur_plot = b.clearance(&format!("{}: clearance", cur.title()), &clearance(cur), d_safe)?;
    let minima = b.view_of(
        "TimeSeries",
        "smallest clearance: to robots blue, static orange, dynamic green; baseline faint, this run bold",
        "/",
        &[
            format!("+ {}/{MIN_CLEARANCE}", base.root()),
            format!("+ {}/{MIN_CLEARANCE}", cur.root()),
            format!("+ {}/{D_SAFE}", cur.root()),
        ],
    )?;
    b.axis(&minima, d_safe)?;
    b.log(&format!("{minima}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
    let comparison = b.view("TextDocument", "comparison", COMPARISON, "$origin")?;
    let side_view = |b: &mut Layout, class: &str, what: &str, side: Side, path: &str| {
        b.view(class, &format!("{what}: {}", side.title()), &format!("{}/{path}", side.root()), "$origin/**")
    };
    let cur_events = side_view(&mut b, "TextLog", "events", cur, EVENTS)?;
    let base_events = side_view(&mut b, "TextLog", "events", base, EVENTS)?;
    let cur_report = side_view(&mut b, "TextDocument", "report", cur, REPORT)?;
    let base_report = side_view(&mut b, "TextDocument", "report", base, REPORT)?;
    let tabs = b.container(
        ContainerKind::Tabs,
        &[&comparison, &cur_events, &base_events, &cur_report, &base_report],
        None,
        None,
    )?;
    let maps = b.container(ContainerKind::Horizontal, &[&base_map, &cur_map], None, None)?;
    let plots = b.container(ContainerKind::Horizontal, &[&base_plot, &cur_plot], None, None)?;
    let left = b.container(ContainerKind::Vertical, &[&maps, &plots], None, Some(&[3.0, 2.0]))?;
    let right = b.container(ContainerKind::Vertical, &[&minima, &tabs], None, Some(&[2.0, 3.0]))?;
    let root = b.container(ContainerKind::Horizontal, &[&left, &right], Some(&[3.0, 1.4]), None)?;
    b.finish(out, &root)
}

/// The messages of a blueprint store: views and containers return their blueprint paths.
struct Layout {
    store: StoreId,
    msgs: Vec<LogMsg>,
}

impl Layout {
    fn new(application_id: &'static str) -> Layout {
        let store = StoreId::new(StoreKind::Blueprint, application_id, RecordingId::random());
        let info = StoreInfo::new(store.clone(), StoreSource::Other("coati".into()));
        let msgs = vec![LogMsg::SetStoreInfo(SetStoreInfo { row_id: Tuid::new(), info })];
        Layout { store, msgs }
    }

    fn log(&mut self, path: &str, arch: &dyn rerun::AsComponents) -> Result<(), Fault> {
        let time = TimePoint::default().with(Timeline::new_sequence("blueprint"), 0);
        let chunk = Chunk::builder(path).with_archetype(RowId::new(), time, arch).build()?;
        self.msgs.push(LogMsg::ArrowMsg(self.store.clone(), chunk.to_arrow_msg()?));
        Ok(())
    }

    fn view(&mut self, class: &str, name: &str, origin: &str, contents: &str) -> Result<String, Fault> {
        self.view_of(class, name, origin, &[contents.to_string()])
    }

    /// A view whose contents are several query expressions (`+ path`, `path/**`).
    fn view_of(&mut self, class: &str, name: &str, origin: &str, contents: &[String]) -> Result<String, Fault> {
        let path = format!("view/{}", new_uuid());
        let queries = contents.iter().map(|c| QueryExpression(c.as_str().into()));
        self.log(&format!("{path}/ViewContents"), &bpa::ViewContents::new(queries))?;
        self.log(
            &path,
            &bpa::ViewBlueprint::new(ViewClass(class.into()))
                .with_display_name(Name(name.into()))
                .with_space_origin(origin),
        )?;
        Ok(path)
    }

    /// A map of the world under `root` (empty: the recording's own `world`): trails and
    /// contact markers drawn over every step up to the cursor, since each of their rows holds
    /// only what its step added; unless `detailed`, the planned paths, starts and goals
    /// hidden (a click in the blueprint panel shows them).
    fn map(&mut self, name: &str, root: &str, detailed: bool) -> Result<String, Fault> {
        let under = |path: &str| if root.is_empty() { path.to_string() } else { format!("{root}/{path}") };
        let origin = if root.is_empty() { "/".to_string() } else { root.to_string() };
        let map = self.view("2D", name, &origin, &format!("{}/**", under("world")))?;
        let history = VisibleTimeRange(datatypes::VisibleTimeRange {
            timeline: TIMELINE.into(),
            range: TimeRange { start: TimeRangeBoundary::Infinite, end: TimeRangeBoundary::AT_CURSOR },
        });
        for path in [TRAILS, CONTACTS] {
            self.log(
                &format!("{map}/ViewContents/overrides/{}/visualizers", under(path)),
                &bpa::VisibleTimeRanges::new([history.clone()]),
            )?;
        }
        if !detailed {
            for path in [PLANS, STARTS, GOALS] {
                self.log(
                    &format!("{map}/ViewContents/overrides/{}/visualizers", under(path)),
                    &bpa::EntityBehavior::new().with_visible(false),
                )?;
            }
        }
        Ok(map)
    }

    /// A clearance plot of everything under `origin`, zoomed on the band around `d_safe`,
    /// its legend hidden (a line per robot and kind: names show on hover).
    fn clearance(&mut self, name: &str, origin: &str, d_safe: f64) -> Result<String, Fault> {
        let view = self.view("TimeSeries", name, origin, "$origin/**")?;
        self.axis(&view, d_safe)?;
        self.log(&format!("{view}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
        Ok(view)
    }

    /// A plot's value axis: the band around `d_safe` (double-click shows everything).
    fn axis(&mut self, view: &str, d_safe: f64) -> Result<(), Fault> {
        let top = (4.0 * d_safe).max(d_safe + 2.0);
        self.log(&format!("{view}/ScalarAxis"), &bpa::ScalarAxis::new().with_range([-0.25 * top, top]))
    }

    /// The viewport on `root`, the side panels collapsed, the time bar following the run;
    /// then the command that makes this blueprint the layout.
    fn finish(mut self, out: &Out, root: &str) -> Result<(), Fault> {
        self.log("viewport", &bpa::ViewportBlueprint::new().with_root_container(RootContainer(uuid_of(root))))?;
        self.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
        self.log("selection_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
        self.log(
            "time_panel",
            &bpa::TimePanelBlueprint::new()
                .with_state(PanelState::Collapsed)
                .with_timeline(TimelineName(TIMELINE.into()))
                .with_play_state(PlayState::Following),
        )?;
        let blueprint_id = self.store.clone();
        out.send_blueprint(
            self.msgs,
            BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true },
        )
    }

    fn container(
        &mut self,
        kind: ContainerKind,
        children: &[&String],
        col_shares: Option<&[f32]>,
        row_shares: Option<&[f32]>,
    ) -> Result<String, Fault> {
        let path = format!("container/{}", new_uuid());
        let mut arch = bpa::ContainerBlueprint::new(kind)
            .with_contents(children.iter().map(|c| IncludedContent(c.as_str().into())));
        if let Some(s) = col_shares {
            arch = arch.with_col_shares(s.iter().map(|&x| ColumnShare(x.into())));
        }
        if let Some(s) = row_shares {
            arch = arch.with_row_shares(s.iter().map(|&x| RowShare(x.into())));
        }
        self.log(&path, &arch)?;
        Ok(path)
    }
}

/// A random UUID (version 4), hyphenated, as blueprint paths spell them.
fn new_uuid() -> String {
    let mut b = Tuid::new().as_u128().to_be_bytes();
    // The time-ordered id mixed through a fixed odd multiplier keeps paths unique; the
    // version and variant bits make it a well-formed v4 UUID.
    let x = u128::from_be_bytes(b).wrapping_mul(0x9e37_79b9_7f4a_7c15_f39c_c060_5ced_c835);
    b = x.to_be_bytes();
    b[6] = (b[6] & 0x0f) | 0x40;
    b[8] = (b[8] & 0x3f) | 0x80;
    let h: String = b.iter().map(|x| format!("{x:02x}")).collect();
    format!("{}-{}-{}-{}-{}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}

/// The UUID at the end of a blueprint path.
fn uuid_of(path: &str) -> rerun::datatypes::Uuid {
    let hex: String = path.rsplit('/').next().unwrap_or_default().chars().filter(|c| *c != '-').collect();
    let n = u128::from_str_radix(&hex, 16).unwrap_or_default();
    rerun::datatypes::Uuid { bytes: n.to_be_bytes() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blueprint_paths_end_in_well_formed_distinct_uuids() {
        let (a, b) = (new_uuid(), new_uuid());
        assert_ne!(a, b);
        assert_eq!(a.len(), 36);
        assert_eq!(&a[14..15], "4", "version 4: {a}");
        let path = format!("view/{a}");
        let hex: String = a.chars().filter(|c| *c != '-').collect();
        assert_eq!(uuid_of(&path).bytes, u128::from_str_radix(&hex, 16).unwrap().to_be_bytes());
    }
}
