//! Importing an FMU: unzip, read the description, load the binary, and
//! wrap the C API in a safe, typed Rust API.

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

use fmi2::check::{Problem, Severity};
use fmi2::description::{ModelDescription, ReadError};
use fmi2::functions::*;
use fmi2::types::*;
use thiserror::Error;

mod archive;
mod me;

pub use me::{EventInfo, MeApi};
pub(crate) use archive::{read_limited, unzip};

/// Why an FMU could not be opened or instantiated.
#[derive(Debug, Error)]
pub enum ImportError {
    /// The file is not a zip archive.
    #[error("{file}: not an FMU (not a zip archive: {reason})")]
    NotZip {
        /// The FMU file.
        file: String,
        /// The zip error.
        reason: String,
    },
    /// The archive has no modelDescription.xml.
    #[error("{file}: no modelDescription.xml in the archive")]
    NoDescription {
        /// The FMU file.
        file: String,
    },
    /// The description could not be read.
    #[error("{file}: {source}")]
    Xml {
        /// The FMU file.
        file: String,
        /// Where and what.
        source: ReadError,
    },
    /// The FMU does not support Co-Simulation.
    #[error("{file}: the FMU supports only Model Exchange; this master runs Co-Simulation FMUs")]
    ModelExchangeOnly {
        /// The FMU file.
        file: String,
    },
    /// No binary for this platform.
    #[error("{file}: no binary for this platform: {expected} is missing from the archive")]
    NoBinary {
        /// The FMU file.
        file: String,
        /// The path inside the archive that was expected.
        expected: String,
    },
    /// The binary could not be loaded.
    #[error("{file}: cannot load {binary}: {reason}")]
    Load {
        /// The FMU file.
        file: String,
        /// The binary.
        binary: String,
        /// The loader's message.
        reason: String,
    },
    /// A required function is missing from the binary.
    #[error("{file}: the binary does not export {symbol}")]
    MissingSymbol {
        /// The FMU file.
        file: String,
        /// The missing function.
        symbol: String,
    },
    /// fmi2Instantiate returned NULL (a GUID mismatch, a bad resource...).
    #[error("{file}: fmi2Instantiate failed{}", log_suffix(.log))]
    Instantiate {
        /// The FMU file.
        file: String,
        /// What the FMU logged.
        log: Vec<LogRecord>,
    },
    /// Model Exchange was asked of an FMU that cannot give it.
    #[error("{file}: cannot instantiate as Model Exchange: {reason}")]
    NoModelExchange {
        /// The FMU file.
        file: String,
        /// Why not.
        reason: String,
    },
    /// The description breaks an FMI 2.0 rule a run relies on.
    #[error("{file}: modelDescription.xml breaks FMI 2.0: {first}{}", if *more == 0 { String::new() } else { format!(" (and {more} more; `dfc info --check` lists them)") })]
    Invalid {
        /// The FMU file.
        file: String,
        /// The first error.
        first: String,
        /// How many other errors.
        more: usize,
    },
    /// An entry of the archive could not be extracted or is refused.
    #[error("{file}: entry '{entry}': {reason}")]
    Entry {
        /// The archive.
        file: String,
        /// The entry's name as the archive writes it.
        entry: String,
        /// Why.
        reason: String,
    },
    /// File system trouble.
    #[error("{what}: {source}")]
    Io {
        /// What was being done.
        what: String,
        /// The error.
        source: std::io::Error,
    },
}

/// How many of the FMU's last log lines an error message quotes.
const QUOTED_LINES: usize = 5;

/// The FMU's last log lines for an error message: the last one after a
/// colon, earlier ones (up to [`QUOTED_LINES`]) before it in order.
fn log_suffix(log: &[LogRecord]) -> String {
    let start = log.len().saturating_sub(QUOTED_LINES);
    match &log[start..] {
        [] => String::new(),
        [one] => format!(": {}", one.message),
        many => {
            let lines: Vec<&str> = many.iter().map(|r| r.message.as_str()).collect();
            format!(": {}", lines.join(" | "))
        }
    }
}

/// A call that did not return fmi2OK.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{function} returned {status:?}{}", log_suffix(.log))]
pub struct CallError {
    /// The FMI function.
    pub function: &'static str,
    /// Its status.
    pub status: fmi2Status,
    /// The log lines it produced.
    pub log: Vec<LogRecord>,
}

/// One line the FMU logged.
#[derive(Debug, Clone, PartialEq)]
pub struct LogRecord {
    /// Status passed with the message.
    pub status: fmi2Status,
    /// Category.
    pub category: String,
    /// The message (the `%s` argument, or the format itself if the FMU did
    /// not use `"%s"`).
    pub message: String,
}

