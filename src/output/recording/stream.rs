//! Opening a recording: its file, a viewer to stream to, and the default blueprint.

use std::path::Path;

use re_sdk::blueprint::{Blueprint, Horizontal, Spatial2DView, TextLogView, TimeSeriesView, Vertical};
use re_sdk::{RecordingStream, RecordingStreamBuilder};

use crate::error::Error;

/// The application id of marsnav's recordings.
pub const APP_ID: &str = "marsnav";

/// Where a recording goes besides its file.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Viewer {
    /// The file only.
    #[default]
    None,
    /// Start a viewer found on PATH (`rerun`) and stream to it too.
    Spawn,
    /// Stream to a running viewer at this URL too (`rerun+http://HOST:PORT/proxy`).
    Connect(String),
}

pub(super) fn rr_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Report { path: path.into(), reason: format!("recording: {e}") }
}

/// What a recording's default blueprint shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// A training run: the episode log and the training and evaluation plots beside the map, on the
    /// `episode` timeline.
    Training,
    /// Greedy episodes (`record`, `transfer`): the episode log beside the map, on `eval_episode`.
    Episodes,
}

/// The default blueprint of `layout`, following the latest data; the side panels start collapsed to
/// leave the room to the views.
fn blueprint(layout: Layout) -> Blueprint {
    use re_sdk::blueprint::components::{PanelState, PlayState};
    use re_sdk::blueprint::{BlueprintPanel, SelectionPanel, TimePanel};
    // The map view's origin is the root so that `world`'s flip applies to what it shows.
    let map = Spatial2DView::new("map").with_origin("/").with_contents(["/world/**"]);
    let log = TextLogView::new("episodes").with_origin("log");
    let (left, timeline) = match layout {
        Layout::Training => (
            Vertical::new([
                log.into(),
                TimeSeriesView::new("training (per window)").with_origin("metrics/train").into(),
                TimeSeriesView::new("greedy evaluation").with_origin("metrics/eval").into(),
            ])
            .with_row_shares([0.44, 0.28, 0.28])
            .into(),
            "episode",
        ),
        Layout::Episodes => (log.into(), "eval_episode"),
    };
    Blueprint::new(Horizontal::new([left, map.into()]).with_column_shares([0.4, 0.6]))
        .with_blueprint_panel(BlueprintPanel::new().with_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::new().with_state(PanelState::Collapsed))
        .with_time_panel(TimePanel::new().with_timeline(timeline).with_play_state(PlayState::Following))
}

/// Opens a recording into `file` (its folder must exist), and to a viewer if asked, laid out as
/// `layout`. A viewer that cannot be reached is reported on stderr and the file is still written (never
/// a hang: `--connect` probes the address first).
pub fn open(file: &Path, viewer: &Viewer, layout: Layout) -> Result<RecordingStream, Error> {
    if let Some(dir) = file.parent().filter(|d| !d.as_os_str().is_empty() && !d.is_dir()) {
        return Err(rr_error(file, format!("the folder {} does not exist", dir.display())));
    }
    let file_sink =
        re_sdk::sink::FileSink::new(file).map_err(|e| rr_error(file, format!("cannot write the file: {e}")))?;
    let builder = RecordingStreamBuilder::new(APP_ID).with_blueprint(blueprint(layout));
    let grpc = match viewer {
        Viewer::None => None,
        Viewer::Spawn => match re_sdk::spawn(&re_sdk::SpawnOptions::default()) {
            Ok(_) => Some(format!("rerun+http://127.0.0.1:{}/proxy", re_sdk::DEFAULT_SERVER_PORT)),
            Err(e) => {
                let first = e.to_string().lines().next().unwrap_or_default().to_string();
                eprintln!("note: no viewer started ({first}); the recording is still written to {}", file.display());
                None
            }
        },
        Viewer::Connect(url) => {
            check_viewer_url(url)?;
            if reachable(url) {
                Some(url.clone())
            } else {
                eprintln!("note: no viewer answers at {url}; the recording is written to {} only", file.display());
                None
            }
        }
    };
    let rec = match grpc {
        Some(url) => {
            let uri: re_sdk::external::re_uri::ProxyUri =
                url.parse().map_err(|e| rr_error(file, format!("bad viewer address {url}: {e}")))?;
            builder.set_sinks((file_sink, re_sdk::sink::GrpcSink::new(uri)))
        }
        None => builder.set_sinks((file_sink,)),
    }
    .map_err(|e| rr_error(file, e))?;
    Ok(rec)
}

/// Checks that `url` is a viewer's address (`rerun+http://HOST:PORT/proxy`), before anything is opened.
pub fn check_viewer_url(url: &str) -> Result<(), Error> {
    url.parse::<re_sdk::external::re_uri::ProxyUri>().map(|_| ()).map_err(|e| {
        Error::Config(format!("--connect {url}: not a viewer's address ({e}); expected rerun+http://HOST:PORT/proxy"))
    })
}

/// Whether a TCP connection to the host and port of `url` opens within a second.
fn reachable(url: &str) -> bool {
    use std::net::ToSocketAddrs;
    let rest = url.split("://").nth(1).unwrap_or(url);
    let host_port = rest.split('/').next().unwrap_or_default();
    let Ok(addrs) = host_port.to_socket_addrs() else { return false };
    addrs.into_iter().any(|a| std::net::TcpStream::connect_timeout(&a, std::time::Duration::from_secs(1)).is_ok())
}
