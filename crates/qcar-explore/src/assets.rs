//! The page's files, compiled into the binary from the crate's `assets/` folder, so the
//! explorer works offline and as a single file.

/// A file the server answers a `GET` of its path with.
pub(crate) struct Asset {
    /// The path it is served at.
    pub(crate) path: &'static str,
    /// Its `Content-Type`.
    pub(crate) content_type: &'static str,
    /// Its bytes.
    pub(crate) body: &'static [u8],
}

const HTML: &str = "text/html; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const TEXT: &str = "text/plain; charset=utf-8";

/// An [`Asset`] at `path`, of type `type`, from the file `file` of `assets/`.
macro_rules! asset {
    ($path:literal, $type:expr, $file:literal) => {
        Asset {
            path: $path,
            content_type: $type,
            body: include_bytes!(concat!("../assets/", $file)),
        }
    };
}

/// Every file of the page.
pub(crate) const ASSETS: &[Asset] = &[
    asset!("/", HTML, "index.html"),
    asset!("/app.js", JS, "app.js"),
    asset!("/style.css", CSS, "style.css"),
    asset!("/favicon.svg", "image/svg+xml", "favicon.svg"),
    asset!("/vendor/uPlot.iife.min.js", JS, "vendor/uPlot.iife.min.js"),
    asset!("/vendor/uPlot.min.css", CSS, "vendor/uPlot.min.css"),
    asset!("/vendor/uPlot-LICENSE", TEXT, "vendor/uPlot-LICENSE"),
    asset!("/vendor/README.md", TEXT, "vendor/README.md"),
];

/// The file served at `path` (`/index.html` is `/`).
pub(crate) fn find(path: &str) -> Option<&'static Asset> {
    let path = if path == "/index.html" { "/" } else { path };
    ASSETS.iter().find(|a| a.path == path)
}
