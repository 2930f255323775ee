//! What the robot is doing at a sample of a planned path: approaching, following the task,
//! retreating, or standing still while the gripper closes or opens.
//!
//! The task plan ([`super::task`]) cuts its segments by phase, the planner ([`super::path`])
//! labels every sample with one, and the exporters ([`super::export`]) place the gripper
//! commands at the grasp and release.

/// What the robot is doing at a sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Phase {
    /// Moving towards the task (pen down, descent to the pick point).
    Approach,
    /// Following the trajectory.
    Task,
    /// Moving away from the task (pen up, rise from the place point).
    Retreat,
    /// Standing still while the gripper closes.
    Grasp,
    /// Standing still while the gripper opens.
    Release,
}

impl Phase {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Approach => "approach",
            Self::Task => "task",
            Self::Retreat => "retreat",
            Self::Grasp => "grasp",
            Self::Release => "release",
        }
    }
}
