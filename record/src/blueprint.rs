//! The layout a recording opens on: [`send_blueprint`] builds the viewer's blueprint (the
//! map large on the left, showing the trails and contact markers up to the time cursor; the
//! clearance plot, the event log, the report and the arrivals on the right) as chunks of a
//! blueprint store of its own.

use crate::error::Fault;
use crate::out::Out;
use crate::paths::{ARRIVED, CLEARANCE, CONTACTS, EVENTS, REPORT, TRAILS};
use crate::{APPLICATION_ID, TIMELINE};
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

/// The default layout: the map large on the left; on the right the clearance plot
/// (zoomed on the band around d_safe, legend hidden: names show on hover), the event log,
/// and the report beside the arrivals.
///
/// Built from the blueprint archetypes rather than `rerun::blueprint::Blueprint`, whose
/// views cannot yet set properties such as a plot's axis range; and as chunks of a
/// blueprint store directly, rather than through a second stream, whose threads would
/// outlive it.
pub(crate) fn send_blueprint(out: &Out, d_safe: f64) -> Result<(), Fault> {
    let mut b = Layout::new();
    let map = b.view("2D", "map", "/", "world/**")?;
    // Trails and contact markers are drawn over every step up to the cursor: each of their
    // rows holds only what its step added.
    let history = VisibleTimeRange(datatypes::VisibleTimeRange {
        timeline: TIMELINE.into(),
        range: TimeRange { start: TimeRangeBoundary::Infinite, end: TimeRangeBoundary::AT_CURSOR },
    });
    for path in [TRAILS, CONTACTS] {
        b.log(
            &format!("{map}/ViewContents/overrides/{path}/visualizers"),
            &bpa::VisibleTimeRanges::new([history.clone()]),
        )?;
    }
    let clearance = b.view("TimeSeries", "clearance (surface to surface)", CLEARANCE, "$origin/**")?;
    let top = (4.0 * d_safe).max(d_safe + 2.0);
    b.log(&format!("{clearance}/ScalarAxis"), &bpa::ScalarAxis::new().with_range([-0.25 * top, top]))?;
    b.log(&format!("{clearance}/PlotLegend"), &bpa::PlotLegend::new().with_visible(false))?;
    let events = b.view("TextLog", "events", EVENTS, "$origin/**")?;
    let report = b.view("TextDocument", "report", REPORT, "$origin/**")?;
    let arrived = b.view("TimeSeries", "arrived", ARRIVED, "$origin/**")?;
    let bottom = b.container(ContainerKind::Horizontal, &[&report, &arrived], Some(&[3.0, 2.0]), None)?;
    let right = b.container(ContainerKind::Vertical, &[&clearance, &events, &bottom], None, Some(&[3.0, 2.0, 2.0]))?;
    let root = b.container(ContainerKind::Horizontal, &[&map, &right], Some(&[3.0, 2.0]), None)?;
    b.log("viewport", &bpa::ViewportBlueprint::new().with_root_container(RootContainer(uuid_of(&root))))?;
    b.log("blueprint_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    b.log("selection_panel", &bpa::PanelBlueprint::new().with_state(PanelState::Collapsed))?;
    b.log(
        "time_panel",
        &bpa::TimePanelBlueprint::new()
            .with_state(PanelState::Collapsed)
            .with_timeline(TimelineName(TIMELINE.into()))
            .with_play_state(PlayState::Following),
    )?;
    let blueprint_id = b.store.clone();
    out.send_blueprint(b.msgs, BlueprintActivationCommand { blueprint_id, make_active: true, make_default: true })
}

/// The messages of a blueprint store: views and containers return their blueprint paths.
struct Layout {
    store: StoreId,
    msgs: Vec<LogMsg>,
}

impl Layout {
    fn new() -> Layout {
        let store = StoreId::new(StoreKind::Blueprint, APPLICATION_ID, RecordingId::random());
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
        let path = format!("view/{}", new_uuid());
        self.log(&format!("{path}/ViewContents"), &bpa::ViewContents::new([QueryExpression(contents.into())]))?;
        self.log(
            &path,
            &bpa::ViewBlueprint::new(ViewClass(class.into()))
                .with_display_name(Name(name.into()))
                .with_space_origin(origin),
        )?;
        Ok(path)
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
