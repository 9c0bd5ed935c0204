//! The simulation through the library's front door: the paper's experiments and the
//! invariants a run keeps, the whole formation's arrival, the dynamic world, edits of a
//! running world, per-obstacle circulation and the teaching scenes.

mod circulation;
mod dynamic;
mod edits;
mod formation;
mod front_door;
mod lessons;
mod simulation;
mod tracking;
