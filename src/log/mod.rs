//! Logs and datasets on disk: the experience dataset (stage 1 -> stage 2) and `play`'s rollout
//! log, both MCAP files of JSON messages with JSON Schemas (see `docs/mcap.md`).

mod error;
mod experience;
mod mcap_io;
mod rollout;

pub use error::DatasetError;
pub use experience::{
    CommandSegment, EXPERIENCE_FORMAT_VERSION, EXPERIENCE_FRAME_SCHEMA, EXPERIENCE_METADATA_NAME,
    EXPERIENCE_SCHEMA_NAME, EXPERIENCE_TOPIC, Experience, ExperienceFrame, ExperienceMeta,
    read_experience, read_experience_for, write_experience,
};
pub use mcap_io::{JsonMcapWriter, McapContents, RawMessage, read_mcap};
pub use rollout::{
    ROLLOUT_FORMAT_VERSION, ROLLOUT_METADATA_NAME, ROLLOUT_TOPICS, RolloutFrame, RolloutMeta,
    RolloutWriter, TOPIC_BASE_POSE, TOPIC_FOOT_CONTACTS, TOPIC_JOINT_STATES, TOPIC_POLICY,
    TOPIC_TF, TOPIC_VELOCITY, foot_contacts_schema, frame_transform_schema, joint_states_schema,
    pose_in_frame_schema, velocity_schema,
};
