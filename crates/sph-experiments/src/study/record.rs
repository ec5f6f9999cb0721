//! A member's record: what a study leaves per finished member, in `DIR/members/<id>.json`
//! ([`super::dir`]) or, packed, as a line of `members.jsonl` ([`super::pack`]).

use super::file::Member;
use crate::records::{Provenance, RunReport};
use serde::{Deserialize, Serialize};

/// The record format of a member.
pub const MEMBER_SCHEMA: u32 = 1;

/// A member's record, as written to `DIR/members/<id>.json`; a line of `members.jsonl` is
/// one with a [`super::pack::PackedReport`].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MemberRecord<R = RunReport> {
    pub schema_version: u32,
    /// The build that ran the member (its report carries the same).
    #[serde(flatten)]
    pub provenance: Provenance,
    pub study: String,
    pub definition_hash: String,
    pub member: Member,
    pub stop_on_drift: bool,
    /// "finished" or "error".
    pub status: String,
    pub error: Option<String>,
    pub report: Option<R>,
}
