//! The JSON schemas of the `osid.*` channels (schema encoding `jsonschema`). They describe the
//! messages loosely (types of the fixed keys); maps keyed by task / contact / body name are
//! `additionalProperties`.

/// `osid.Model` (`/model`).
pub const MODEL: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.Model","type":"object","properties":{"robot":{"type":"string"},"scene":{"type":"string"},"nq":{"type":"integer"},"nv":{"type":"integer"},"mass":{"type":"number"},"dt":{"type":"number"},"force_scale":{"type":"number"},"joints":{"type":"array","items":{"type":"object","properties":{"name":{"type":"string"},"lower":{"type":"number"},"upper":{"type":"number"},"velocity":{"type":"number"},"effort":{"type":"number"}}}},"links":{"type":"array","items":{"type":"string"}},"contact_frames":{"type":"array","items":{"type":"string"}}}}"#;

/// `osid.JointState` (`/joint_states`).
pub const JOINT_STATE: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.JointState","type":"object","properties":{"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},"name":{"type":"array","items":{"type":"string"}},"position":{"type":"array","items":{"type":"number"}},"velocity":{"type":"array","items":{"type":"number"}},"effort":{"type":"array","items":{"type":"number"}}}}"#;

/// `osid.State` (`/state`).
pub const STATE: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.State","type":"object","properties":{"t":{"type":"number"},"q":{"type":"array","items":{"type":"number"}},"v":{"type":"array","items":{"type":"number"}},"base_height":{"type":"number"},"com":{"type":"array","items":{"type":"number"}},"com_vel":{"type":"array","items":{"type":"number"}},"cp":{"type":"array","items":{"type":"number"}},"zmp":{"type":["array","null"],"items":{"type":"number"}},"support_polygon":{"type":"array","items":{"type":"array","items":{"type":"number"}}}}}"#;

/// `osid.Controller` (`/controller`).
pub const CONTROLLER: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.Controller","type":"object","properties":{"t":{"type":"number"},"status":{"type":"string"},"iterations":{"type":"integer"},"n_variables":{"type":"integer"},"timings":{"type":"object","properties":{"rbd_us":{"type":"number"},"formulation_us":{"type":"number"},"solve_us":{"type":"number"},"total_us":{"type":"number"}}},"tasks":{"type":"object","additionalProperties":{"type":"object","properties":{"priority":{"type":"integer"},"error":{"type":"array","items":{"type":"number"}},"error_norm":{"type":"number"},"slack_norm":{"type":"number"},"active_rows":{"type":"integer"}}}},"levels":{"type":"array","items":{"type":"object","properties":{"priority":{"type":"integer"},"slack_norm":{"type":"number"},"tasks":{"type":"array","items":{"type":"string"}}}}},"active_inequalities":{"type":"integer"},"contact_slack":{"type":"number"}}}"#;

/// `osid.Contacts` (`/contacts`).
pub const CONTACTS: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.Contacts","type":"object","properties":{"t":{"type":"number"},"controller":{"type":"object","additionalProperties":{"type":"object","properties":{"force":{"type":"array","items":{"type":"number"}},"moment":{"type":"array","items":{"type":"number"}},"normal_forces":{"type":"array","items":{"type":"number"}},"fz":{"type":"number"},"cap":{"type":["number","null"]},"points":{"type":"array","items":{"type":"array","items":{"type":"number"}}},"forces":{"type":"array","items":{"type":"array","items":{"type":"number"}}}}}},"sim":{"type":"object","additionalProperties":{"type":"object","properties":{"fz":{"type":"number"},"force":{"type":"array","items":{"type":"number"}},"n_points":{"type":"integer"},"points":{"type":"array","items":{"type":"array","items":{"type":"number"}}}}}}}}"#;

/// `osid.Walking` (`/walking`).
pub const WALKING: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.Walking","type":"object","properties":{"t":{"type":"number"},"phase":{"type":"string"},"com_ref":{"type":"array","items":{"type":"number"}},"zmp_ref":{"type":"array","items":{"type":"number"}},"footsteps":{"type":"array","items":{"type":"array","items":{"type":"number"}}},"zmp_preview":{"type":"array","items":{"type":"array","items":{"type":"number"}}},"swing_ref":{"type":["array","null"],"items":{"type":"number"}},"swing":{"type":["array","null"],"items":{"type":"number"}},"foot_size":{"type":"array","items":{"type":"number"}}}}"#;

/// `osid.Event` (`/events`).
pub const EVENT: &str = r#"{"$schema":"http://json-schema.org/draft-07/schema#","title":"osid.Event","type":"object","properties":{"t":{"type":"number"},"kind":{"type":"string","enum":["task_added","task_removed","contact_added","contact_removed","phase","limit","push","warning","error","end"]},"name":{"type":"string"},"detail":{"type":"string"}}}"#;

#[cfg(test)]
mod tests {
    #[test]
    fn schemas_are_json_with_titles() {
        for (name, s) in [
            ("osid.Model", super::MODEL),
            ("osid.JointState", super::JOINT_STATE),
            ("osid.State", super::STATE),
            ("osid.Controller", super::CONTROLLER),
            ("osid.Contacts", super::CONTACTS),
            ("osid.Event", super::EVENT),
        ] {
            let v: serde_json::Value = serde_json::from_str(s).expect(name);
            assert_eq!(v["title"], name);
        }
    }
}
