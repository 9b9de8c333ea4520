//! Test support: reads back what the logger wrote, with the decoder of the `re_log_encoding`
//! crate that `re_sdk` writes .rrd files with, so that a test checks the entities a viewer
//! would find rather than the calls that were made.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use re_sdk::external::re_log_encoding::DecoderApp;
use re_sdk::log::{Chunk, LogMsg};
use re_sdk_types::Loggable;
use re_sdk_types::blueprint::components as bpc;
use re_sdk_types::components::{Name, Text};

/// A unique .rrd path under the system's temporary directory; removed on drop.
pub(crate) struct TempRrd(pub(crate) PathBuf);

impl TempRrd {
    pub(crate) fn new(name: &str) -> Self {
        TempRrd(std::env::temp_dir().join(format!(
            "survfuse-viz-{name}-{}-{}.rrd",
            std::process::id(),
            uuid::Uuid::new_v4()
        )))
    }
}

impl Drop for TempRrd {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}

/// What one entity holds, over every chunk.
#[derive(Debug, Default, Clone, PartialEq)]
pub(crate) struct Entity {
    /// Rows on the timeline.
    pub(crate) rows: usize,
    /// Static rows.
    pub(crate) static_rows: usize,
    /// Timelines of the temporal rows.
    pub(crate) timelines: BTreeSet<String>,
    /// Component identifiers (`GeoPoints:positions`).
    pub(crate) components: BTreeSet<String>,
}

/// The chunks of one store kind, decoded.
pub(crate) struct Store {
    pub(crate) application_ids: BTreeSet<String>,
    pub(crate) chunks: Vec<Chunk>,
}

impl Store {
    /// Entity path (without the leading `/`) → what it holds.
    pub(crate) fn entities(&self) -> BTreeMap<String, Entity> {
        let mut out: BTreeMap<String, Entity> = BTreeMap::new();
        for c in &self.chunks {
            let e = out.entry(entity_path(c)).or_default();
            if c.is_static() {
                e.static_rows += c.num_rows();
            } else {
                e.rows += c.num_rows();
            }
            e.timelines
                .extend(c.timelines().keys().map(|t| t.as_str().to_string()));
            e.components.extend(
                c.components()
                    .component_descriptors()
                    .map(|d| d.component.as_str().to_string()),
            );
        }
        out
    }

    /// Every value of a component of an entity, row after row, in the order logged.
    pub(crate) fn values<L: Loggable>(&self, entity: &str, component: &str) -> Vec<L> {
        let mut out = Vec::new();
        for c in self.chunks.iter().filter(|c| entity_path(c) == entity) {
            for col in c.components().0.values() {
                if col.descriptor.component.as_str() == component {
                    out.extend(
                        L::from_arrow(col.list_array.values().as_ref())
                            .expect("the component's type"),
                    );
                }
            }
        }
        out
    }

    /// The strings of a text component (`TextDocument:text`, `TextLog:text`).
    pub(crate) fn texts(&self, entity: &str, component: &str) -> Vec<String> {
        self.values::<Text>(entity, component)
            .into_iter()
            .map(|t| t.0.as_str().to_string())
            .collect()
    }

    /// The times of an entity's rows on a timeline, sorted.
    pub(crate) fn times(&self, entity: &str, timeline: &str) -> Vec<i64> {
        let mut out: Vec<i64> = self
            .chunks
            .iter()
            .filter(|c| entity_path(c) == entity)
            .filter_map(|c| c.timelines().iter().find(|(n, _)| n.as_str() == timeline))
            .flat_map(|(_, t)| t.times_raw().iter().copied())
            .collect();
        out.sort_unstable();
        out
    }
}

fn entity_path(c: &Chunk) -> String {
    c.entity_path()
        .to_string()
        .trim_start_matches('/')
        .to_string()
}

/// A recording read back: its data store and its blueprint store.
pub(crate) struct Recorded {
    pub(crate) recording: Store,
    pub(crate) blueprint: Store,
    /// Whether a blueprint activation command made a blueprint the default.
    pub(crate) blueprint_made_default: bool,
}

/// Decodes in-memory messages (a memory sink's).
pub(crate) fn decode(msgs: &[LogMsg]) -> Recorded {
    let mut r = Recorded {
        recording: Store {
            application_ids: BTreeSet::new(),
            chunks: Vec::new(),
        },
        blueprint: Store {
            application_ids: BTreeSet::new(),
            chunks: Vec::new(),
        },
        blueprint_made_default: false,
    };
    for m in msgs {
        let store = if m.store_id().is_blueprint() {
            &mut r.blueprint
        } else {
            &mut r.recording
        };
        store
            .application_ids
            .insert(m.store_id().application_id().to_string());
        match m {
            LogMsg::ArrowMsg(_, a) => store
                .chunks
                .push(Chunk::from_arrow_msg(a).expect("a chunk that decodes")),
            LogMsg::BlueprintActivationCommand(c) => {
                r.blueprint_made_default |= c.make_default && c.make_active;
            }
            LogMsg::SetStoreInfo(_) => {}
        }
    }
    r
}