/// A private temporary folder, removed on drop.
#[derive(Debug)]
pub(crate) struct TempDir(pub(crate) PathBuf);

impl TempDir {
    pub(crate) fn new() -> std::io::Result<Self> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let dir = std::env::temp_dir().join(format!(
            "dfc-fmu-{}-{}-{nanos}",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir(&dir)?;
        Ok(TempDir(dir))
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The resolved C API of one binary. The functions every master needs are
/// required; those of optional capabilities (FMU states, derivatives,
/// asynchronous steps, statuses) are `None` when the binary lacks them.
#[allow(missing_docs)]
pub struct Api {
    _lib: libloading::Library,
    pub get_types_platform: fmi2GetTypesPlatformTYPE,
    pub get_version: fmi2GetVersionTYPE,
    pub set_debug_logging: fmi2SetDebugLoggingTYPE,
    pub instantiate: fmi2InstantiateTYPE,
    pub free_instance: fmi2FreeInstanceTYPE,
    pub setup_experiment: fmi2SetupExperimentTYPE,
    pub enter_initialization_mode: fmi2ComponentOnlyTYPE,
    pub exit_initialization_mode: fmi2ComponentOnlyTYPE,
    pub terminate: fmi2ComponentOnlyTYPE,
    pub reset: fmi2ComponentOnlyTYPE,
    pub get_real: fmi2GetRealTYPE,
    pub get_integer: fmi2GetIntegerTYPE,
    pub get_boolean: fmi2GetBooleanTYPE,
    pub get_string: fmi2GetStringTYPE,
    pub set_real: fmi2SetRealTYPE,
    pub set_integer: fmi2SetIntegerTYPE,
    pub set_boolean: fmi2SetBooleanTYPE,
    pub set_string: fmi2SetStringTYPE,
    pub get_fmu_state: Option<fmi2GetFMUstateTYPE>,
    pub set_fmu_state: Option<fmi2SetFMUstateTYPE>,
    pub free_fmu_state: Option<fmi2FreeFMUstateTYPE>,
    pub serialized_fmu_state_size: Option<fmi2SerializedFMUstateSizeTYPE>,
    pub serialize_fmu_state: Option<fmi2SerializeFMUstateTYPE>,
    pub de_serialize_fmu_state: Option<fmi2DeSerializeFMUstateTYPE>,
    pub get_directional_derivative: Option<fmi2GetDirectionalDerivativeTYPE>,
    pub set_real_input_derivatives: Option<fmi2SetRealInputDerivativesTYPE>,
    pub get_real_output_derivatives: Option<fmi2GetRealOutputDerivativesTYPE>,
    pub do_step: fmi2DoStepTYPE,
    pub cancel_step: Option<fmi2ComponentOnlyTYPE>,
    pub get_status: Option<fmi2GetStatusTYPE>,
    pub get_real_status: Option<fmi2GetRealStatusTYPE>,
    pub get_integer_status: Option<fmi2GetIntegerStatusTYPE>,
    pub get_boolean_status: Option<fmi2GetBooleanStatusTYPE>,
    pub get_string_status: Option<fmi2GetStringStatusTYPE>,
    /// The ten Model Exchange functions, when the binary exports them all.
    pub me: Option<MeApi>,
}

impl Api {
    /// Loads a binary and resolves every function; `file` names the FMU in
    /// errors.
    pub fn load(file: &str, binary: &Path) -> Result<Api, ImportError> {
        // SAFETY: loading a library runs its initialisers; an FMU binary is
        // code the user asked us to run.
        let lib = unsafe { libloading::Library::new(binary) }.map_err(|e| ImportError::Load {
            file: file.to_string(),
            binary: binary.display().to_string(),
            reason: e.to_string(),
        })?;
        macro_rules! sym {
            ($name:literal) => {{
                // SAFETY: the symbol is looked up by its official name and
                // taken at its official type (fmi2FunctionTypes.h).
                let s = unsafe { lib.get(concat!($name, "\0").as_bytes()) }.map_err(|_| {
                    ImportError::MissingSymbol {
                        file: file.to_string(),
                        symbol: $name.to_string(),
                    }
                })?;
                *s
            }};
        }
        macro_rules! opt {
            ($name:literal) => {{
                // SAFETY: as for `sym!`; an FMU may lack an optional
                // function (its capability flag says so), then it is None.
                unsafe { lib.get(concat!($name, "\0").as_bytes()) }
                    .ok()
                    .map(|s| *s)
            }};
        }
        Ok(Api {
            get_types_platform: sym!("fmi2GetTypesPlatform"),
            get_version: sym!("fmi2GetVersion"),
            set_debug_logging: sym!("fmi2SetDebugLogging"),
            instantiate: sym!("fmi2Instantiate"),
            free_instance: sym!("fmi2FreeInstance"),
            setup_experiment: sym!("fmi2SetupExperiment"),
            enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
            exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
            terminate: sym!("fmi2Terminate"),
            reset: sym!("fmi2Reset"),
            get_real: sym!("fmi2GetReal"),
            get_integer: sym!("fmi2GetInteger"),
            get_boolean: sym!("fmi2GetBoolean"),
            get_string: sym!("fmi2GetString"),
            set_real: sym!("fmi2SetReal"),
            set_integer: sym!("fmi2SetInteger"),
            set_boolean: sym!("fmi2SetBoolean"),
            set_string: sym!("fmi2SetString"),
            get_fmu_state: opt!("fmi2GetFMUstate"),
            set_fmu_state: opt!("fmi2SetFMUstate"),
            free_fmu_state: opt!("fmi2FreeFMUstate"),
            serialized_fmu_state_size: opt!("fmi2SerializedFMUstateSize"),
            serialize_fmu_state: opt!("fmi2SerializeFMUstate"),
            de_serialize_fmu_state: opt!("fmi2DeSerializeFMUstate"),
            get_directional_derivative: opt!("fmi2GetDirectionalDerivative"),
            set_real_input_derivatives: opt!("fmi2SetRealInputDerivatives"),
            get_real_output_derivatives: opt!("fmi2GetRealOutputDerivatives"),
            do_step: sym!("fmi2DoStep"),
            cancel_step: opt!("fmi2CancelStep"),
            get_status: opt!("fmi2GetStatus"),
            get_real_status: opt!("fmi2GetRealStatus"),
            get_integer_status: opt!("fmi2GetIntegerStatus"),
            get_boolean_status: opt!("fmi2GetBooleanStatus"),
            get_string_status: opt!("fmi2GetStringStatus"),
            me: MeApi::load(&lib),
            _lib: lib,
        })
    }
}

/// An opened FMU: its extracted files, description and loaded binary.
pub struct Fmu {
    file: String,
    /// Shared with every instance: the files stay until the last instance
    /// is freed (an FMU may read its resources until fmi2FreeInstance).
    dir: Arc<TempDir>,
    /// The parsed modelDescription.xml.
    pub description: ModelDescription,
    /// The FMI 2.0 rules the description breaks that leave a run
    /// meaningful ([`fmi2::check::Severity::Warning`]).
    pub warnings: Vec<String>,
    api: Arc<Api>,
}

/// Unpacks an archive and reads its modelDescription.xml (bounded in
/// length), without judging it.
fn unpack(path: &Path) -> Result<(TempDir, ModelDescription), ImportError> {
    let file = path.display().to_string();
    let dir = unzip(path)?;
    let limit = fmi2::limits::MAX_XML_BYTES;
    let xml = read_limited(&dir.0.join("modelDescription.xml"), limit)
        .map_err(|_| ImportError::NoDescription { file: file.clone() })?
        .ok_or_else(|| ImportError::Entry {
            file: file.clone(),
            entry: "modelDescription.xml".to_string(),
            reason: format!(
                "longer than the limit of {} for an XML file",
                fmi2::limits::bytes(limit)
            ),
        })?;
    let description = ModelDescription::from_xml(&xml).map_err(|source| ImportError::Xml {
        file: file.clone(),
        source,
    })?;
    Ok((dir, description))
}

/// The description of an FMU as it stands, with every FMI 2.0 rule it
/// breaks ([`fmi2::check`]); nothing is loaded. For `dfc info --check`.
pub fn inspect(path: &Path) -> Result<(ModelDescription, Vec<Problem>), ImportError> {
    let (_dir, d) = unpack(path)?;
    let problems = fmi2::check::check(&d);
    Ok((d, problems))
}

impl Fmu {
    /// Opens an `.fmu` archive. A description that breaks an FMI 2.0 rule
    /// a run relies on is refused with the first such rule; the others it
    /// breaks are kept in [`Fmu::warnings`].
    pub fn open(path: &Path) -> Result<Fmu, ImportError> {
        let file = path.display().to_string();
        let (dir, description) = unpack(path)?;
        let problems = fmi2::check::check(&description);
        let errors: Vec<&Problem> = problems
            .iter()
            .filter(|p| p.severity == Severity::Error)
            .collect();
        if let Some(first) = errors.first() {
            return Err(ImportError::Invalid {
                file,
                first: first.message.clone(),
                more: errors.len() - 1,
            });
        }
        let warnings = problems.into_iter().map(|p| p.message).collect();
        let Some(cs) = &description.co_simulation else {
            return Err(ImportError::ModelExchangeOnly { file });
        };
        let rel = format!("binaries/linux64/{}.so", cs.model_identifier);
        let binary = dir.0.join(&rel);
        if !binary.exists() {
            return Err(ImportError::NoBinary {
                file,
                expected: rel,
            });
        }
        let api = Arc::new(Api::load(&file, &binary)?);
        Ok(Fmu {
            file,
            dir: Arc::new(dir),
            description,
            warnings,
            api,
        })
    }

    /// The `file:` URI of the extracted `resources/` folder, as RFC 3986
    /// asks (`file:///abs/path`, every byte outside the unreserved set and
    /// `/` percent-encoded: spaces, `%`, `#`, non-ASCII).
    pub fn resource_uri(&self) -> String {
        file_uri(&self.dir.0.join("resources"))
    }

    /// The resolved C API, for tests that need to make raw calls.
    pub fn api(&self) -> &Arc<Api> {
        &self.api
    }

    /// Instantiates a Co-Simulation instance with the description's GUID.
    pub fn instantiate(&self, name: &str, logging: bool) -> Result<Instance, ImportError> {
        self.instantiate_with(name, &self.description.guid, logging)
    }

    /// Instantiates with an explicit GUID (to test GUID checking).
    pub fn instantiate_with(
        &self,
        name: &str,
        guid: &str,
        logging: bool,
    ) -> Result<Instance, ImportError> {
        self.instantiate_as(name, guid, fmi2Type::fmi2CoSimulation, logging)
    }

    /// Instantiates as Co-Simulation or Model Exchange.
    fn instantiate_as(
        &self,
        name: &str,
        guid: &str,
        kind: fmi2Type,
        logging: bool,
    ) -> Result<Instance, ImportError> {
        let sink = Box::new(LogSink::renaming(&self.dir.0, &self.file));
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(logger_entry()),
            allocateMemory: Some(calloc_entry),
            freeMemory: Some(free_entry),
            stepFinished: None,
            componentEnvironment: &*sink as *const LogSink as *mut c_void,
        });
        let cname = CString::new(name).unwrap_or_default();
        let cguid = CString::new(guid).unwrap_or_default();
        let curi = CString::new(self.resource_uri()).unwrap_or_default();
        // SAFETY: every string is NUL-terminated and lives across the call;
        // the callback structure and the sink are boxed, so their addresses
        // stay valid for the instance's whole life (they move into it).
        let c = unsafe {
            (self.api.instantiate)(
                cname.as_ptr(),
                kind,
                cguid.as_ptr(),
                curi.as_ptr(),
                &*callbacks,
                fmi2False,
                if logging { fmi2True } else { fmi2False },
            )
        };
        if c.is_null() {
            return Err(ImportError::Instantiate {
                file: self.file.clone(),
                log: sink.take(),
            });
        }
        Ok(Instance {
            _files: self.dir.clone(),
            api: self.api.clone(),
            c,
            _callbacks: callbacks,
            sink,
            warnings: std::cell::Cell::new(0),
            fatal: std::cell::Cell::new(false),
        })
    }
}

/// A `file:` URI for an absolute path (RFC 3986 and 8089).
pub fn file_uri(path: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let mut out = String::from("file://");
    for &b in path.as_os_str().as_bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// How long an asynchronous step (fmi2Pending) is waited for.
pub const ASYNC_STEP_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(60);

/// How many of an instance's most recent log lines are kept: enough to
/// explain a failure, bounded so that a chatty FMU cannot grow memory over
/// a long run.
pub const LOG_LINES_KEPT: usize = 64;

/// Where an instance's log lines go: the last [`LOG_LINES_KEPT`] lines.
#[derive(Default)]
pub struct LogSink {
    lines: Mutex<std::collections::VecDeque<LogRecord>>,
    /// The extraction folder (with its trailing separator) and what the
    /// user knows it by (`ADC.fmu:`): an FMU names its resources by the
    /// path it was given, which means nothing once the folder is deleted.
    rename: Option<(String, String)>,
}

impl LogSink {
    /// A sink that writes `dir/...` in messages as `file:...`.
    fn renaming(dir: &Path, file: &str) -> Self {
        LogSink {
            lines: Mutex::default(),
            rename: Some((format!("{}/", dir.display()), format!("{file}:"))),
        }
    }

    /// Takes every line logged so far.
    pub fn take(&self) -> Vec<LogRecord> {
        self.lines
            .lock()
            .map(|mut v| std::mem::take(&mut *v).into())
            .unwrap_or_default()
    }

    fn push(&self, mut r: LogRecord) {
        if let Some((dir, file)) = &self.rename {
            if r.message.contains(dir.as_str()) {
                r.message = r.message.replace(dir.as_str(), file);
            }
        }
        if let Ok(mut v) = self.lines.lock() {
            if v.len() == LOG_LINES_KEPT {
                v.pop_front();
            }
            v.push_back(r);
        }
    }
}

/// The logger we hand to FMUs. FMI declares it variadic; Rust cannot
/// define a variadic function, so it is defined with the one argument that
/// a `"%s"` format carries. On the platforms we load binaries for (x86-64
/// and AArch64 Linux), variadic and fixed arguments are passed in the same
/// registers, so this receives the message exactly; a message logged with
/// another format is recorded as its format string, unexpanded.
extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
    arg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    // SAFETY: `env` is the LogSink we passed as componentEnvironment, alive
    // as long as the instance; strings are NUL-terminated per FMI 2.0, and
    // `arg` is read only when the format says it is a string.
    unsafe {
        let sink = &*(env as *const LogSink);
        let text = |p: *const c_char| {
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        };
        let fmt = text(message);
        let message = printf_message(&fmt, || text(arg));
        sink.push(LogRecord {
            status,
            category: text(category),
            message,
        });
    }
}

/// The text of a log call: the argument of `"%s"`; a format without
/// conversions, with `%%` as `%`; any other format as written, marked (the
/// arguments of a variadic call cannot be read portably from Rust: on our
/// platforms a double travels in another register than a pointer).
fn printf_message(fmt: &str, first_string: impl FnOnce() -> String) -> String {
    if fmt == "%s" {
        return first_string();
    }
    let unescaped = fmt.replace("%%", "");
    if unescaped.contains('%') {
        format!("{fmt} [printf arguments not expanded]")
    } else {
        fmt.replace("%%", "%")
    }
}

fn logger_entry() -> unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
) {
    let f: extern "C" fn(
        fmi2ComponentEnvironment,
        fmi2String,
        fmi2Status,
        fmi2String,
        fmi2String,
        *const c_char,
    ) = logger;
    // SAFETY: see `logger`: on our platforms a call through the variadic
    // type passes the first variadic argument where `logger` reads `arg`.
    unsafe { std::mem::transmute(f) }
}

