//! The engines that turn a stereo pair into a disparity map.

use crate::config::{ConfigError, CoreConfig};
use crate::model::{run_model, Frame, Rgb};
use std::fmt;
use std::str::FromStr;

#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Rtl(#[from] crate::app::corerun::CoreRunError),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Engine {
    /// The bit-exact integer golden model.
    Model,
    /// The f64 reference of the same algorithm (disparities rounded to pixels).
    Float,
    /// The generated core, simulated in Verilator.
    Rtl,
}

impl FromStr for Engine {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "model" => Ok(Engine::Model),
            "float" => Ok(Engine::Float),
            "rtl" => Ok(Engine::Rtl),
            o => Err(format!("unknown engine '{o}' (model, float, rtl)")),
        }
    }
}

impl fmt::Display for Engine {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(match self {
            Engine::Model => "model",
            Engine::Float => "float",
            Engine::Rtl => "rtl",
        })
    }
}

impl Engine {
    pub fn run(
        &self,
        cfg: &CoreConfig,
        left: &Frame<Rgb>,
        right: &Frame<Rgb>,
    ) -> Result<Frame<f32>, EngineError> {
        match self {
            Engine::Model => Ok(run_model(cfg, left, right)?.disparity.map(|v| v as f32)),
            Engine::Float => Ok(crate::float_ref::run_float(cfg, left, right)?.disparity),
            Engine::Rtl => {
                let run = crate::app::corerun::simulate(cfg, left, right, &Default::default())?;
                if run.flag_errors > 0 {
                    return Err(EngineError::Rtl(crate::app::corerun::CoreRunError::Input(
                        format!("{} output beats had wrong tuser/tlast", run.flag_errors),
                    )));
                }
                Ok(run.frames[0].map(|v| v as f32))
            }
        }
    }
}

/// Disparity map as stored in an 8-bit PNG (float values rounded).
pub fn to_u8(d: &Frame<f32>) -> Frame<u8> {
    d.map(|v| v.round().clamp(0.0, 255.0) as u8)
}
