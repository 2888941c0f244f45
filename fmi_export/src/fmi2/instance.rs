//! What an FMI 2.0 instance does beyond the core, in safe Rust: fmi2Instantiate's arguments
//! (`fmuType`, the resource-location URI) and the status queries fmi2Get*Status, which FMI
//! 3.0 replaced by the out-arguments of its DoStep.

#![forbid(unsafe_code)]

use std::ffi::c_int;

use super::types::{
    FMI2_CO_SIMULATION, FMI2_DO_STEP_STATUS, FMI2_LAST_SUCCESSFUL_TIME, FMI2_MODEL_EXCHANGE,
    FMI2_PENDING_STATUS, FMI2_TERMINATED,
};
use super::{Instance, LogCallback};
use crate::machine::Call;
use crate::{Model, Status};

/// The arguments of fmi2Instantiate, already converted from C. The C function has refused a
/// NULL `instanceName`, a NULL `functions` and a NULL `functions->logger` before; in process,
/// `logger: None` makes an instance that logs nothing.
pub struct InstantiateArgs<'a> {
    pub instance_name: &'a str,
    pub fmu_type: c_int,
    pub guid: Option<&'a str>,
    /// The GUID of this binary ([`super::ModelGuid`]), or why it cannot be derived.
    pub expected_guid: Result<&'a str, &'a str>,
    pub resource_location: Option<&'a str>,
    /// The importer's `functions->logger` and `componentEnvironment`.
    pub logger: Option<LogCallback>,
    pub visible: bool,
    pub logging_on: bool,
}

/// fmi2Instantiate's refusal of every interface but co-simulation.
fn interface<M: Model>(fmu_type: c_int) -> Result<(), String> {
    if fmu_type == FMI2_CO_SIMULATION {
        return Ok(());
    }
    let what = if fmu_type == FMI2_MODEL_EXCHANGE {
        "fmi2ModelExchange".to_string()
    } else {
        format!("the unknown fmuType {fmu_type}")
    };
    Err(format!(
        "{} supports co-simulation only; {what} was requested",
        M::INFO.model_identifier
    ))
}

impl<M: Model> Instance<M> {
    /// fmi2Instantiate. On failure the reason has been logged through the importer's logger
    /// (when it gave one) and is returned.
    pub fn instantiate(args: InstantiateArgs<'_>) -> Result<Self, String> {
        crate::Instance::new(crate::InstantiateArgs {
            function: "fmi2Instantiate",
            instance_name: args.instance_name,
            interface: interface::<M>(args.fmu_type),
            token: args.guid,
            expected_token: args.expected_guid,
            resources: match args.resource_location {
                None | Some("") => Ok(None),
                Some(uri) => super::uri::resource_path(uri).map(Some),
            },
            logger: args.logger,
            visible: args.visible,
            logging_on: args.logging_on,
        })
    }

    /// fmi2GetStatus(fmi2DoStepStatus). fmi2PendingStatus is refused (no asynchronous steps).
    pub fn get_status(&self, kind: c_int) -> Result<Status, Status> {
        const F: &str = "fmi2GetStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            FMI2_DO_STEP_STATUS => Ok(self.last_step().status),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetRealStatus(fmi2LastSuccessfulTime).
    pub fn get_real_status(&self, kind: c_int) -> Result<f64, Status> {
        const F: &str = "fmi2GetRealStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            FMI2_LAST_SUCCESSFUL_TIME => Ok(self.last_step().last_successful_time),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetBooleanStatus(fmi2Terminated).
    pub fn get_boolean_status(&self, kind: c_int) -> Result<bool, Status> {
        const F: &str = "fmi2GetBooleanStatus";
        self.check(Call::GetStatus, F)?;
        match kind {
            FMI2_TERMINATED => Ok(self.last_step().terminated),
            _ => Err(self.status_kind_error(F, kind)),
        }
    }

    /// fmi2GetIntegerStatus and fmi2GetStringStatus: the standard defines no status kind for
    /// them in a synchronous FMU.
    pub fn other_status(&self, function: &str, kind: c_int) -> Status {
        if let Err(s) = self.check(Call::GetStatus, function) {
            return s;
        }
        self.status_kind_error(function, kind)
    }

    fn status_kind_error(&self, function: &str, kind: c_int) -> Status {
        let name = match kind {
            FMI2_DO_STEP_STATUS => "fmi2DoStepStatus",
            FMI2_PENDING_STATUS => "fmi2PendingStatus",
            FMI2_LAST_SUCCESSFUL_TIME => "fmi2LastSuccessfulTime",
            FMI2_TERMINATED => "fmi2Terminated",
            _ => "an unknown fmi2StatusKind",
        };
        self.usage(
            function,
            format_args!("{name} ({kind}) is not available from this function"),
        )
    }
}
