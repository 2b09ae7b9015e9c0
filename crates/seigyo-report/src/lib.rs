//! seigyo's shared front-end layer, used by the command line and the studio: design files and their
//! reports ([`design`]), generated runtime code ([`codegen`]), the robust-control design
//! files ([`robust`]), the simulation section ([`simulation`]), relay autotuning
//! ([`relay`]), numbers and parameters in text ([`text`]).
//! It computes no control theory itself: every number comes from the `seigyo` core, every figure from
//! `seigyo-plot`.

pub mod codegen;
pub mod design;
mod figures;
pub mod identification;
mod page;
pub mod relay;
pub mod robust;
pub mod simulation;
pub mod text;
