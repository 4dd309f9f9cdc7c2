//! Discrete events: ignition, separation and cutoff happen only when the FSW commands them.
//!
//! The command's event fields are *levels* latched by the FSW. At the start of each frame the
//! plant acts on each level once, the first frame it applies:
//! * `ignite_stage1` lights slots 0, 1 (stage 1 attached); `ignite_stage2` lights the stage-2
//!   core engine on slot 2 while stage 2 is attached, before or after the stage-1 separation
//!   (the seed ignites it "a little prior to stage-1 burn-out", line 1335); `ignite_stage3`
//!   lights the stage-3 engine once stage 2 has separated (a level raised earlier takes effect
//!   at the first frame after that separation). Each engine's thrust curve runs from the time
//!   of its own ignition.
//! * `separate_stage1` (stage 1 flying) / `separate_stage2` (stage 2 flying): drop the ending
//!   stage's `jettison_mass_slug`, switch to the next stage's aero tables, damping and engine
//!   set. An engine that stays (the core engine at the first separation) keeps its state; a
//!   new one (the stage-3 engine) starts unlit at its mount. At most one separation per frame.
//! * `cutoff`: while set, every lit engine is shut down, permanently.
//!
//! A FSW that never raises `separate_stage1` flies stage 1 for ever.
//!
//! A level is set when its flag byte is 1 ([`zulu_msgs::Flag::is_set`]); the plant process
//! refuses any command with a flag byte other than 0/1 before it gets here.

use zulu_msgs::{ActuatorCommand, ENGINE_SLOTS};

use crate::model::Model;
use crate::state::{EngineState, PlantState};

/// The state after acting on the command's event levels at the state's time.
pub fn apply_events(model: &Model, state: &PlantState, cmd: &ActuatorCommand) -> PlantState {
    let mut s = *state;
    let t = s.t_s;
    // Separations first: an ignition raised in the same frame belongs to the new stack.
    if cmd.separate_stage1.is_set() && !s.events.separate_stage1 && s.stage == 0 {
        s.events.separate_stage1 = true;
        separate(model, &mut s);
    } else if cmd.separate_stage2.is_set() && !s.events.separate_stage2 && s.stage == 1 {
        s.events.separate_stage2 = true;
        separate(model, &mut s);
    }
    let requests = [
        (0, cmd.ignite_stage1.is_set() && !s.events.ignite_stage1),
        (1, cmd.ignite_stage2.is_set() && !s.events.ignite_stage2),
        (2, cmd.ignite_stage3.is_set() && !s.events.ignite_stage3),
    ];
    for (stage, requested) in requests {
        if !requested {
            continue;
        }
        let mut lit = false;
        for slot in 0..ENGINE_SLOTS {
            if model
                .engine(s.stage, slot)
                .is_some_and(|(owner, _)| owner == stage)
            {
                s.engines[slot].ignition_time_s = Some(t);
                lit = true;
            }
        }
        if lit {
            match stage {
                0 => s.events.ignite_stage1 = true,
                1 => s.events.ignite_stage2 = true,
                _ => s.events.ignite_stage3 = true,
            }
        }
    }
    if cmd.cutoff.is_set() {
        for e in s.engines.iter_mut() {
            if e.ignition_time_s.is_some() && !e.cut_off {
                e.cut_off = true;
                s.events.cutoff = true;
            }
        }
    }
    s
}

/// Drops the flying stage and switches to the next one; engines that change on a slot start
/// afresh at their mount, engines that stay keep their state.
fn separate(model: &Model, s: &mut PlantState) {
    let ending = &model.vehicle.stages[s.stage];
    s.body.mass_slug -= ending.jettison_mass_slug;
    let before = s.stage;
    s.stage += 1;
    let fresh = engines_at_mount(model, s.stage);
    for slot in 0..ENGINE_SLOTS {
        let old = model.engine(before, slot).map(|(o, _)| o);
        let new = model.engine(s.stage, slot).map(|(o, _)| o);
        if old != new {
            s.engines[slot] = fresh[slot];
        }
    }
}

/// Unlit engines of the configuration with `stage` lowest, gimbals at their mounts (empty
/// slots at zero).
pub fn engines_at_mount(model: &Model, stage: usize) -> [EngineState; ENGINE_SLOTS] {
    let mut e = [EngineState::default(); ENGINE_SLOTS];
    for (slot, es) in e.iter_mut().enumerate() {
        if let Some((_, em)) = model.engine(stage, slot) {
            es.pitch_rad = em.mount_pitch_rad;
            es.yaw_rad = em.mount_yaw_rad;
        }
    }
    e
}
