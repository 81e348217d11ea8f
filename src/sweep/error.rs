//! Errors of sweep specs, case expansion, result directories and merges.

use thiserror::Error;

/// Which kind of spec a spec error is about: the sweep, calibration and optimisation
/// specs share their readers, and an error names the spec it was found in so that an
/// optimisation spec's fault never reads as a sweep spec's.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpecKind {
    /// A sweep spec (`gearsweep sweep`).
    #[default]
    Sweep,
    /// A calibration spec (`gearsweep calibrate`).
    Calibration,
    /// An optimisation spec (`gearsweep optimize`).
    Optimization,
}

impl std::fmt::Display for SpecKind {
    /// `sweep`, `calibration` or `optimisation`, as the errors say it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            SpecKind::Sweep => "sweep",
            SpecKind::Calibration => "calibration",
            SpecKind::Optimization => "optimisation",
        })
    }
}

/// Why a sweep cannot be set up, resumed, merged or exported. Every variant about an
/// input names its key (a dotted path in the spec or in the rig config) and the value.
#[derive(Debug, Error)]
pub enum SweepError {
    /// A search's candidates log or result directory (calibration, optimisation).
    #[error(transparent)]
    Search(#[from] crate::search::SearchError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// Underlying I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The spec's JSON is malformed, has an unknown or missing key, or a value of the wrong type.
    #[error("{spec} spec key `{key}`: {message}")]
    Parse {
        /// The spec the key is in.
        spec: SpecKind,
        /// Dotted path in the spec (`.` for the root).
        key: String,
        /// What the parser said.
        message: String,
    },
    /// A spec value breaks a rule.
    #[error("{spec} spec key `{key}` = {value}: {rule}")]
    Invalid {
        /// The spec the key is in.
        spec: SpecKind,
        /// Dotted path in the spec.
        key: String,
        /// The value found, formatted.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A config path given by an axis (or `set`, or a case) cannot take a number.
    #[error("{spec} spec key `{key}`: config path `{path}` {problem}")]
    Path {
        /// The spec the key is in.
        spec: SpecKind,
        /// Where in the spec the path is given (`axes[1].path`, `set`, …).
        key: String,
        /// The config path.
        path: String,
        /// What is wrong with it.
        problem: String,
    },
    /// A value applied onto the base config makes it invalid.
    #[error("{spec} spec key `{key}`: `{path}` = {value} makes the config invalid: {source}")]
    Config {
        /// The spec the key is in.
        spec: SpecKind,
        /// Where in the spec the value comes from.
        key: String,
        /// The config path set.
        path: String,
        /// The value set.
        value: String,
        /// The config error, naming its own key.
        #[source]
        source: Box<crate::config::ConfigError>,
    },
    /// The base config could not be loaded.
    #[error("{spec} spec key `base`: {source}")]
    Base {
        /// The spec the key is in.
        spec: SpecKind,
        /// The config error.
        #[source]
        source: Box<crate::config::ConfigError>,
    },
    /// The base REXS model could not be imported.
    #[error("{spec} spec key `base.path`: {source}")]
    BaseRexs {
        /// The spec the key is in.
        spec: SpecKind,
        /// The import error, naming the REXS component and attribute.
        #[source]
        source: Box<crate::interop::rexs::RexsError>,
    },
    /// The design has more cases than allowed without confirmation.
    #[error("the sweep has {count} cases, more than {limit}: pass --yes to run it (or raise --confirm-above)")]
    TooManyCases {
        /// Cases in the design (or shard).
        count: usize,
        /// The confirmation threshold.
        limit: usize,
    },
    /// A `--shard` or Slurm setting is impossible.
    #[error("shard `{value}`: {rule}")]
    Shard {
        /// The value given (flag or environment variable).
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// The backend asked for is not available in this build or on this machine.
    #[error("--backend {name}: {reason}")]
    Backend {
        /// The backend asked for.
        name: String,
        /// Why it cannot be used.
        reason: String,
    },
    /// A result directory cannot be used (exists without --resume, spec changed, damaged file, …).
    #[error("{dir}: {problem}")]
    Directory {
        /// The directory.
        dir: String,
        /// What is wrong.
        problem: String,
    },
    /// Shards to merge do not fit together.
    #[error("merge: {problem}")]
    Merge {
        /// What is wrong.
        problem: String,
    },
    /// A plot or export request names something the results do not have.
    #[error("{key} `{value}`: {problem}")]
    Request {
        /// The flag (`--x`, `--output`, …).
        key: String,
        /// The value given.
        value: String,
        /// What is wrong.
        problem: String,
    },
}

impl SweepError {
    /// The spec key (or flag) this error is about; empty when it is not about one.
    pub fn key(&self) -> &str {
        match self {
            SweepError::Parse { key, .. }
            | SweepError::Invalid { key, .. }
            | SweepError::Path { key, .. }
            | SweepError::Config { key, .. }
            | SweepError::Request { key, .. } => key,
            SweepError::Base { .. } => "base",
            SweepError::BaseRexs { .. } => "base.path",
            _ => "",
        }
    }

    /// An [`SweepError::Invalid`] from a key, a displayable value and a rule.
    pub fn invalid(key: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> Self {
        SweepError::Invalid {
            spec: SpecKind::Sweep,
            key: key.into(),
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    /// The same error, said of a spec of `kind`: the spec errors (parse, invalid value,
    /// path, config, base) name the spec they were found in; the others are unchanged.
    pub fn in_spec(mut self, kind: SpecKind) -> Self {
        match &mut self {
            SweepError::Parse { spec, .. }
            | SweepError::Invalid { spec, .. }
            | SweepError::Path { spec, .. }
            | SweepError::Config { spec, .. }
            | SweepError::Base { spec, .. }
            | SweepError::BaseRexs { spec, .. } => *spec = kind,
            _ => {}
        }
        self
    }

    /// An [`SweepError::Io`] for `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        SweepError::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// The error of a `manifest.json` that cannot be read from `dir`: a directory
    /// without one is named for what it is (a speed-sweep's, or none of gearsweep's)
    /// instead of the bare I/O error.
    pub fn no_manifest(dir: &std::path::Path, e: std::io::Error) -> Self {
        let path = dir.join("manifest.json");
        if e.kind() != std::io::ErrorKind::NotFound || !dir.is_dir() {
            return SweepError::io(&path, e);
        }
        let problem = if dir.join("results.jsonl").exists() && dir.join("backend.json").exists() {
            "a speed-sweep directory (no manifest.json): plot, export and merge read sweep directories; its table is results.csv, its figures are beside it, and `gearsweep report DIR` makes its page".to_string()
        } else {
            "not a sweep result directory: no manifest.json (`gearsweep sweep SPEC --out DIR` writes one)".to_string()
        };
        SweepError::dir(dir, problem)
    }

    /// An [`SweepError::Directory`] for `dir`.
    pub fn dir(dir: &std::path::Path, problem: impl Into<String>) -> Self {
        SweepError::Directory {
            dir: dir.display().to_string(),
            problem: problem.into(),
        }
    }
}

impl From<crate::result_dir::DirError> for SweepError {
    /// A result directory's error, with its own text ([`SweepError::Io`],
    /// [`SweepError::Directory`]).
    fn from(e: crate::result_dir::DirError) -> Self {
        match e {
            crate::result_dir::DirError::Io { path, source } => SweepError::Io { path, source },
            crate::result_dir::DirError::Directory { dir, problem } => SweepError::Directory { dir, problem },
        }
    }
}
