//! # fmi3: FMI 3.0 beside FMI 2.0, from the same description data
//!
//! The FMUs of the suite declare what they are once: units, variables with
//! causality, variability and start values, which outputs depend on what,
//! the sample schedules. That data (`fmi2::description::ModelDescription`)
//! holds nothing particular to one standard's text; this crate writes it as
//! an FMI 3.0 `modelDescription.xml`, as `fmi2` writes it as an FMI 2.0 one.
//!
//! ```
//! let d = fmi2::ModelDescription::from_xml(r#"<?xml version="1.0" encoding="UTF-8"?>
//! <fmiModelDescription fmiVersion="2.0" modelName="Gain" guid="{0}">
//!   <CoSimulation modelIdentifier="Gain"/>
//!   <ModelVariables>
//!     <ScalarVariable name="u" valueReference="0" causality="input" variability="continuous">
//!       <Real start="0"/>
//!     </ScalarVariable>
//!     <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous">
//!       <Real/>
//!     </ScalarVariable>
//!     <ScalarVariable name="n" valueReference="0" causality="parameter" variability="fixed">
//!       <Integer start="3"/>
//!     </ScalarVariable>
//!   </ModelVariables>
//!   <ModelStructure><Outputs><Unknown index="2" dependencies="1"/></Outputs></ModelStructure>
//! </fmiModelDescription>"#)?;
//! let xml = fmi3::description::to_xml(&d)?;
//! assert!(xml.contains(r#"<Float64 name="y" valueReference="1" causality="output" variability="continuous"/>"#));
//! // The Integer's reference 0 becomes one of its own in FMI 3.0's single space.
//! assert!(xml.contains(r#"<Int32 name="n" valueReference="268435456""#));
//! assert!(xml.contains(r#"<Output valueReference="1" dependencies="0"/>"#));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Design note
//!
//! - [`refs`]: how the two standards' value references correspond. FMI 2.0
//!   numbers each base type on its own (our FMUs number Reals and Integers
//!   from 0 alike); FMI 3.0 has one space. An FMI 3.0 reference is the FMI
//!   2.0 one with the type in its top bits ([`refs::to_fmi3`]), so an FMI
//!   3.0 layer finds the FMI 2.0 variable behind a reference without a
//!   table ([`refs::from_fmi3`]), and a Real keeps its number in both.
//! - [`description`]: the FMI 3.0 writer. Deterministic, as the FMI 2.0 one
//!   is; what FMI 3.0 asks and FMI 2.0 leaves implicit (the independent
//!   variable, value references for dependencies) is added here, and what
//!   cannot be said in FMI 3.0 from this data is an error naming it, never
//!   dropped silently.
//!
//! - `description::from_xml`: the FMI 3.0 reader into the same data, on
//!   the bounded element tree the FMI 2.0 reader uses. Each FMI 3.0 type
//!   is read into the FMI 2.0 class that holds its values exactly and
//!   each array into one scalar per element, with the table of how each
//!   reaches its variable (`fmi2::description::access`), and each clock
//!   into the description's clocks (`fmi2::description::clocks`); what is
//!   not supported (clocked states, structural parameters) is refused at
//!   its element.
//!
//! - [`arrays`]: the rule that makes our matrices FMI 3.0 arrays, shared
//!   by the writer and the export layer so that both agree on every
//!   reference.
//!
//! - [`types`] and [`functions`]: the C types and function-pointer types
//!   of FMI 3.0 under their official names, and the function names by
//!   interface type, for the export and import layers; C's `bool` is a
//!   byte, so a stray value is never undefined behaviour.
//!
//! No `unsafe` code here: declaring the C types needs none; the layers
//! that call through them carry their own.

#![forbid(unsafe_code)]

pub mod arrays;
pub mod description;
pub mod functions;
mod read;
pub mod refs;
pub mod types;
