//! Making an instance of an opened FMU: Co-Simulation (FMI 2.0's
//! fmi2Instantiate, or FMI 3.0's functions through the adapters of `v3`)
//! and FMI 3.0's Scheduled Execution; Model Exchange is `me.rs`'s, over
//! the same [`Fmu::instantiate_as`]. The instance owns the callbacks and
//! the log sink it was given.

use super::*;

impl Fmu {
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
        if self.description.co_simulation.is_none() {
            return Err(ImportError::ModelExchangeOnly {
                file: self.file.clone(),
            });
        }
        self.instantiate_as(name, guid, v3::Kind::CoSimulation, logging)
    }

    /// Instantiates for FMI 3.0's Scheduled Execution: the description
    /// must declare it. The instance runs through the importer's calls as
    /// a Co-Simulation one does: each step ends at a communication point,
    /// and at a tick the clocks' partitions are activated in priority
    /// order (`v3/clocks.rs`).
    pub fn instantiate_scheduled(
        &self,
        name: &str,
        logging: bool,
    ) -> Result<Instance, ImportError> {
        if self.description.scheduled_execution.is_none() || self.api.v3.is_none() {
            return Err(ImportError::Unsupported {
                file: self.file.clone(),
                what: "the description declares no ScheduledExecution (an FMI 3.0 interface)"
                    .to_string(),
            });
        }
        if let Some(why) = v3::clocks::unsupported_scheduled(&self.description) {
            return Err(ImportError::Unsupported {
                file: self.file.clone(),
                what: why,
            });
        }
        self.instantiate_as(
            name,
            &self.description.guid,
            v3::Kind::ScheduledExecution,
            logging,
        )
    }

    /// Instantiates as Co-Simulation, Model Exchange or (FMI 3.0)
    /// Scheduled Execution.
    pub(super) fn instantiate_as(
        &self,
        name: &str,
        guid: &str,
        kind3: v3::Kind,
        logging: bool,
    ) -> Result<Instance, ImportError> {
        let kind = if kind3 == v3::Kind::ModelExchange {
            fmi2Type::fmi2ModelExchange
        } else {
            fmi2Type::fmi2CoSimulation
        };
        if self.api.fatal.load(Ordering::Relaxed) {
            return Err(ImportError::Instantiate {
                file: self.file.clone(),
                function: "fmi2Instantiate",
                log: vec![LogRecord {
                    status: fmi2Status::fmi2Fatal,
                    category: "importer".to_string(),
                    message: AFTER_FATAL.to_string(),
                }],
            });
        }
        let sink = Box::new(LogSink::renaming(self.dir.path(), &self.file));
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: Some(logger_entry()),
            allocateMemory: Some(calloc_entry),
            freeMemory: Some(free_entry),
            stepFinished: None,
            componentEnvironment: &*sink as *const LogSink as *mut c_void,
        });
        let cname = CString::new(name).unwrap_or_default();
        let cguid = CString::new(guid).unwrap_or_default();
        let me = kind == fmi2Type::fmi2ModelExchange;
        if me {
            if let Some(c) = self.description.clocks.clocks.first() {
                return Err(ImportError::Unsupported {
                    file: self.file.clone(),
                    what: format!(
                        "the {} clock '{}' runs in Co-Simulation only: this master has no clocks in Model Exchange",
                        c.causality.as_str(),
                        c.name
                    ),
                });
            }
        }
        if let Some(f) = &self.api.v3 {
            let path = v3::resource_path(&self.resources());
            // SAFETY: the sink is boxed and moves into the instance, so it
            // outlives the FMU's instance.
            let c = unsafe {
                v3::instantiate(
                    f,
                    &cname,
                    &cguid,
                    &path,
                    kind3,
                    logging,
                    &*sink as *const LogSink,
                    &self.v3_setup,
                )
            };
            return self.wrap(c, callbacks, sink, kind3.function());
        }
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
        self.wrap(c, callbacks, sink, "fmi2Instantiate")
    }

    /// The instance behind a component `function` returned, or its error
    /// with the FMU's log lines when it returned NULL.
    fn wrap(
        &self,
        c: fmi2Component,
        callbacks: Box<fmi2CallbackFunctions>,
        sink: Box<LogSink>,
        function: &'static str,
    ) -> Result<Instance, ImportError> {
        if c.is_null() {
            return Err(ImportError::Instantiate {
                file: self.file.clone(),
                function,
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
            errored: std::cell::Cell::new(false),
        })
    }
}
