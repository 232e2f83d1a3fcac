pub mod physics;
pub mod random_robot;

mod cases;
pub use cases::cases;