/// Reads an .rrd file back.
pub(crate) fn read_rrd(path: &Path) -> Recorded {
    let f = std::fs::File::open(path).expect("the .rrd exists");
    let msgs: Vec<LogMsg> = DecoderApp::decode_lazy(std::io::BufReader::new(f))
        .collect::<Result<_, _>>()
        .expect("an .rrd that decodes");
    decode(&msgs)
}

impl Store {
    /// A blueprint as an indented outline from the viewport's root container down: per
    /// container its kind, name, shares and grid columns; per view its class, name, origin,
    /// contents query and visible time range. The random ids do not show.
    pub(crate) fn blueprint_outline(&self) -> String {
        let roots: Vec<bpc::RootContainer> =
            self.values("viewport", "ViewportBlueprint:root_container");
        let auto_views: Vec<bpc::AutoViews> =
            self.values("viewport", "ViewportBlueprint:auto_views");
        let auto_layout: Vec<bpc::AutoLayout> =
            self.values("viewport", "ViewportBlueprint:auto_layout");
        let mut out = format!(
            "viewport auto_views={:?} auto_layout={:?}\n",
            auto_views.iter().map(|a| a.0.0).collect::<Vec<_>>(),
            auto_layout.iter().map(|a| a.0.0).collect::<Vec<_>>()
        );
        for r in roots {
            let id: uuid::Uuid = r.0.into();
            self.outline(&format!("container/{id}"), 1, &mut out);
        }
        out
    }

    fn outline(&self, entity: &str, depth: usize, out: &mut String) {
        let pad = "  ".repeat(depth);
        let name = |component: &str| -> String {
            self.values::<Name>(entity, component)
                .iter()
                .map(|n| n.0.as_str().to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        if entity.starts_with("container/") {
            let kind: Vec<bpc::ContainerKind> =
                self.values(entity, "ContainerBlueprint:container_kind");
            let cols: Vec<bpc::ColumnShare> = self.values(entity, "ContainerBlueprint:col_shares");
            let rows: Vec<bpc::RowShare> = self.values(entity, "ContainerBlueprint:row_shares");
            let grid: Vec<bpc::GridColumns> =
                self.values(entity, "ContainerBlueprint:grid_columns");
            out.push_str(&format!(
                "{pad}{kind:?} '{}'{}{}{}\n",
                name("ContainerBlueprint:display_name"),
                if cols.is_empty() {
                    String::new()
                } else {
                    format!(" cols={:?}", cols.iter().map(|c| c.0.0).collect::<Vec<_>>())
                },
                if rows.is_empty() {
                    String::new()
                } else {
                    format!(" rows={:?}", rows.iter().map(|c| c.0.0).collect::<Vec<_>>())
                },
                if grid.is_empty() {
                    String::new()
                } else {
                    format!(" grid={:?}", grid.iter().map(|c| c.0.0).collect::<Vec<_>>())
                },
            ));
            let contents: Vec<bpc::IncludedContent> =
                self.values(entity, "ContainerBlueprint:contents");
            for c in contents {
                self.outline(c.0.as_str().trim_start_matches('/'), depth + 1, out);
            }
        } else {
            let class: Vec<bpc::ViewClass> = self.values(entity, "ViewBlueprint:class_identifier");
            let origin: Vec<bpc::ViewOrigin> = self.values(entity, "ViewBlueprint:space_origin");
            let query: Vec<bpc::QueryExpression> =
                self.values(&format!("{entity}/ViewContents"), "ViewContents:query");
            let ranges: Vec<bpc::VisibleTimeRange> = self.values(
                &format!("{entity}/VisibleTimeRanges"),
                "VisibleTimeRanges:ranges",
            );
            out.push_str(&format!(
                "{pad}{} '{}' origin={} query={:?}{}\n",
                class
                    .iter()
                    .map(|c| c.0.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
                name("ViewBlueprint:display_name"),
                origin
                    .iter()
                    .map(|o| o.0.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
                query.iter().map(|q| q.0.as_str()).collect::<Vec<_>>(),
                ranges
                    .iter()
                    .map(|r| format!(
                        " range={}:{:?}..{:?}",
                        r.0.timeline.as_str(),
                        r.0.range.start,
                        r.0.range.end
                    ))
                    .collect::<String>(),
            ));
        }
    }
}
