//! ROS 2 interface of survfuse: message types (`msg/*.msg`, package `survfuse_msgs`),
//! their `.msg` definitions, conversions from the core types, topic names and QoS.

pub mod convert;
pub mod msg;
pub mod msgdef;
pub mod topics;