/// The callbacks this importer hands to an FMU, logging into `sink`: for
/// drivers that call an FMU's functions themselves (the fuzz harness
/// drives the C ABI of our FMUs in-process with them). `sink` must outlive
/// every instance made with them.
pub fn callbacks_for(sink: &LogSink) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: Some(logger_entry()),
        allocateMemory: Some(calloc_entry),
        freeMemory: Some(free_entry),
        stepFinished: None,
        componentEnvironment: sink as *const LogSink as *mut c_void,
    }
}

unsafe extern "C" fn calloc_entry(n: usize, size: usize) -> *mut c_void {
    // SAFETY: plain C allocation as FMI's allocateMemory asks.
    unsafe { libc_calloc(n, size) }
}

unsafe extern "C" fn free_entry(p: *mut c_void) {
    // SAFETY: frees what calloc_entry allocated.
    unsafe { libc_free(p) }
}

extern "C" {
    #[link_name = "calloc"]
    fn libc_calloc(n: usize, size: usize) -> *mut c_void;
    #[link_name = "free"]
    fn libc_free(p: *mut c_void);
}

/// One instance with a safe, typed API; freed on drop, before its FMU's
/// extracted files are deleted and its binary unloaded.
pub struct Instance {
    _files: Arc<TempDir>,
    api: Arc<Api>,
    c: fmi2Component,
    _callbacks: Box<fmi2CallbackFunctions>,
    sink: Box<LogSink>,
    /// Calls that returned fmi2Warning since [`Instance::take_warnings`].
    warnings: std::cell::Cell<u32>,
    /// Set after fmi2Fatal: FMI 2.0 allows no further call, not even
    /// fmi2FreeInstance, so the instance is abandoned on drop.
    fatal: std::cell::Cell<bool>,
}

