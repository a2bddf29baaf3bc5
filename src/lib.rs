pub mod config;
pub mod hdl;
pub mod model;
pub mod rtl;
pub mod sim;
