pub mod physics;
pub mod random_robot;