// SAFETY: an FMI 2.0 instance may be used from any thread as long as calls
// are not concurrent; &mut self on every call guarantees that.
unsafe impl Send for Instance {}

impl Instance {
    /// fmi2OK and fmi2Warning succeed (a warning is counted, its log lines
    /// stay in the sink for [`Instance::take_warnings`]); any other status
    /// is an error carrying the FMU's last log lines.
    fn check(&self, function: &'static str, status: fmi2Status) -> Result<(), CallError> {
        match status {
            fmi2Status::fmi2OK => Ok(()),
            fmi2Status::fmi2Warning => {
                self.warnings.set(self.warnings.get().saturating_add(1));
                Ok(())
            }
            _ => {
                if status == fmi2Status::fmi2Fatal {
                    self.fatal.set(true);
                }
                Err(CallError {
                    function,
                    status,
                    log: self.sink.take(),
                })
            }
        }
    }

    /// Whether any call returned fmi2Warning since the last
    /// [`Instance::take_warnings`]; cheap enough to ask after every step.
    pub fn has_warnings(&self) -> bool {
        self.warnings.get() > 0
    }

    /// The number of warning calls since the last time, and the log lines
    /// that came with them.
    pub fn take_warnings(&self) -> (u32, Vec<LogRecord>) {
        let n = self.warnings.replace(0);
        (n, if n > 0 { self.sink.take() } else { Vec::new() })
    }

