//! SELF_LOCALIZE: stand still until vision reports; accept a posture on (or near)
//! the field. Done when a report arrives or the wait times out.

use messages::LocalizationReport;

use super::{TaskContext, TaskOutput};

/// Stands still; a report (or the timeout) is success, a plausible posture the correction.
pub fn self_localize(c: &TaskContext<'_>) -> TaskOutput {
    let t = &c.config.tasks;
    let mut out = TaskOutput::STILL;
    match c.world.localization.map(|f| f.report) {
        Some(LocalizationReport::Pose(p)) => {
            if p.is_finite()
                && c.config
                    .field
                    .within_margin(p.position, t.localize_field_margin_m)
            {
                out.correction = Some(p);
            }
            out.success = true;
        }
        Some(LocalizationReport::Failed) => out.success = true,
        None => out.success = c.world.time_s - c.localize_since_s >= t.localize_timeout_s,
    }
    out
}
