//! Whether a run goes on, and how it ended.

/// State of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Still going (after the leader arrives: while the followers form up).
    Running,
    /// The whole formation arrived: the leader at the goal, every follower at its goal point.
    Reached,
    /// The leader stopped short of the goal (it moved less than 2 cm in 20 s).
    Stalled,
    /// The leader arrived but a follower did not reach its goal point within
    /// [`FOLLOWER_ARRIVAL_WAIT_S`](super::FOLLOWER_ARRIVAL_WAIT_S).
    FollowersLate,
    /// Out of time (`sim.max_time`).
    Timeout,
}

impl Status {
    /// Why the run ended, in words (the summary's `end_reason`).
    pub fn end_reason(self) -> &'static str {
        match self {
            Status::Running => "running",
            Status::Reached => "the whole formation reached the goal",
            Status::Stalled => "the leader stalled (moved < 2 cm in 20 s)",
            Status::FollowersLate => {
                "the leader reached the goal; a follower was not at its slot 60 s later"
            }
            Status::Timeout => "max_time reached",
        }
    }
}