    /// The raw component handle, for tests that make raw calls.
    pub fn raw(&self) -> fmi2Component {
        self.c
    }

    /// Log lines since the last call that returned them.
    pub fn take_log(&self) -> Vec<LogRecord> {
        self.sink.take()
    }

    /// `fmi2SetDebugLogging` for the named categories (all when empty).
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<(), CallError> {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: `ptrs` holds `ptrs.len()` valid strings alive for the call.
        let s = unsafe {
            (self.api.set_debug_logging)(self.c, on as fmi2Boolean, ptrs.len(), ptrs.as_ptr())
        };
        self.check("fmi2SetDebugLogging", s)
    }

    /// `fmi2SetupExperiment`.
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), CallError> {
        self.setup_experiment_with(None, start, stop)
    }

    /// `fmi2SetupExperiment` with a tolerance (an FMU with an internal
    /// solver uses it; its DefaultExperiment suggests one).
    pub fn setup_experiment_with(
        &mut self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe {
            (self.api.setup_experiment)(
                self.c,
                tolerance.is_some() as fmi2Boolean,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        };
        self.check("fmi2SetupExperiment", s)
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.enter_initialization_mode)(self.c) };
        self.check("fmi2EnterInitializationMode", s)
    }

    /// `fmi2ExitInitializationMode`.
    pub fn exit_initialization_mode(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.exit_initialization_mode)(self.c) };
        self.check("fmi2ExitInitializationMode", s)
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> Result<(), CallError> {
        if self.fatal.get() {
            // FMI 2.0 allows no call after fmi2Fatal.
            return Err(CallError {
                function: "fmi2Terminate",
                status: fmi2Status::fmi2Fatal,
                log: Vec::new(),
            });
        }
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.terminate)(self.c) };
        self.check("fmi2Terminate", s)
    }

    /// `fmi2Reset`.
    pub fn reset(&mut self) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.reset)(self.c) };
        self.check("fmi2Reset", s)
    }

    /// `fmi2SetReal`.
    pub fn set_real(&mut self, vr: &[u32], values: &[f64]) -> Result<(), CallError> {
        let n = vr.len().min(values.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.set_real)(self.c, vr.as_ptr(), n, values.as_ptr()) };
        self.check("fmi2SetReal", s)
    }

    /// `fmi2GetReal` into `out` (as many values as `vr`).
    pub fn get_real(&mut self, vr: &[u32], out: &mut [f64]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.get_real)(self.c, vr.as_ptr(), n, out.as_mut_ptr()) };
        self.check("fmi2GetReal", s)
    }

    /// `fmi2SetInteger`.
    pub fn set_integer(&mut self, vr: &[u32], values: &[i32]) -> Result<(), CallError> {
        let n = vr.len().min(values.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.set_integer)(self.c, vr.as_ptr(), n, values.as_ptr()) };
        self.check("fmi2SetInteger", s)
    }

    /// `fmi2GetInteger`.
    pub fn get_integer(&mut self, vr: &[u32], out: &mut [i32]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.get_integer)(self.c, vr.as_ptr(), n, out.as_mut_ptr()) };
        self.check("fmi2GetInteger", s)
    }

    /// `fmi2SetBoolean`.
    pub fn set_boolean(&mut self, vr: &[u32], values: &[bool]) -> Result<(), CallError> {
        let v: Vec<fmi2Boolean> = values.iter().map(|&b| b as fmi2Boolean).collect();
        let n = vr.len().min(v.len());
        // SAFETY: both slices have at least `n` entries.
        let s = unsafe { (self.api.set_boolean)(self.c, vr.as_ptr(), n, v.as_ptr()) };
        self.check("fmi2SetBoolean", s)
    }

    /// `fmi2GetBoolean`.
    pub fn get_boolean(&mut self, vr: &[u32], out: &mut [bool]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let mut v = vec![fmi2False; n];
        // SAFETY: `vr` and `v` have at least `n` entries.
        let s = unsafe { (self.api.get_boolean)(self.c, vr.as_ptr(), n, v.as_mut_ptr()) };
        for (o, b) in out.iter_mut().zip(&v) {
            *o = *b != fmi2False;
        }
        self.check("fmi2GetBoolean", s)
    }

    /// `fmi2SetString`. A value holding a NUL byte cannot be passed as a C
    /// string: the call is refused before the FMU sees any value, so that
    /// none of them is set.
    pub fn set_string(&mut self, vr: &[u32], values: &[String]) -> Result<(), CallError> {
        let mut owned = Vec::with_capacity(values.len());
        for v in values {
            match CString::new(v.as_str()) {
                Ok(c) => owned.push(c),
                Err(_) => {
                    return Err(CallError {
                        function: "fmi2SetString",
                        status: fmi2Status::fmi2Error,
                        log: vec![LogRecord {
                            status: fmi2Status::fmi2Error,
                            category: "master".to_string(),
                            message: format!("the value {v:?} holds a NUL byte"),
                        }],
                    })
                }
            }
        }
        let ptrs: Vec<fmi2String> = owned.iter().map(|c| c.as_ptr()).collect();
        let n = vr.len().min(ptrs.len());
        // SAFETY: both slices have at least `n` entries; the strings live in
        // `owned` until after the call.
        let s = unsafe { (self.api.set_string)(self.c, vr.as_ptr(), n, ptrs.as_ptr()) };
        self.check("fmi2SetString", s)
    }

    /// `fmi2GetString`, copied into `out` at once (the FMU's pointers are
    /// only valid until its next call). Text that is not UTF-8 is read
    /// lossily; a null pointer is an error of the FMU's.
    pub fn get_string(&mut self, vr: &[u32], out: &mut [String]) -> Result<(), CallError> {
        let n = vr.len().min(out.len());
        let mut ptrs: Vec<fmi2String> = vec![std::ptr::null(); n];
        // SAFETY: `vr` and `ptrs` have at least `n` entries.
        let s = unsafe { (self.api.get_string)(self.c, vr.as_ptr(), n, ptrs.as_mut_ptr()) };
        self.check("fmi2GetString", s)?;
        for (o, &p) in out.iter_mut().zip(&ptrs) {
            if p.is_null() {
                return Err(CallError {
                    function: "fmi2GetString",
                    status: fmi2Status::fmi2Error,
                    log: vec![LogRecord {
                        status: fmi2Status::fmi2Error,
                        category: "master".to_string(),
                        message: "the FMU returned a null string".to_string(),
                    }],
                });
            }
            // SAFETY: the FMU returned fmi2OK with a non-null pointer to a
            // NUL-terminated string, valid until its next call; it is
            // copied before any other call.
            *o = unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned();
        }
        Ok(())
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: whether the FMU asks to
    /// stop (after fmi2DoStep returned fmi2Discard).
    pub fn terminated(&mut self) -> Result<bool, CallError> {
        let status = optional(self.api.get_boolean_status, "fmi2GetBooleanStatus")?;
        let mut v = fmi2False;
        // SAFETY: `c` is our live instance; `v` is valid for the write.
        let s = unsafe { status(self.c, fmi2StatusKind::fmi2Terminated, &mut v) };
        self.check("fmi2GetBooleanStatus", s)?;
        Ok(v != fmi2False)
    }

    /// `fmi2DoStep`. A step that returns fmi2Pending (asynchronous) is
    /// waited for: fmi2GetStatus(fmi2DoStepStatus) is polled, with growing
    /// pauses, until it reports the step's final status; after
    /// [`ASYNC_STEP_TIMEOUT`] the step is cancelled (fmi2CancelStep) and is
    /// an error.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), CallError> {
        // SAFETY: `c` is our live instance.
        let s = unsafe { (self.api.do_step)(self.c, t, h, fmi2False) };
        if s == fmi2Status::fmi2Pending {
            return self.wait_for_step();
        }
        self.check("fmi2DoStep", s)
    }

    #[cold]
    fn wait_for_step(&mut self) -> Result<(), CallError> {
        let status = optional(self.api.get_status, "fmi2GetStatus")?;
        let started = std::time::Instant::now();
        let mut pause = std::time::Duration::from_micros(50);
        loop {
            let mut step = fmi2Status::fmi2Pending;
            // SAFETY: `c` is our live instance; `step` is valid for the write.
            let s = unsafe { status(self.c, fmi2StatusKind::fmi2DoStepStatus, &mut step) };
            self.check("fmi2GetStatus", s)?;
            if step != fmi2Status::fmi2Pending {
                return self.check("fmi2DoStep", step);
            }
            if started.elapsed() > ASYNC_STEP_TIMEOUT {
                if let Some(cancel) = self.api.cancel_step {
                    // SAFETY: `c` is our live instance.
                    let _ = unsafe { cancel(self.c) };
                }
                let mut log = self.sink.take();
                log.push(LogRecord {
                    status: fmi2Status::fmi2Error,
                    category: "importer".to_string(),
                    message: format!(
                        "the asynchronous step was still pending after {} s and was cancelled",
                        ASYNC_STEP_TIMEOUT.as_secs()
                    ),
                });
                return Err(CallError {
                    function: "fmi2DoStep",
                    status: fmi2Status::fmi2Pending,
                    log,
                });
            }
            std::thread::sleep(pause);
            pause = (pause * 2).min(std::time::Duration::from_millis(20));
        }
    }

    /// Saves the FMU state and serializes it.
    pub fn save_state(&mut self) -> Result<Vec<u8>, CallError> {
        let get = optional(self.api.get_fmu_state, "fmi2GetFMUstate")?;
        let size_of = optional(
            self.api.serialized_fmu_state_size,
            "fmi2SerializedFMUstateSize",
        )?;
        let serialize = optional(self.api.serialize_fmu_state, "fmi2SerializeFMUstate")?;
        let free = optional(self.api.free_fmu_state, "fmi2FreeFMUstate")?;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `state` is a valid out-pointer; the FMU allocates it and
        // we free it below with the same instance.
        unsafe {
            let s = get(self.c, &mut state);
            self.check("fmi2GetFMUstate", s)?;
            let mut size = 0usize;
            let s = size_of(self.c, state, &mut size);
            let result = self.check("fmi2SerializedFMUstateSize", s).and_then(|()| {
                let mut buf = vec![0u8; size];
                let s = serialize(self.c, state, buf.as_mut_ptr() as *mut fmi2Byte, size);
                self.check("fmi2SerializeFMUstate", s).map(|()| buf)
            });
            let s = free(self.c, &mut state);
            let freed = self.check("fmi2FreeFMUstate", s);
            let buf = result?;
            freed.map(|()| buf)
        }
    }

    /// Restores a state serialized by [`Instance::save_state`].
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), CallError> {
        let deserialize = optional(self.api.de_serialize_fmu_state, "fmi2DeSerializeFMUstate")?;
        let set_state = optional(self.api.set_fmu_state, "fmi2SetFMUstate")?;
        let free = optional(self.api.free_fmu_state, "fmi2FreeFMUstate")?;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        // SAFETY: `bytes` is readable for its length; the state the FMU
        // allocates is freed before returning.
        unsafe {
            let s = deserialize(
                self.c,
                bytes.as_ptr() as *const fmi2Byte,
                bytes.len(),
                &mut state,
            );
            self.check("fmi2DeSerializeFMUstate", s)?;
            let s = set_state(self.c, state);
            let set = self.check("fmi2SetFMUstate", s);
            let s = free(self.c, &mut state);
            set.and_then(|()| self.check("fmi2FreeFMUstate", s))
        }
    }
}

/// An optional function, or the error of calling one the FMU lacks.
fn optional<T>(f: Option<T>, name: &'static str) -> Result<T, CallError> {
    f.ok_or_else(|| CallError {
        function: name,
        status: fmi2Status::fmi2Error,
        log: vec![LogRecord {
            status: fmi2Status::fmi2Error,
            category: "importer".to_string(),
            message: format!("{name}: the FMU's binary does not export it"),
        }],
    })
}

impl Drop for Instance {
    fn drop(&mut self) {
        if self.fatal.get() {
            // After fmi2Fatal the FMU may be in any state; FMI 2.0 forbids
            // every further call, so the instance is leaked on purpose.
            return;
        }
        // SAFETY: `c` is our live instance and is not used after this.
        unsafe { (self.api.free_instance)(self.c) }
    }
}
